#include "amdtdc/model/fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "amdtdc/common/error.hpp"
#include "amdtdc/model/building.hpp"

namespace amdtdc::model {
namespace {

constexpr double kFrequencyRelTol = 1e-10;
// Stiffnesses are recovered less precisely than frequencies (the inverse problem amplifies
// rounding), but far inside the 1e-6 that separates distinct solutions.
constexpr double kStiffnessRelTol = 1e-8;
constexpr double kRuleRelTol = 1e-9;

const std::vector<double> kPaperMasses(5, 2e4);
const std::vector<double> kPaperFrequencies = {0.52, 1.73, 2.95, 3.68, 5.38};

std::vector<double> FrequenciesOf(const std::vector<double>& masses,
                                  const std::vector<double>& stiffnesses) {
  const Eigen::VectorXd m = Eigen::Map<const Eigen::VectorXd>(masses.data(), masses.size());
  const Eigen::VectorXd f =
      ModalAnalysis(m.asDiagonal(), ShearStiffnessMatrix(stiffnesses)).frequency_hz;
  return {f.data(), f.data() + f.size()};
}

double MaxRelativeDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst = std::max(worst, std::abs(a[i] - b[i]) / std::abs(b[i]));
  }
  return worst;
}

bool NonIncreasing(const std::vector<double>& k) {
  for (std::size_t i = 0; i + 1 < k.size(); ++i) {
    if (k[i + 1] > k[i] * (1.0 + kRuleRelTol)) return false;
  }
  return true;
}

double SpreadRatio(const std::vector<double>& k) {
  return *std::max_element(k.begin(), k.end()) / *std::min_element(k.begin(), k.end());
}

// The paper case, fitted once for all tests that only read it (the fit is the slow part).
const FitResult& PaperFit() {
  static const FitResult fit = FitShearStiffness(kPaperMasses, kPaperFrequencies);
  return fit;
}

