#include "amdtdc/model/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include "amdtdc/common/error.hpp"
#include "internal/format.hpp"

namespace amdtdc::model {
namespace {

using internal::FormatNumber;
using internal::Indexed;

constexpr const char* kMassFlag = "--masses-kg";
constexpr const char* kFreqFlag = "--freqs-hz";
constexpr const char* kToleranceFlag = "--tolerance";

// Random starts: log-uniform story stiffness shapes spanning kStartSpread² (max/min up to 100),
// from a fixed seed so the list of solutions found is the same on every run and platform.
constexpr int kRandomStarts = 400;
constexpr double kStartSpread = 10.0;
constexpr std::uint64_t kStartSeed = 20240521;
// Levenberg–Marquardt on log k; residuals are log λ_j − log λ_j_target.
constexpr int kMaxIterations = 100;
constexpr double kStopResidual = 1e-14;  // about 5e-15 relative frequency error
constexpr double kMaxLogStep = 2.0;      // at most a factor e² per stiffness per iteration
constexpr double kInitialDamping = 1e-3;
constexpr double kMinDamping = 1e-12;
constexpr double kMaxDamping = 1e10;
// Two solutions are the same if no story stiffness differs by more than this (relative).
constexpr double kDistinctRelTol = 1e-6;
// Slack for "non-increasing" and for ties of the max/min ratio, far above rounding and far
// below any physical difference.
constexpr double kRuleRelTol = 1e-9;

struct Spectrum {
  Eigen::VectorXd lambda;  // ω_j², ascending
  Eigen::MatrixXd shapes;  // mass-normalised: φ_jᵀ M φ_j = 1
};

// K φ = λ M φ for the shear chain, via the symmetric tridiagonal M^-1/2 K M^-1/2.
Spectrum SolveChain(const Eigen::VectorXd& inv_sqrt_m, const Eigen::VectorXd& k) {
  const Eigen::Index n = k.size();
  Eigen::VectorXd diag(n);
  Eigen::VectorXd sub(std::max<Eigen::Index>(n - 1, 0));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double above = i + 1 < n ? k(i + 1) : 0.0;
    diag(i) = (k(i) + above) * inv_sqrt_m(i) * inv_sqrt_m(i);
    if (i + 1 < n) sub(i) = -k(i + 1) * inv_sqrt_m(i) * inv_sqrt_m(i + 1);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver;
  solver.computeFromTridiagonal(diag, sub, Eigen::ComputeEigenvectors);
  return {solver.eigenvalues(), inv_sqrt_m.asDiagonal() * solver.eigenvectors()};
}

// ∂ log λ_j / ∂ log k_i = k_i (φ_j(i) − φ_j(i−1))² / λ_j: the share of mode j's strain energy
// stored in story i (each row sums to 1).
Eigen::MatrixXd LogJacobian(const Spectrum& s, const Eigen::VectorXd& k) {
  const Eigen::Index n = k.size();
  Eigen::MatrixXd j(n, n);
  for (Eigen::Index mode = 0; mode < n; ++mode) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double drift = s.shapes(i, mode) - (i > 0 ? s.shapes(i - 1, mode) : 0.0);
      j(mode, i) = k(i) * drift * drift / s.lambda(mode);
    }
  }
  return j;
}

struct Problem {
  Eigen::VectorXd inv_sqrt_m;
  Eigen::VectorXd log_target;  // log λ_target, ascending
  Eigen::VectorXd target_hz;   // ascending
};

Eigen::VectorXd Residual(const Problem& p, const Spectrum& s) {
  return s.lambda.cwiseMax(std::numeric_limits<double>::min()).array().log().matrix() -
         p.log_target;
}

