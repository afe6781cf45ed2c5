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
  if (!std::isfinite(force)) {
    ++s.rejected_commands;
    force = 0.0;
  }
  force = std::clamp(force, -actuator_.force_limit_n, actuator_.force_limit_n);

  const Eigen::Map<const Eigen::VectorXd> w(wind_row, wind_columns_);
  s.scratch.noalias() = model_.ad * s.z;
  s.scratch.noalias() += b_force_ * force;
  s.scratch.noalias() += b_wind_ * w;
  s.z.swap(s.scratch);

  s.accel_top_mps2 = c_top_.dot(s.z) + d_top_force_ * force + d_top_wind_.dot(w);
  s.applied_force_n = force;
  ++s.k;
  if (floor_accel) {
    floor_accel->noalias() = model_.ca * s.z;
    floor_accel->noalias() += model_.da.col(0) * force;
    floor_accel->noalias() += d_wind_ * w;
  }
}

}  // namespace amdtdc::sim
