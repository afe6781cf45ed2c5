#include "amdtdc/model/tower.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/error.hpp"
#include "amdtdc/common/format.hpp"
#include "internal/format.hpp"

namespace amdtdc::model {
namespace {

using internal::FormatNumber;
using internal::Indexed;

// α = GA H² / EI is searched over [e^kLogAlphaLow, e^kLogAlphaHigh]. The cantilever's tip
// compliance H³/(3EI) + H/GA is bending over shear in the ratio α/3: 5e-9 at the low end (a
// shear chain), 3e13 at the high end (pure bending), so the two ends give the limits of the
// frequency ratios. Bisection stops when the bracket is below kLogAlphaTol or after
// kMaxBisections.
constexpr double kLogAlphaLow = -18.0;  // ln 1.5e-8
constexpr double kLogAlphaHigh = 32.0;  // ln 7.9e13
constexpr double kLogAlphaTol = 1e-13;
constexpr int kMaxBisections = 200;
// The update must reproduce the targets to this (relative frequency); tests ask the same.
constexpr double kTargetRelTol = 1e-9;
constexpr int kCsvDigits = 17;  // every double reads back bit-exactly
// The fitted EI and GA are rounded to this many significant digits. The eigen-solver gives
// λ₁ to ~eps·λ_max, ~1e-11 relative for a 76-floor tower, and machines with another vector
// width differ in those last digits; rounded, the section and so the files are the same
// everywhere. The update then sets f₁ and f_m exactly.
constexpr int kSectionDigits = 8;

struct Spectrum {
  Eigen::VectorXd lambda;  // ω², ascending
  Eigen::MatrixXd shapes;  // mass-normalised, empty when not asked for
};

Spectrum Solve(const Eigen::MatrixXd& k, const Eigen::MatrixXd& m, bool shapes) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      k, m, (shapes ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly) | Eigen::Ax_lBx);
  if (solver.info() != Eigen::Success) {
    throw std::runtime_error("tower: the eigenvalue solver did not converge");
  }
  Spectrum s{solver.eigenvalues(), {}};
  if (shapes) s.shapes = solver.eigenvectors();
  return s;
}

double HzOf(double lambda) { return std::sqrt(lambda) / (2.0 * std::numbers::pi); }
double LambdaOf(double hz) {
  const double omega = 2.0 * std::numbers::pi * hz;
  return omega * omega;
}

double RoundSignificant(double value, int digits) {
  char buf[64];
  const auto [end, ec] =
      std::to_chars(buf, buf + sizeof buf, value, std::chars_format::scientific, digits - 1);
  double rounded = value;
  std::from_chars(buf, end, rounded);
  return rounded;
}

void RequirePositive(const std::string& field, double value) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw InputError(field + " = " + FormatNumber(value) + ": must be a finite number > 0");
  }
}

// Targets > 0, increasing, between min_count and max_count of them.
void ValidateTargets(const std::vector<double>& f, const std::string& field, std::size_t min_count,
                     std::size_t max_count, const std::string& why) {
  if (f.size() < min_count || f.size() > max_count) {
    throw InputError(field + " has " + std::to_string(f.size()) + " entries: expected " +
                     std::to_string(min_count) + " to " + std::to_string(max_count) + why);
  }
  for (std::size_t i = 0; i < f.size(); ++i) {
    RequirePositive(Indexed(field, i), f[i]);
    if (i > 0 && !(f[i] > f[i - 1])) {
      throw InputError(Indexed(field, i) + " = " + FormatNumber(f[i]) + ": must be greater than " +
                       Indexed(field, i - 1) + " = " + FormatNumber(f[i - 1]) +
                       " (lowest mode first, increasing)");
    }
  }
}

// f_mode / f_1 of the uniform cantilever with GA H² / EI = e^log_alpha (scale-free).
double FrequencyRatio(const TowerSpec& spec, const Eigen::MatrixXd& m, Eigen::Index mode,
                      double log_alpha) {
  const double h2 = spec.height_m * spec.height_m;
  const Eigen::VectorXd lambda =
      Solve(CantileverStiffnessMatrix(spec.floors, spec.height_m, 1.0, std::exp(log_alpha) / h2), m,
            false)
          .lambda;
  return std::sqrt(lambda(mode) / lambda(0));
}