// Levenberg–Marquardt from log-stiffness y; returns the final y (converged or not).
Eigen::VectorXd Solve(const Problem& p, Eigen::VectorXd y) {
  Spectrum s = SolveChain(p.inv_sqrt_m, y.array().exp().matrix());
  Eigen::VectorXd r = Residual(p, s);
  double cost = r.squaredNorm();
  double mu = kInitialDamping;
  for (int iter = 0; iter < kMaxIterations && r.cwiseAbs().maxCoeff() > kStopResidual; ++iter) {
    const Eigen::MatrixXd jac = LogJacobian(s, y.array().exp().matrix());
    const Eigen::MatrixXd h = jac.transpose() * jac;
    const Eigen::VectorXd g = jac.transpose() * r;
    bool improved = false;
    while (!improved && mu <= kMaxDamping) {
      Eigen::MatrixXd lhs = h;
      lhs.diagonal() += mu * h.diagonal();
      Eigen::VectorXd step = -lhs.ldlt().solve(g);
      const double longest = step.cwiseAbs().maxCoeff();
      if (!std::isfinite(longest)) {
        mu *= 10.0;
        continue;
      }
      if (longest > kMaxLogStep) step *= kMaxLogStep / longest;
      const Eigen::VectorXd y_new = y + step;
      Spectrum s_new = SolveChain(p.inv_sqrt_m, y_new.array().exp().matrix());
      Eigen::VectorXd r_new = Residual(p, s_new);
      const double cost_new = r_new.squaredNorm();
      if (cost_new < cost) {
        y = y_new;
        s = std::move(s_new);
        r = std::move(r_new);
        cost = cost_new;
        mu = std::max(mu * 0.1, kMinDamping);
        improved = true;
      } else {
        mu *= 10.0;
      }
    }
    if (!improved) break;  // a local minimum, or rounding floor reached
  }
  return y;
}

std::vector<Eigen::VectorXd> StartShapes(const std::vector<double>& mass) {
  const auto n = static_cast<Eigen::Index>(mass.size());
  std::vector<Eigen::VectorXd> shapes;
  shapes.push_back(Eigen::VectorXd::Ones(n));
  Eigen::VectorXd decreasing(n), increasing(n), carried(n);
  double above = 0.0;
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    decreasing(i) = static_cast<double>(n - i);
    increasing(i) = static_cast<double>(i + 1);
    above += mass[static_cast<std::size_t>(i)];
    carried(i) = above;  // stiffness proportional to the weight a story carries
  }
  shapes.push_back(decreasing);
  shapes.push_back(increasing);
  shapes.push_back(carried);
  // Raw mt19937_64 output (fully specified by the standard) rather than a distribution, whose
  // algorithm is implementation-defined: same starts on every platform.
  std::mt19937_64 rng(kStartSeed);
  const double log_spread = std::log(kStartSpread);
  for (int s = 0; s < kRandomStarts; ++s) {
    Eigen::VectorXd shape(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
      shape(i) = std::exp(log_spread * (2.0 * u - 1.0));
    }
    shapes.push_back(shape);
  }
  return shapes;
}

bool SameSolution(const std::vector<double>& a, const std::vector<double>& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::abs(a[i] - b[i]) > kDistinctRelTol * std::max(a[i], b[i])) return false;
  }
  return true;
}

bool NonIncreasing(const std::vector<double>& k) {
  for (std::size_t i = 0; i + 1 < k.size(); ++i) {
    if (k[i + 1] > k[i] * (1.0 + kRuleRelTol)) return false;
  }
  return true;
}

double SpreadRatio(const std::vector<double>& k) {
  const auto [lo, hi] = std::minmax_element(k.begin(), k.end());
  return *hi / *lo;
}

int Choose(const std::vector<StiffnessSolution>& solutions) {
  const bool any_monotone = std::any_of(solutions.begin(), solutions.end(), [](const auto& s) {
    return NonIncreasing(s.story_stiffness_n_per_m);
  });
  int best = -1;
  for (int i = 0; i < static_cast<int>(solutions.size()); ++i) {
    const auto& k = solutions[static_cast<std::size_t>(i)].story_stiffness_n_per_m;
    if (any_monotone && !NonIncreasing(k)) continue;
    if (best < 0) {
      best = i;
      continue;
    }
    const auto& b = solutions[static_cast<std::size_t>(best)];
    const double ratio = SpreadRatio(k);
    const double best_ratio = SpreadRatio(b.story_stiffness_n_per_m);
    const bool tie = std::abs(ratio - best_ratio) <= kRuleRelTol * best_ratio;
    if ((!tie && ratio < best_ratio) ||
        (tie && solutions[static_cast<std::size_t>(i)].max_relative_error < b.max_relative_error)) {
      best = i;
    }
  }
  return best;
}

