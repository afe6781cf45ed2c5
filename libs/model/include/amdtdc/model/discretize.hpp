#pragma once

#include <Eigen/Dense>

#include "amdtdc/model/building.hpp"

namespace amdtdc::model {

/// Exact zero-order-hold discretisation of a building at period dt.
///
/// Continuous state z = [x; ẋ] (2n), inputs u = [f; F_e] (1 + n): the control force f on the
/// top floor and the external force on every floor, both held constant over a period:
///   ż = A z + B u,  A = [0 I; −M⁻¹K −M⁻¹C],  B = [0 0; M⁻¹e_n M⁻¹].
/// Then z_{k+1} = Ad z_k + Bd u_k with Ad = e^{A dt}, Bd = ∫₀^dt e^{A s} ds B, computed
/// together from the exponential of the augmented matrix [A B; 0 0]·dt.
/// Accelerations have direct feedthrough: ẍ(t) = Ca z(t) + Da u(t) with Ca = [−M⁻¹K −M⁻¹C],
/// Da = [M⁻¹e_n M⁻¹].
struct DiscreteModel {
  double dt_s = 0.0;
  int n = 0;                ///< degrees of freedom (floors)
  Eigen::MatrixXd ad;       ///< 2n × 2n
  Eigen::MatrixXd bd;       ///< 2n × (1 + n); column 0 is the control force
  Eigen::MatrixXd ca;       ///< n × 2n acceleration output
  Eigen::MatrixXd da;       ///< n × (1 + n) acceleration feedthrough
};

/// Discretises exactly (ZOH) at dt_s > 0. Throws std::invalid_argument for dt_s <= 0.
DiscreteModel DiscretizeZoh(const Building& building, double dt_s);

/// Continuous-time matrices A (2n×2n) and B (2n×(1+n)) as defined above.
void ContinuousStateSpace(const Building& building, Eigen::MatrixXd& a, Eigen::MatrixXd& b);

}  // namespace amdtdc::model
