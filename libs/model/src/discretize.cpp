#include "amdtdc/model/discretize.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "internal/format.hpp"

namespace amdtdc::model {

void ContinuousStateSpace(const Building& building, Eigen::MatrixXd& a, Eigen::MatrixXd& b) {
  const int n = building.dofs();
  const Eigen::LLT<Eigen::MatrixXd> m_llt(building.mass());
  a = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  a.topRightCorner(n, n).setIdentity();
  a.bottomLeftCorner(n, n) = -m_llt.solve(building.stiffness());
  a.bottomRightCorner(n, n) = -m_llt.solve(building.damping());
  b = Eigen::MatrixXd::Zero(2 * n, 1 + n);
  b.bottomRightCorner(n, n) = m_llt.solve(Eigen::MatrixXd::Identity(n, n));
  b.bottomLeftCorner(n, 1) = b.bottomRightCorner(n, n).col(n - 1);
}

DiscreteModel DiscretizeZoh(const Building& building, double dt_s) {
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("DiscretizeZoh: dt_s = " + internal::FormatNumber(dt_s) +
                                ": must be finite and > 0");
  }
  const int n = building.dofs();
  Eigen::MatrixXd a, b;
  ContinuousStateSpace(building, a, b);

  // The zero bottom block rows stay exactly zero through the Padé products and solve, so Bd
  // keeps its own relative accuracy although B (∝ 1/mass) is far smaller than A.
  const int states = 2 * n;
  const int inputs = 1 + n;
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(states + inputs, states + inputs);
  augmented.topLeftCorner(states, states) = a * dt_s;
  augmented.topRightCorner(states, inputs) = b * dt_s;
  const Eigen::MatrixXd e = augmented.exp();

  DiscreteModel d;
  d.dt_s = dt_s;
  d.n = n;
  d.ad = e.topLeftCorner(states, states);
  d.bd = e.topRightCorner(states, inputs);
  d.ca = a.bottomRows(n);
  d.da = b.bottomRows(n);
  return d;
}

}  // namespace amdtdc::model
