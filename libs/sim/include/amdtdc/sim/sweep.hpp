#pragma once

#include <functional>
#include <string>
#include <vector>

#include "amdtdc/sim/simulator.hpp"

namespace amdtdc::sim {

struct SweepPoint {
  double bhat_over_b = 0.0;
  RunMetrics controlled;
};

struct SweepResult {
  RunMetrics uncontrolled;
  std::vector<SweepPoint> points;  ///< in the order of the ratios given
};

/// `count` ratios spaced evenly in log from lo to hi inclusive (count ≥ 2), e.g. 0.51:8000:30.
std::vector<double> LogSpace(double lo, double hi, int count);

/// Runs the uncontrolled twin once, then one controlled run per ratio b̂/b on `threads`
/// worker threads (0: all cores). Calls on_point_done after each run, from any thread.
SweepResult RunSweep(const SimSetup& setup, const std::vector<double>& ratios, int threads,
                     const std::function<void()>& on_point_done = {});

}  // namespace amdtdc::sim
