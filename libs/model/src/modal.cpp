#include "amdtdc/model/modal.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "amdtdc/common/error.hpp"
#include "internal/format.hpp"

namespace amdtdc::model {

ModalModel ReduceModes(const Building& building, int kept) {
  const int n = building.dofs();
  if (kept < 1 || kept > n) {
    throw InputError("building.modes = " + std::to_string(kept) + ": must be in 1.." +
                     std::to_string(n) + " (the building has " + std::to_string(n) +
                     " modes)");
  }
  const ModalProperties& p = building.modes();
  // Mass-normalised shapes, whatever the normalisation ModalAnalysis reported.
  Eigen::MatrixXd psi = p.shapes;
  for (int j = 0; j < n; ++j) psi.col(j) /= std::sqrt(p.modal_mass_kg(j));

  // The truncated modes' static deflection under a unit top-floor force and their share of
  // the top-floor input gain, summed mode by mode (not as K⁻¹ e_n minus the kept modes, which
  // would cancel when little is truncated).
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  double gain = 0.0, weight = 0.0, weighted_xi = 0.0;
  for (int j = kept; j < n; ++j) {
    const double top = psi(n - 1, j);
    const double w2 = p.omega_rad_s(j) * p.omega_rad_s(j);
    v += psi.col(j) * (top / w2);
    gain += top * top;
    weight += top * top / w2;
    weighted_xi += p.damping_ratio(j) * top * top / w2;
  }
  // A truncated part that hardly moves the top floor (nothing truncated, or only modes
  // localised low in a graded tower) needs no residual.
  const bool residual = kept < n && gain > 1e-14 * p.b_r;

  ModalModel m;
  m.n = n;
  m.kept = kept;
  m.residual = residual;
  const int coords = kept + (residual ? 1 : 0);
  m.omega.resize(coords);
  m.xi.resize(coords);
  m.shapes.resize(n, coords);
  m.omega.head(kept) = p.omega_rad_s.head(kept);
  m.xi.head(kept) = p.damping_ratio.head(kept);
  m.shapes.leftCols(kept) = psi.leftCols(kept);
  if (residual) {
    const double stiffness = v(n - 1);  // = weight
    const double mass = stiffness * stiffness / gain;
    m.omega(kept) = std::sqrt(gain / stiffness);
    m.xi(kept) = weighted_xi / weight;
    m.shapes.col(kept) = v / std::sqrt(mass);
  }
  return m;
}

ModalStep DiscretizeModal(const ModalModel& model, double h_s) {
  if (!(std::isfinite(h_s) && h_s > 0.0)) {
    throw std::invalid_argument("DiscretizeModal: h_s = " + internal::FormatNumber(h_s) +
                                ": must be finite and > 0");
  }
  const int m = model.coordinates();
  ModalStep s;
  for (Eigen::ArrayXd* a : {&s.a11, &s.a12, &s.a21, &s.a22, &s.b1, &s.b2}) a->resize(m);
  for (int j = 0; j < m; ++j) {
    const double w = model.omega(j);
    Eigen::Matrix3d aug = Eigen::Matrix3d::Zero();
    aug(0, 1) = 1.0;
    aug(1, 0) = -w * w;
    aug(1, 1) = -2.0 * model.xi(j) * w;
    aug(1, 2) = 1.0;
    const Eigen::Matrix3d e = (aug * h_s).exp();
    s.a11(j) = e(0, 0);
    s.a12(j) = e(0, 1);
    s.a21(j) = e(1, 0);
    s.a22(j) = e(1, 1);
    s.b1(j) = e(0, 2);
    s.b2(j) = e(1, 2);
  }
  return s;
}

Eigen::VectorXcd TopAccelerationResponse(const ModalModel& model, const Eigen::VectorXd& omega) {
  const int n = model.n;
  Eigen::VectorXcd h = Eigen::VectorXcd::Zero(omega.size());
  for (int j = 0; j < model.coordinates(); ++j) {
    const double top = model.shapes(n - 1, j);
    const double wj = model.omega(j);
    const double gain = top * top;
    for (Eigen::Index i = 0; i < omega.size(); ++i) {
      const double w = omega(i);
      h(i) += gain * (-w * w) / std::complex<double>(wj * wj - w * w, 2.0 * model.xi(j) * wj * w);
    }
  }
  return h;
}

}  // namespace amdtdc::model
