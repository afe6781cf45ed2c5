#include "amdtdc/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amdtdc::sim {

Plant::Plant(const model::DiscreteModel& model, const ActuatorParams& actuator, int wind_columns)
    : model_(model), actuator_(actuator), n_(model.n), wind_columns_(wind_columns) {
  if (wind_columns != 1 && wind_columns != n_) {
    throw std::invalid_argument("Plant: wind_columns must be 1 or the number of floors");
  }
  if (actuator.delay_steps < 0) throw std::invalid_argument("Plant: delay_steps must be >= 0");
  b_force_ = model_.bd.col(0);
  const Eigen::MatrixXd bw = model_.bd.rightCols(n_);
  const Eigen::MatrixXd dw = model_.da.rightCols(n_);
  if (wind_columns == 1) {
    b_wind_ = bw.rowwise().sum();
    d_wind_ = dw.rowwise().sum();
  } else {
    b_wind_ = bw;
    d_wind_ = dw;
  }
  c_top_ = model_.ca.row(n_ - 1);
  d_top_force_ = model_.da(n_ - 1, 0);
  d_top_wind_ = d_wind_.row(n_ - 1);
}

PlantState Plant::InitialState() const {
  PlantState s;
  s.z = Eigen::VectorXd::Zero(2 * n_);
  s.scratch = Eigen::VectorXd::Zero(2 * n_);
  s.pipeline.assign(static_cast<std::size_t>(actuator_.delay_steps), 0.0);
  return s;
}

void Plant::Step(PlantState& s, double command_n, const double* wind_row,
                 Eigen::VectorXd* floor_accel) const {
  double force = command_n;
  if (!s.pipeline.empty()) {
    force = s.pipeline[s.head];
    s.pipeline[s.head] = command_n;
    s.head = (s.head + 1) % s.pipeline.size();
  }
  force = Limit(s, force);
  const Eigen::Map<const Eigen::VectorXd> w(wind_row, wind_columns_);
  s.scratch.noalias() = model_.ad * s.z;
  s.scratch.noalias() += b_force_ * force;
  s.scratch.noalias() += b_wind_ * w;
  s.z.swap(s.scratch);
  CompleteSample(s, force, wind_row, floor_accel);
}

double Plant::Limit(PlantState& s, double command_n) const {
  if (!std::isfinite(command_n)) {
    ++s.rejected_commands;
    return 0.0;
  }
  return std::clamp(command_n, -actuator_.force_limit_n, actuator_.force_limit_n);
}

void Plant::CompleteSample(PlantState& s, double force_n, const double* wind_row,
                           Eigen::VectorXd* floor_accel) const {
  const Eigen::Map<const Eigen::VectorXd> w(wind_row, wind_columns_);
  s.accel_top_mps2 = c_top_.dot(s.z) + d_top_force_ * force_n + d_top_wind_.dot(w);
  s.applied_force_n = force_n;
  ++s.k;
  if (floor_accel) {
    floor_accel->noalias() = model_.ca * s.z;
    floor_accel->noalias() += model_.da.col(0) * force_n;
    floor_accel->noalias() += d_wind_ * w;
  }
}

Plant::PartialSteps Plant::MakePartialSteps(const model::Building& building, int levels) const {
  if (levels < 0 || levels > 20) throw std::invalid_argument("Plant: levels must be in 0..20");
  PartialSteps steps;
  steps.levels = levels;
  steps.pow2.reserve(static_cast<std::size_t>(levels) + 1);
  for (int b = 0; b <= levels; ++b) {
    const model::DiscreteModel part =
        model::DiscretizeZoh(building, model_.dt_s * static_cast<double>(1 << b) / (1 << levels));
    const Eigen::MatrixXd bw = part.bd.rightCols(n_);
    steps.pow2.push_back(PartialStep{part.ad, part.bd.col(0),
                                     wind_columns_ == 1 ? Eigen::MatrixXd(bw.rowwise().sum()) : bw});
  }
  return steps;
}

void Plant::AdvancePartial(PlantState& s, const PartialSteps& steps, int units, double force_n,
                           const double* wind_row) const {
  const Eigen::Map<const Eigen::VectorXd> w(wind_row, wind_columns_);
  for (int b = steps.levels; b >= 0 && units > 0; --b) {
    if ((units & (1 << b)) == 0) continue;
    const PartialStep& step = steps.pow2[static_cast<std::size_t>(b)];
    s.scratch.noalias() = step.ad * s.z;
    s.scratch.noalias() += step.b_force * force_n;
    s.scratch.noalias() += step.b_wind * w;
    s.z.swap(s.scratch);
    units -= 1 << b;
  }
}

}  // namespace amdtdc::sim