// The ln(GA H² / EI) whose beam has the ratio of the last target to the first.
double FitLogAlpha(const TowerSpec& spec, const TowerFieldNames& names, const Eigen::MatrixXd& m) {
  const std::vector<double>& f = spec.target_frequencies_hz;
  const Eigen::Index last = static_cast<Eigen::Index>(f.size()) - 1;
  const double target = f.back() / f.front();
  double lo = kLogAlphaLow, hi = kLogAlphaHigh;
  const double shear_limit = FrequencyRatio(spec, m, last, lo);
  const double bending_limit = FrequencyRatio(spec, m, last, hi);
  if (!(target > shear_limit && target < bending_limit)) {
    throw InputError(Indexed(names.target_frequencies_hz, f.size() - 1) + " = " +
                     FormatNumber(f.back()) + " is " + FormatSignificant(target, 6) + " times " +
                     Indexed(names.target_frequencies_hz, 0) + ": a uniform " +
                     std::to_string(spec.floors) + "-floor cantilever has its frequency " +
                     std::to_string(last + 1) + " between " + FormatSignificant(shear_limit, 6) +
                     " (shear chain) and " + FormatSignificant(bending_limit, 6) +
                     " (bending) times its first: change the first or the last target");
  }
  for (int i = 0; i < kMaxBisections && hi - lo > kLogAlphaTol; ++i) {
    const double mid = 0.5 * (lo + hi);
    (FrequencyRatio(spec, m, last, mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

void ValidateTowerSpec(const TowerSpec& spec, const TowerFieldNames& names) {
  if (spec.floors < 2 || spec.floors > kMaxTowerFloors) {
    throw InputError(names.floors + " = " + std::to_string(spec.floors) + ": must be in [2, " +
                     std::to_string(kMaxTowerFloors) + "]");
  }
  RequirePositive(names.height_m, spec.height_m);
  RequirePositive(names.total_mass_kg, spec.total_mass_kg);
  ValidateTargets(spec.target_frequencies_hz, names.target_frequencies_hz, 2,
                  static_cast<std::size_t>(spec.floors),
                  " (2 fix the section, at most one per floor: " + names.floors + " = " +
                      std::to_string(spec.floors) + ")");
}

Eigen::MatrixXd CantileverStiffnessMatrix(int floors, double height_m,
                                          double bending_stiffness_n_m2, double shear_stiffness_n) {
  if (floors < 1) {
    throw InputError("floors = " + std::to_string(floors) + ": must be >= 1");
  }
  RequirePositive("height_m", height_m);
  RequirePositive("bending_stiffness_n_m2", bending_stiffness_n_m2);
  RequirePositive("shear_stiffness_n", shear_stiffness_n);
  const Eigen::Index n = floors;
  const double h = height_m / floors;
  const double ei = bending_stiffness_n_m2;
  const double phi = 12.0 * ei / (shear_stiffness_n * h * h);
  const double c = ei / ((1.0 + phi) * h * h * h);
  Eigen::Matrix4d ke;
  ke << 12.0, 6.0 * h, -12.0, 6.0 * h,                              //
      6.0 * h, (4.0 + phi) * h * h, -6.0 * h, (2.0 - phi) * h * h,  //
      -12.0, -6.0 * h, 12.0, -6.0 * h,                              //
      6.0 * h, (2.0 - phi) * h * h, -6.0 * h, (4.0 + phi) * h * h;
  ke *= c;
  // Global DOFs: u_i at i−1, θ_i at n+i−1 (floor i = 1..n); the ground's are fixed (−1).
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  for (Eigen::Index storey = 0; storey < n; ++storey) {
    const Eigen::Index dof[4] = {storey - 1, storey == 0 ? -1 : n + storey - 1, storey, n + storey};
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        if (dof[a] >= 0 && dof[b] >= 0) full(dof[a], dof[b]) += ke(a, b);
      }
    }
  }
  const Eigen::LLT<Eigen::MatrixXd> rot(full.bottomRightCorner(n, n));
  Eigen::MatrixXd k =
      full.topLeftCorner(n, n) - full.topRightCorner(n, n) * rot.solve(full.bottomLeftCorner(n, n));
  return 0.5 * (k + k.transpose());
}

Eigen::MatrixXd UpdateLowestFrequencies(const Eigen::MatrixXd& mass_kg,
                                        const Eigen::MatrixXd& stiffness_n_per_m,
                                        const std::vector<double>& target_frequencies_hz,
                                        const std::string& field) {
  const std::vector<double>& f = target_frequencies_hz;
  const Eigen::Index n = stiffness_n_per_m.rows();
  ValidateTargets(f, field, 1, static_cast<std::size_t>(n), " (at most one per degree of freedom)");
  const Eigen::Index targets = static_cast<Eigen::Index>(f.size());
  const Spectrum before = Solve(stiffness_n_per_m, mass_kg, true);
  if (targets < n && !(LambdaOf(f.back()) < before.lambda(targets))) {
    throw InputError(Indexed(field, f.size() - 1) + " = " + FormatNumber(f.back()) +
                     ": must be below the frequency of mode " + std::to_string(targets + 1) +
                     " before the update, " + FormatSignificant(HzOf(before.lambda(targets)), 6) +
                     " Hz, or the modes would reorder: give fewer or lower targets");
  }
  Eigen::VectorXd shift(targets);
  for (Eigen::Index j = 0; j < targets; ++j) shift(j) = LambdaOf(f[j]) - before.lambda(j);
  const Eigen::MatrixXd m_phi = mass_kg * before.shapes.leftCols(targets);
  const Eigen::MatrixXd updated =
      stiffness_n_per_m + m_phi * shift.asDiagonal() * m_phi.transpose();
  Eigen::MatrixXd k = 0.5 * (updated + updated.transpose());

  if (Eigen::LLT<Eigen::MatrixXd>(k).info() != Eigen::Success) {
    throw InputError(field + ": the updated stiffness is not positive definite: check the targets");
  }
  const Eigen::VectorXd after = Solve(k, mass_kg, false).lambda;
  double worst = 0.0;
  for (Eigen::Index j = 0; j < targets; ++j) {
    worst = std::max(worst, std::abs(HzOf(after(j)) - f[j]) / f[j]);
  }
  if (!(worst <= kTargetRelTol)) {
    throw InputError(field + ": the updated stiffness reproduces the targets only to " +
                     FormatSignificant(worst, 3) + " relative (expected <= " +
                     FormatNumber(kTargetRelTol) + "): the problem is too ill-conditioned");
  }
  return k;
}

Tower BuildTower(const TowerSpec& spec, const TowerFieldNames& names) {
  ValidateTowerSpec(spec, names);
  const Eigen::Index n = spec.floors;
  const std::vector<double>& f = spec.target_frequencies_hz;

  Tower t;
  t.mass_kg = Eigen::MatrixXd::Identity(n, n) * (spec.total_mass_kg / spec.floors);

  const double alpha = std::exp(FitLogAlpha(spec, names, t.mass_kg));
  const double h2 = spec.height_m * spec.height_m;
  const double unit_lambda1 =
      Solve(CantileverStiffnessMatrix(spec.floors, spec.height_m, 1.0, alpha / h2), t.mass_kg,
            false)
          .lambda(0);
  const double ei = LambdaOf(f[0]) / unit_lambda1;
  t.bending_stiffness_n_m2 = RoundSignificant(ei, kSectionDigits);
  t.shear_stiffness_n = RoundSignificant(alpha * ei / h2, kSectionDigits);
  const Eigen::MatrixXd beam = CantileverStiffnessMatrix(
      spec.floors, spec.height_m, t.bending_stiffness_n_m2, t.shear_stiffness_n);
  t.beam_frequency_hz = Solve(beam, t.mass_kg, false).lambda.unaryExpr(&HzOf);
  t.stiffness_n_per_m = UpdateLowestFrequencies(t.mass_kg, beam, f, names.target_frequencies_hz);
  t.frequency_hz = Solve(t.stiffness_n_per_m, t.mass_kg, false).lambda.unaryExpr(&HzOf);
  return t;
}

void WriteMatrixCsv(const std::filesystem::path& path, const Eigen::MatrixXd& matrix) {
  std::string text;
  text.reserve(static_cast<std::size_t>(matrix.size()) * (kCsvDigits + 8));
  char buf[64];
  for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
    for (Eigen::Index c = 0; c < matrix.cols(); ++c) {
      const double v = matrix(r, c);
      if (!std::isfinite(v)) {
        throw std::invalid_argument(path.string() + ": entry (" + std::to_string(r) + ", " +
                                    std::to_string(c) + ") = " + FormatNumber(v) +
                                    ": only finite numbers can be written");
      }
      if (c > 0) text += ',';
      const auto [end, ec] =
          std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, kCsvDigits);
      text.append(buf, end);
    }
    text += '\n';
  }
  WriteFileAtomically(path, text);
}

}  // namespace amdtdc::model