std::string MessageOf(const std::vector<double>& masses, const std::vector<double>& freqs,
                      double tolerance = 1e-10) {
  try {
    FitShearStiffness(masses, freqs, tolerance);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

TEST(FitShearStiffness, PaperCaseSolutionsReproduceTheTargets) {
  const FitResult& r = PaperFit();
  ASSERT_GE(r.solutions.size(), 1u);
  for (const StiffnessSolution& s : r.solutions) {
    EXPECT_LE(s.max_relative_error, kFrequencyRelTol);
    EXPECT_LE(MaxRelativeDifference(s.frequency_hz, kPaperFrequencies), kFrequencyRelTol);
    // Independently of the fit's own eigen-solver: through the Building model.
    EXPECT_LE(MaxRelativeDifference(FrequenciesOf(kPaperMasses, s.story_stiffness_n_per_m),
                                    kPaperFrequencies),
              kFrequencyRelTol);
  }
}

TEST(FitShearStiffness, PaperCaseChoiceFollowsTheRule) {
  const FitResult& r = PaperFit();
  ASSERT_GE(r.chosen, 0);
  ASSERT_LT(r.chosen, static_cast<int>(r.solutions.size()));
  const auto& chosen = r.solutions[static_cast<std::size_t>(r.chosen)].story_stiffness_n_per_m;
  const bool any_monotone = std::any_of(r.solutions.begin(), r.solutions.end(), [](const auto& s) {
    return NonIncreasing(s.story_stiffness_n_per_m);
  });
  EXPECT_EQ(NonIncreasing(chosen), any_monotone);
  for (const StiffnessSolution& s : r.solutions) {
    if (any_monotone && !NonIncreasing(s.story_stiffness_n_per_m)) continue;
    EXPECT_LE(SpreadRatio(chosen), SpreadRatio(s.story_stiffness_n_per_m) * (1.0 + kRuleRelTol));
  }
}

TEST(FitShearStiffness, SolutionsAreDistinctAndSortedByFirstStory) {
  const FitResult& r = PaperFit();
  for (std::size_t i = 1; i < r.solutions.size(); ++i) {
    EXPECT_LT(r.solutions[i - 1].story_stiffness_n_per_m[0],
              r.solutions[i].story_stiffness_n_per_m[0]);
    EXPECT_GT(MaxRelativeDifference(r.solutions[i - 1].story_stiffness_n_per_m,
                                    r.solutions[i].story_stiffness_n_per_m),
              1e-6);
  }
}

TEST(FitShearStiffness, IsDeterministicAndIgnoresTargetOrder) {
  const FitResult& a = PaperFit();
  const FitResult b = FitShearStiffness(kPaperMasses, {5.38, 0.52, 2.95, 1.73, 3.68});
  ASSERT_EQ(a.solutions.size(), b.solutions.size());
  EXPECT_EQ(a.chosen, b.chosen);
  for (std::size_t i = 0; i < a.solutions.size(); ++i) {
    EXPECT_EQ(a.solutions[i].story_stiffness_n_per_m, b.solutions[i].story_stiffness_n_per_m);
  }
}

TEST(FitShearStiffness, RecoversAndChoosesTheStiffnessesItWasBuiltFrom) {
  const std::vector<double> masses = {2.2e4, 2.0e4, 1.9e4, 2.1e4, 1.6e4};
  const std::vector<double> original = {5.0e7, 4.2e7, 3.5e7, 2.6e7, 1.8e7};
  const FitResult r = FitShearStiffness(masses, FrequenciesOf(masses, original));
  ASSERT_GE(r.solutions.size(), 2u) << "the spectrum alone does not fix the chain";
  const auto match = std::find_if(r.solutions.begin(), r.solutions.end(), [&](const auto& s) {
    return MaxRelativeDifference(s.story_stiffness_n_per_m, original) <= kStiffnessRelTol;
  });
  ASSERT_NE(match, r.solutions.end());
  // The other solution for these frequencies, [7.5e7, 3.7e7, 3.4e7, 2.1e7, 1.7e7] N/m, is also
  // non-increasing but spreads more (max/min 4.4 against 2.8), so the rule picks the original.
  EXPECT_EQ(r.chosen, match - r.solutions.begin());
}

TEST(FitShearStiffness, SingleFloorIsMassTimesOmegaSquared) {
  const double m = 2e4;
  const double f = 0.5;
  const FitResult r = FitShearStiffness({m}, {f});
  ASSERT_EQ(r.solutions.size(), 1u);
  EXPECT_EQ(r.chosen, 0);
  const double w = 2.0 * std::numbers::pi * f;
  EXPECT_NEAR(r.solutions[0].story_stiffness_n_per_m[0], m * w * w, kStiffnessRelTol * m * w * w);
}

TEST(FitShearStiffnessErrors, NameTheFlagAndValue) {
  EXPECT_EQ(MessageOf({2e4, 2e4, -3, 2e4, 2e4}, kPaperFrequencies),
            "--masses-kg[2] = -3: must be > 0");
  EXPECT_EQ(MessageOf({}, {}), "--masses-kg is empty: expected one floor mass (kg) per floor");
  EXPECT_EQ(MessageOf(kPaperMasses, {0.52, 1.73, 2.95, 3.68}),
            "--freqs-hz has 4 entries: expected 5 (one per floor, as many as --masses-kg)");
  EXPECT_EQ(MessageOf(kPaperMasses, {0.52, 0, 2.95, 3.68, 5.38}), "--freqs-hz[1] = 0: must be > 0");
  EXPECT_EQ(MessageOf(kPaperMasses, {0.52, 1.73, 2.95, INFINITY, 5.38}),
            "--freqs-hz[3] = inf: must be finite and > 0");
  EXPECT_EQ(MessageOf(kPaperMasses, {0.52, 1.73, 2.95, 1.73, 5.38}),
            "--freqs-hz[3] = 1.73 repeats --freqs-hz[1]: the frequencies of a shear building "
            "are distinct");
  EXPECT_EQ(MessageOf(kPaperMasses, kPaperFrequencies, 0.0),
            "--tolerance = 0: must be finite and > 0");
}

}  // namespace
}  // namespace amdtdc::model
