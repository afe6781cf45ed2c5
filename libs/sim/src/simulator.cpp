#include "amdtdc/sim/simulator.hpp"

#include <cmath>

namespace amdtdc::sim {

void MetricsAccumulator::Add(double top_accel_mps2, double top_disp_m, double applied_force_n) {
  peak_accel_ = std::max(peak_accel_, std::abs(top_accel_mps2));
  peak_disp_ = std::max(peak_disp_, std::abs(top_disp_m));
  peak_force_ = std::max(peak_force_, std::abs(applied_force_n));
  sum_accel2_ += top_accel_mps2 * top_accel_mps2;
  sum_force2_ += applied_force_n * applied_force_n;
  ++count_;
}

RunMetrics MetricsAccumulator::Finish() const {
  RunMetrics m;
  m.steps = count_;
  const double n = count_ > 0 ? static_cast<double>(count_) : 1.0;
  m.peak_top_accel_mps2 = peak_accel_;
  m.rms_top_accel_mps2 = std::sqrt(sum_accel2_ / n);
  m.peak_top_disp_m = peak_disp_;
  m.peak_force_n = peak_force_;
  m.rms_force_n = std::sqrt(sum_force2_ / n);
  return m;
}

namespace {

void Reserve(Recording::Channel& c, std::int64_t steps, int every, int n) {
  const auto rows = static_cast<std::size_t>(steps / every + 1);
  c.top_accel_mps2.reserve(rows);
  c.top_disp_m.reserve(rows);
  c.force_command_n.reserve(rows);
  c.force_applied_n.reserve(rows);
  c.floor_disp_m.reserve(rows * static_cast<std::size_t>(n));
  c.floor_accel_mps2.reserve(rows * static_cast<std::size_t>(n));
  c.top_accel_full_mps2.reserve(static_cast<std::size_t>(steps));
}

void Record(Recording::Channel& c, const PlantState& s, const PlantOutput& o, double command,
            const Eigen::VectorXd& floor_accel, int n) {
  c.top_accel_mps2.push_back(o.accel_mps2);
  c.top_disp_m.push_back(o.disp_m);
  c.force_command_n.push_back(command);
  c.force_applied_n.push_back(o.applied_force_n);
  for (int i = 0; i < n; ++i) c.floor_disp_m.push_back(s.z[i]);
  for (int i = 0; i < n; ++i) c.floor_accel_mps2.push_back(floor_accel[i]);
}

/// The loop shared by controlled and uncontrolled runs: sample k → command k → step.
template <typename CommandFn>
RunMetrics Run(const SimSetup& setup, const DivergenceLimits* limits, Recording::Channel* rec,
               int every, CommandFn&& command_for) {
  const Plant plant(setup.discrete, setup.actuator, setup.wind.columns());
  const int n = plant.dofs();
  PlantState s = plant.InitialState();
  Eigen::VectorXd floor_accel = Eigen::VectorXd::Zero(n);
  std::vector<double> ramped(static_cast<std::size_t>(setup.wind.columns()));
  if (rec) Reserve(*rec, setup.steps, every, n);
  MetricsAccumulator acc;
  RunMetrics stop;
  for (std::int64_t k = 0; k < setup.steps; ++k) {
    const PlantOutput out = plant.Output(s);
    if (limits) {
      const bool finite = std::isfinite(out.accel_mps2) && std::isfinite(out.disp_m);
      if (!finite || std::abs(out.accel_mps2) > limits->accel_mps2 ||
          std::abs(out.disp_m) > limits->disp_m) {
        stop.stable = false;
        stop.stopped_at_s = static_cast<double>(k) * setup.dt_s;
        stop.stop_reason = finite ? "top-floor response exceeded the divergence limit"
                                  : "top-floor response became non-finite";
        break;
      }
    }
    const double command = command_for(out);
    acc.Add(out.accel_mps2, out.disp_m, out.applied_force_n);
    if (rec) {
      rec->top_accel_full_mps2.push_back(out.accel_mps2);
      if (k % every == 0) Record(*rec, s, out, command, floor_accel, n);
    }
    const bool want_floors = rec && (k + 1) % every == 0;
    plant.Step(s, command, setup.wind.RampedRow(k, ramped.data()), want_floors ? &floor_accel : nullptr);
  }
  RunMetrics m = acc.Finish();
  m.stable = stop.stable;
  m.stopped_at_s = stop.stopped_at_s;
  m.stop_reason = stop.stop_reason;
  m.rejected_commands = s.rejected_commands;
  return m;
}

}  // namespace

DivergenceLimits DivergenceLimits::From(const RunMetrics& uncontrolled, double factor) {
  // A floor keeps the limits meaningful when the wind is (nearly) zero.
  return DivergenceLimits{factor * std::max(uncontrolled.peak_top_accel_mps2, 1e-6),
                          factor * std::max(uncontrolled.peak_top_disp_m, 1e-9)};
}

RunMetrics RunUncontrolled(const SimSetup& setup, Recording::Channel* rec, int every) {
  return Run(setup, nullptr, rec, every, [](const PlantOutput&) { return 0.0; });
}

RunMetrics RunControlled(const SimSetup& setup, const control::TdcParams& tdc,
                         const DivergenceLimits& limits, Recording::Channel* rec, int every) {
  const control::TdcController controller(tdc);
  control::TdcState state;
  return Run(setup, &limits, rec, every, [&](const PlantOutput& out) {
    return controller.Update(state, Sample(out));
  });
}

double PairResult::normalized_peak_accel() const {
  return controlled.peak_top_accel_mps2 / uncontrolled.peak_top_accel_mps2;
}

double PairResult::normalized_rms_accel() const {
  return controlled.rms_top_accel_mps2 / uncontrolled.rms_top_accel_mps2;
}

PairResult RunPair(const SimSetup& setup, Recording* rec) {
  PairResult r;
  const int every = rec ? rec->every : 1;
  r.uncontrolled = RunUncontrolled(setup, rec ? &rec->uncontrolled : nullptr, every);
  r.controlled = RunControlled(setup, setup.tdc,
                               DivergenceLimits::From(r.uncontrolled, setup.divergence_factor),
                               rec ? &rec->controlled : nullptr, every);
  return r;
}

}  // namespace amdtdc::sim
