#include "amdtdc/sim/modes_study.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "amdtdc/common/error.hpp"
#include "amdtdc/model/modal.hpp"

namespace amdtdc::sim {
namespace {

double RelativeError(double reduced, double full) {
  return full != 0.0 ? std::abs(reduced / full - 1.0) : std::abs(reduced);
}

PairResult RunWithModes(const SimSetup& base, int modes) {
  SimSetup s = base;
  s.modal = model::ReduceModes(s.building, modes);
  return RunPair(s, nullptr);
}

}  // namespace

double ModeCountRow::WorstRunError() const {
  if (!controlled_stable) return std::numeric_limits<double>::infinity();
  return std::max({uncontrolled_peak_error, uncontrolled_rms_error, controlled_peak_error,
                   controlled_rms_error});
}

std::vector<int> DefaultModeCounts(int n) {
  std::vector<int> counts;
  for (int r : {1, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30, 40, 50, 60, 80}) {
    if (r < n) counts.push_back(r);
  }
  for (int r = 100; r < n; r += 50) counts.push_back(r);
  return counts;
}

ModeStudy StudyModes(const SimSetup& setup, const std::vector<int>& counts, double accuracy,
                     double band_hz, const std::function<void(int, int)>& progress) {
  const int n = setup.building.dofs();
  if (!(accuracy > 0.0 && accuracy < 1.0)) {
    throw InputError("--accuracy " + std::to_string(accuracy) +
                     ": must be in (0, 1), e.g. 0.01 for 1 %");
  }
  if (!(band_hz > 0.0 && std::isfinite(band_hz))) {
    throw InputError("--band-hz " + std::to_string(band_hz) + ": must be a finite number > 0");
  }
  for (int r : counts) {
    if (r < 1 || r > n) {
      throw InputError("--modes: " + std::to_string(r) + " is outside 1.." + std::to_string(n));
    }
  }
  ModeStudy study;
  study.accuracy = accuracy;
  study.band_hz = band_hz;
  const int total = static_cast<int>(counts.size()) + 1;
  study.full = RunWithModes(setup, n);
  if (progress) progress(1, total);

  const model::ModalModel all = model::ReduceModes(setup.building, n);
  const Eigen::VectorXd omega =
      Eigen::VectorXd::LinSpaced(2000, 1e-3, 2.0 * std::numbers::pi * band_hz);
  const Eigen::VectorXcd h_full = model::TopAccelerationResponse(all, omega);
  const double h_peak = h_full.cwiseAbs().maxCoeff();

  study.needed = n;
  bool found = false;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const int r = counts[i];
    ModeCountRow row;
    row.modes = r;
    row.highest_kept_hz = setup.building.modes().frequency_hz(r - 1);
    const model::ModalModel reduced = model::ReduceModes(setup.building, r);
    row.response_error =
        (model::TopAccelerationResponse(reduced, omega) - h_full).cwiseAbs().maxCoeff() / h_peak;
    const PairResult p = RunWithModes(setup, r);
    row.controlled_stable = p.controlled.stable;
    row.uncontrolled_peak_error = RelativeError(p.uncontrolled.peak_top_accel_mps2,
                                                study.full.uncontrolled.peak_top_accel_mps2);
    row.uncontrolled_rms_error = RelativeError(p.uncontrolled.rms_top_accel_mps2,
                                               study.full.uncontrolled.rms_top_accel_mps2);
    row.controlled_peak_error = RelativeError(p.controlled.peak_top_accel_mps2,
                                              study.full.controlled.peak_top_accel_mps2);
    row.controlled_rms_error = RelativeError(p.controlled.rms_top_accel_mps2,
                                             study.full.controlled.rms_top_accel_mps2);
    if (!found && row.WorstRunError() <= accuracy) {
      study.needed = r;
      found = true;
    }
    study.rows.push_back(row);
    if (progress) progress(static_cast<int>(i) + 2, total);
  }
  return study;
}

}  // namespace amdtdc::sim
