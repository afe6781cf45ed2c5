#pragma once

#include <functional>
#include <vector>

#include "amdtdc/sim/setup.hpp"
#include "amdtdc/sim/simulator.hpp"

namespace amdtdc::sim {

/// How a reduced model (building.modes = r) compares with the full building on one scenario.
struct ModeCountRow {
  int modes = 0;                 ///< r
  double highest_kept_hz = 0.0;  ///< frequency of mode r
  /// max over [0, band] of |H_r(ω) − H(ω)| / max |H(ω)|, H the top-floor acceleration's
  /// response to the top force.
  double response_error = 0.0;
  /// Relative errors |reduced / full − 1| of the top-floor acceleration on the scenario's run.
  double uncontrolled_peak_error = 0.0, uncontrolled_rms_error = 0.0;
  double controlled_peak_error = 0.0, controlled_rms_error = 0.0;
  bool controlled_stable = true;
  double WorstRunError() const;
};

struct ModeStudy {
  double accuracy = 0.0;
  double band_hz = 0.0;
  PairResult full;                 ///< all n modes (exact, see ModalPlant tests)
  std::vector<ModeCountRow> rows;  ///< by increasing r
  int needed = 0;  ///< smallest r whose run errors are all ≤ accuracy (n if none is)
};

/// The mode counts a study tries for an n-storey building: 1, 2, 3, 4, 5, 6, 8, 10, 12, 15,
/// 20, 25, 30, 40, 50, 60, 80, 100, … below n.
std::vector<int> DefaultModeCounts(int n);

/// Runs the scenario's controlled/uncontrolled pair with all modes and with each count, and
/// compares. `progress(done, total)` is called after each run pair. Throws InputError for an
/// accuracy outside (0, 1) or a count outside 1..n.
ModeStudy StudyModes(const SimSetup& setup, const std::vector<int>& counts, double accuracy,
                     double band_hz, const std::function<void(int, int)>& progress = {});

}  // namespace amdtdc::sim
