#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <limits>
#include <vector>

#include "amdtdc/control/tdc.hpp"
#include "amdtdc/model/discretize.hpp"

namespace amdtdc::sim {

/// The actuator between the controller and the building.
struct ActuatorParams {
  /// Whole periods between a command and its effect: the command of sample k acts over
  /// [t_{k+d}, t_{k+d+1}). 0: it acts at once.
  int delay_steps = 0;
  /// |applied force| ≤ limit (N); infinity for none.
  double force_limit_n = std::numeric_limits<double>::infinity();
};

/// What the plant exposes at sample k (time t_k = k dt): the true top-floor displacement and
/// velocity at t_k, the top-floor acceleration at t_k with the previous period's inputs still
/// acting (ẍ(t_k⁻), what an accelerometer sampled at t_k reads under zero-order hold), and the
/// force the actuator applied over that previous period.
struct PlantOutput {
  std::int64_t k = 0;
  double disp_m = 0.0;
  double vel_mps = 0.0;
  double accel_mps2 = 0.0;
  double applied_force_n = 0.0;
};

/// The plant's mutable state: building state z = [x; ẋ] at t_k and the actuator pipeline.
/// Sized by Plant::InitialState(); stepping it allocates nothing.
struct PlantState {
  std::int64_t k = 0;
  Eigen::VectorXd z;
  Eigen::VectorXd scratch;
  double accel_top_mps2 = 0.0;
  double applied_force_n = 0.0;
  std::vector<double> pipeline;  ///< commands not yet acting, ring buffer of delay_steps
  std::size_t head = 0;
  std::int64_t rejected_commands = 0;  ///< non-finite commands replaced by zero force
};

/// Building + actuator, stepped exactly (ZOH) at the control period. Immutable; the state is
/// a separate value, so one Plant serves any number of runs and threads.
class Plant {
 public:
  /// wind_columns: 1 (the same load on every floor) or n (one per floor).
  Plant(const model::DiscreteModel& model, const ActuatorParams& actuator, int wind_columns);

  PlantState InitialState() const;

  /// Advances from t_k to t_{k+1}: the command for sample k enters the actuator pipeline, the
  /// force leaving it (clamped to the limit; a non-finite one is rejected and counted, zero
  /// force acts instead) and the wind row of step k act over the period. If floor_accel is
  /// given, it receives every floor's acceleration at t_{k+1}⁻.
  void Step(PlantState& s, double command_n, const double* wind_row,
            Eigen::VectorXd* floor_accel = nullptr) const;

  /// Realtime pacing, where a command takes effect when it arrives: exact ZOH over any whole
  /// number of units of dt / 2^levels, composed from levels + 1 steps of 2^b units (b = 0 ..
  /// levels): holding the inputs, the ZOH transitions compose exactly (e^{A(t₁+t₂)} =
  /// e^{At₁}e^{At₂}). So memory and start-up are levels + 1 matrix exponentials whatever the
  /// resolution, and a part of u units costs at most popcount(u) ≤ levels + 1 updates.
  struct PartialStep {
    Eigen::MatrixXd ad;
    Eigen::VectorXd b_force;
    Eigen::MatrixXd b_wind;
  };
  struct PartialSteps {
    int levels = 0;                    ///< a unit is dt / 2^levels
    std::vector<PartialStep> pow2;     ///< pow2[b]: the ZOH step over 2^b units
    int units() const { return 1 << levels; }  ///< units in a period
  };
  /// Builds the partial steps of this plant's building (levels in 0..20, e.g. 10: units of
  /// 0.98 µs at 1 ms). `building` must be the one `model` was discretised from.
  PartialSteps MakePartialSteps(const model::Building& building, int levels) const;

  /// Integrates `units` units of the period (0 ≤ units ≤ steps.units()) with `force_n`
  /// (already limited) and the wind row held.
  void AdvancePartial(PlantState& s, const PartialSteps& steps, int units, double force_n,
                      const double* wind_row) const;
  /// Ends the period after AdvancePartial calls that covered it: takes the acceleration sample
  /// with `force_n` acting, records it as the applied force, and advances k.
  void CompleteSample(PlantState& s, double force_n, const double* wind_row,
                      Eigen::VectorXd* floor_accel = nullptr) const;
  /// The force the actuator applies for a command: clamped to the limit; a non-finite command
  /// is rejected (counted in s.rejected_commands) and zero force acts instead.
  double Limit(PlantState& s, double command_n) const;

  PlantOutput Output(const PlantState& s) const {
    return PlantOutput{s.k, s.z[n_ - 1], s.z[2 * n_ - 1], s.accel_top_mps2, s.applied_force_n};
  }

  int dofs() const { return n_; }
  const model::DiscreteModel& model() const { return model_; }
  const ActuatorParams& actuator() const { return actuator_; }

 private:
  model::DiscreteModel model_;
  ActuatorParams actuator_;
  int n_;
  int wind_columns_;
  Eigen::VectorXd b_force_;   ///< Bd column of the control force
  Eigen::MatrixXd b_wind_;    ///< Bd wind columns (2n × n), or their row sum (2n × 1)
  Eigen::RowVectorXd c_top_;  ///< top-floor acceleration row of Ca
  double d_top_force_;        ///< top-floor feedthrough of the control force
  Eigen::RowVectorXd d_top_wind_;
  Eigen::MatrixXd d_wind_;    ///< all-floor wind feedthrough, matched to wind_columns
};

/// The sensor of the offline simulator: passes the plant outputs through unchanged.
inline control::Measurement Sample(const PlantOutput& o) {
  return control::Measurement{o.k, o.disp_m, o.vel_mps, o.accel_mps2, o.applied_force_n};
}

}  // namespace amdtdc::sim