void CheckPositive(const std::vector<double>& values, const char* flag) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!(std::isfinite(values[i]) && values[i] > 0.0)) {
      throw InputError(Indexed(flag, i) + " = " + FormatNumber(values[i]) +
                       (std::isfinite(values[i]) ? ": must be > 0" : ": must be finite and > 0"));
    }
  }
}

void ValidateInputs(const std::vector<double>& mass, const std::vector<double>& freq,
                    double tolerance) {
  if (mass.empty()) {
    throw InputError(std::string(kMassFlag) + " is empty: expected one floor mass (kg) per floor");
  }
  CheckPositive(mass, kMassFlag);
  if (freq.size() != mass.size()) {
    throw InputError(std::string(kFreqFlag) + " has " + std::to_string(freq.size()) +
                     " entries: expected " + std::to_string(mass.size()) +
                     " (one per floor, as many as " + kMassFlag + ")");
  }
  CheckPositive(freq, kFreqFlag);
  for (std::size_t i = 0; i < freq.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (freq[i] == freq[j]) {
        throw InputError(Indexed(kFreqFlag, i) + " = " + FormatNumber(freq[i]) + " repeats " +
                         Indexed(kFreqFlag, j) +
                         ": the frequencies of a shear building are distinct");
      }
    }
  }
  if (!(std::isfinite(tolerance) && tolerance > 0.0)) {
    throw InputError(std::string(kToleranceFlag) + " = " + FormatNumber(tolerance) +
                     ": must be finite and > 0");
  }
}

}  // namespace

FitResult FitShearStiffness(const std::vector<double>& floor_mass_kg,
                            const std::vector<double>& target_frequency_hz, double tolerance) {
  ValidateInputs(floor_mass_kg, target_frequency_hz, tolerance);
  const auto n = static_cast<Eigen::Index>(floor_mass_kg.size());
  std::vector<double> sorted_hz = target_frequency_hz;
  std::sort(sorted_hz.begin(), sorted_hz.end());

  Problem p;
  p.inv_sqrt_m.resize(n);
  p.log_target.resize(n);
  p.target_hz = Eigen::Map<const Eigen::VectorXd>(sorted_hz.data(), n);
  // det K = Π k_i for the chain, so Π k_i = Π m_i λ_i at every solution: each start is scaled
  // onto that (linear, in log k) constraint.
  double log_product = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double m = floor_mass_kg[static_cast<std::size_t>(i)];
    p.inv_sqrt_m(i) = 1.0 / std::sqrt(m);
    p.log_target(i) = 2.0 * std::log(2.0 * std::numbers::pi * p.target_hz(i));
    log_product += std::log(m) + p.log_target(i);
  }

  FitResult result;
  for (const Eigen::VectorXd& shape : StartShapes(floor_mass_kg)) {
    Eigen::VectorXd y = shape.array().log().matrix();
    y.array() += (log_product - y.sum()) / static_cast<double>(n);
    y = Solve(p, y);

    StiffnessSolution sol;
    const Eigen::VectorXd k = y.array().exp().matrix();
    const Eigen::VectorXd f_hz =
        SolveChain(p.inv_sqrt_m, k).lambda.cwiseMax(0.0).cwiseSqrt() / (2.0 * std::numbers::pi);
    sol.story_stiffness_n_per_m.assign(k.data(), k.data() + n);
    sol.frequency_hz.assign(f_hz.data(), f_hz.data() + n);
    sol.max_relative_error = ((f_hz - p.target_hz).array().abs() / p.target_hz.array()).maxCoeff();
    if (!(sol.max_relative_error <= tolerance)) continue;

    auto same = std::find_if(result.solutions.begin(), result.solutions.end(), [&](const auto& s) {
      return SameSolution(s.story_stiffness_n_per_m, sol.story_stiffness_n_per_m);
    });
    if (same == result.solutions.end()) {
      result.solutions.push_back(std::move(sol));
    } else if (sol.max_relative_error < same->max_relative_error) {
      *same = std::move(sol);
    }
  }
  std::sort(result.solutions.begin(), result.solutions.end(), [](const auto& a, const auto& b) {
    return a.story_stiffness_n_per_m < b.story_stiffness_n_per_m;
  });
  result.chosen = Choose(result.solutions);
  return result;
}

}  // namespace amdtdc::model
