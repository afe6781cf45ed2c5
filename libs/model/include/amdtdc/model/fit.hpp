#pragma once

#include <vector>

namespace amdtdc::model {

/// One set of story stiffnesses that reproduces target frequencies for given floor masses.
struct StiffnessSolution {
  std::vector<double> story_stiffness_n_per_m;  ///< bottom story first
  std::vector<double> frequency_hz;             ///< frequencies this set gives, ascending
  double max_relative_error = 0.0;              ///< max_j |f_j − target_j| / target_j
};

/// Result of the inverse eigenvalue problem for a shear building. The problem has several
/// exact solutions in general (the spectrum alone does not fix a spring–mass chain); all
/// distinct solutions found are listed, and `chosen` indexes the one picked by the rule:
///   prefer solutions whose story stiffnesses do not increase from bottom to top (as in a real
///   building, where lower stories carry more); among those, the one with the smallest ratio
///   max k / min k; ties broken by the smaller residual.
struct FitResult {
  std::vector<StiffnessSolution> solutions;  ///< distinct exact solutions, each residual ≤ tol
  int chosen = -1;                           ///< index into solutions, −1 if none found
  static constexpr const char* kRule =
      "story stiffnesses non-increasing from bottom to top, then the smallest max/min ratio";
};

/// Finds story stiffnesses k_i > 0 so that the shear building with floor masses m_i has the
/// target natural frequencies (Hz, any order, distinct, > 0). Deterministic: multi-start
/// Newton/Levenberg–Marquardt in log-stiffness from a fixed set of starts, solutions accepted
/// when max relative frequency error ≤ tolerance. Throws InputError for non-positive masses or
/// frequencies, repeated frequencies, or count mismatch (`--freqs-hz` vs `--masses`).
FitResult FitShearStiffness(const std::vector<double>& floor_mass_kg,
                            const std::vector<double>& target_frequency_hz,
                            double tolerance = 1e-10);

}  // namespace amdtdc::model
