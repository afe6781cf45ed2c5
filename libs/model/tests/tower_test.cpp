#include "amdtdc/model/tower.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/error.hpp"

namespace amdtdc::model {
namespace {

namespace fs = std::filesystem;

constexpr double kTargetRelTol = 1e-9;     // the brief's contract for the five frequencies
constexpr double kUnchangedRelTol = 1e-9;  // frequencies above the targets stay the beam's
constexpr double kMassRelTol = 1e-15;      // 76 equal floor masses summed
// EI and GA are rounded to 8 significant digits: the beam's f₁ and f₅ move by up to ~3e-8.
constexpr double kSectionRoundingRelTol = 1e-7;
// Closed-form statics of the Timoshenko element hold to rounding; the condensation and the
// solve lose a few digits to the matrix's condition number (~1e5).
constexpr double kStaticRelTol = 1e-10;
// The shape of an updated mode satisfies K'φ = ω_target² Mφ to rounding relative to ‖K'φ‖.
constexpr double kShapeRelTol = 1e-9;
// The committed preset against a fresh generation, relative to the largest entry. Measured:
// a build without -march=native (SSE2, not AVX-512) differs by 1 ulp of the largest entries
// (1.5e-16 of them); the smallest entries (~2e3 N/m against 4e11 on the diagonal, left by
// cancellation in the condensation) then differ by up to 2e-9 of themselves, so entries are
// not compared one by one.
constexpr double kPresetRelTol = 1e-15;

const double kTwoPi = 2.0 * std::numbers::pi;

struct Modes {
  Eigen::VectorXd frequency_hz;  // ascending
  Eigen::MatrixXd shapes;        // mass-normalised
};

// Independent of the library's solve: the generalized problem K φ = ω² M φ as Eigen gives it.
Modes ModesOf(const Eigen::MatrixXd& k, const Eigen::MatrixXd& m) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> s(k, m);
  EXPECT_EQ(s.info(), Eigen::Success);
  return {s.eigenvalues().cwiseSqrt() / kTwoPi, s.eigenvectors()};
}

const Tower& Preset() {
  static const Tower t = BuildTower(TowerSpec{});
  return t;
}

std::string MessageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

std::string SpecMessage(const std::function<void(TowerSpec&)>& edit,
                        const TowerFieldNames& names = {}) {
  TowerSpec spec;
  edit(spec);
  return MessageOf([&] { BuildTower(spec, names); });
}

fs::path TempFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "amdtdc_tests";
  fs::create_directories(dir);
  return dir / ("tower_" + std::to_string(getpid()) + "_" + name);
}

Eigen::MatrixXd ToMatrix(const std::vector<std::vector<double>>& rows) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()),
                    static_cast<Eigen::Index>(rows.front().size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    EXPECT_EQ(rows[r].size(), rows.front().size());
    for (std::size_t c = 0; c < rows[r].size(); ++c) {
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
    }
  }
  return m;
}

void ExpectBitEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(a(r, c)), std::bit_cast<std::uint64_t>(b(r, c)))
          << "(" << r << ", " << c << "): " << a(r, c) << " vs " << b(r, c);
    }
  }
}

TEST(TowerPreset, ReproducesTheFiveTargetFrequencies) {
  const Tower& t = Preset();
  const std::vector<double> targets = TowerSpec{}.target_frequencies_hz;
  const Modes modes = ModesOf(t.stiffness_n_per_m, t.mass_kg);
  ASSERT_EQ(modes.frequency_hz.size(), 76);
  for (std::size_t j = 0; j < targets.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    EXPECT_NEAR(modes.frequency_hz(i), targets[j], kTargetRelTol * targets[j]) << "mode " << j + 1;
    EXPECT_NEAR(t.frequency_hz(i), targets[j], kTargetRelTol * targets[j]) << "mode " << j + 1;
  }
}

TEST(TowerPreset, FloorMassesAreEqualAndSumToTheTotal) {
  const Tower& t = Preset();
  ASSERT_EQ(t.mass_kg.rows(), 76);
  ASSERT_EQ(t.mass_kg.cols(), 76);
  for (Eigen::Index r = 0; r < 76; ++r) {
    for (Eigen::Index c = 0; c < 76; ++c) {
      EXPECT_EQ(t.mass_kg(r, c), r == c ? t.mass_kg(0, 0) : 0.0) << r << ", " << c;
    }
  }
  EXPECT_NEAR(t.mass_kg.sum(), 1.53e8, kMassRelTol * 1.53e8);
}

TEST(TowerPreset, StiffnessIsSymmetricPositiveDefinite) {
  const Eigen::MatrixXd& k = Preset().stiffness_n_per_m;
  ASSERT_EQ(k.rows(), 76);
  ASSERT_EQ(k.cols(), 76);
  EXPECT_EQ(k, k.transpose());
  EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(k).info(), Eigen::Success);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k).eigenvalues().minCoeff(), 0.0);
}

TEST(TowerPreset, LowestModeIsACantileverShape) {
  const Tower& t = Preset();
  Eigen::VectorXd phi = ModesOf(t.stiffness_n_per_m, t.mass_kg).shapes.col(0);
  if (phi(75) < 0) phi = -phi;
  EXPECT_GT(phi(0), 0.0);
  for (Eigen::Index i = 1; i < 76; ++i) EXPECT_GT(phi(i), phi(i - 1)) << "floor " << i + 1;
  // Bending: the storey drift grows towards the top (a shear chain's shrinks).
  EXPECT_GT(phi(75) - phi(74), phi(0));
}

TEST(TowerPreset, HigherModesAndAllShapesAreTheFittedBeams) {
  const Tower& t = Preset();
  const TowerSpec spec;
  const Eigen::MatrixXd beam = CantileverStiffnessMatrix(
      spec.floors, spec.height_m, t.bending_stiffness_n_m2, t.shear_stiffness_n);
  const Modes before = ModesOf(beam, t.mass_kg);
  // The section matches the first and the last target, the update the ones between.
  EXPECT_NEAR(before.frequency_hz(0), 0.16, kSectionRoundingRelTol * 0.16);
  EXPECT_NEAR(before.frequency_hz(4), 6.395, kSectionRoundingRelTol * 6.395);
  for (Eigen::Index j = 0; j < 76; ++j) {
    EXPECT_NEAR(t.beam_frequency_hz(j), before.frequency_hz(j),
                kUnchangedRelTol * before.frequency_hz(j));
    if (j >= 5) {
      EXPECT_NEAR(t.frequency_hz(j), before.frequency_hz(j),
                  kUnchangedRelTol * before.frequency_hz(j))
          << "mode " << j + 1;
    }
    // Every beam shape is a mode of K' (targets for j < 5, the beam's own ω² above).
    const double f =
        j < 5 ? spec.target_frequencies_hz[static_cast<std::size_t>(j)] : before.frequency_hz(j);
    const double lambda = (kTwoPi * f) * (kTwoPi * f);
    const Eigen::VectorXd phi = before.shapes.col(j);
    const Eigen::VectorXd kphi = t.stiffness_n_per_m * phi;
    EXPECT_LE((kphi - lambda * t.mass_kg * phi).norm(), kShapeRelTol * kphi.norm())
        << "mode " << j + 1;
  }
}

TEST(TowerPreset, CommittedFilesAreWhatTheGeneratorGives) {
  const fs::path dir = fs::path(AMDTDC_SOURCE_DIR) / "deploy/scenarios";
  const Tower& t = Preset();
  const Eigen::MatrixXd mass = ToMatrix(ReadNumericCsvNoHeader(dir / "tower-76-mass.csv"));
  const Eigen::MatrixXd stiffness =
      ToMatrix(ReadNumericCsvNoHeader(dir / "tower-76-stiffness.csv"));
  ASSERT_EQ(mass.rows(), 76);
  ASSERT_EQ(mass.cols(), 76);
  ASSERT_EQ(stiffness.rows(), 76);
  ASSERT_EQ(stiffness.cols(), 76);
  const auto expect_close = [](const Eigen::MatrixXd& file, const Eigen::MatrixXd& fresh,
                               const char* what) {
    const double scale = fresh.cwiseAbs().maxCoeff();
    EXPECT_LE((file - fresh).cwiseAbs().maxCoeff(), kPresetRelTol * scale)
        << what << ": regenerate with the command in docs/model.md";
  };
  expect_close(mass, t.mass_kg, "tower-76-mass.csv");
  expect_close(stiffness, t.stiffness_n_per_m, "tower-76-stiffness.csv");
}

TEST(CantileverStiffness, TipLoadDeflectionIsBendingPlusShear) {
  // A unit load at the roof: u(z) = z²(3H − z)/(6EI) + z/GA, exact for Timoshenko elements.
  const int n = 12;
  const double height = 48.0, ei = 3.0e12, ga = 2.0e10;
  const Eigen::MatrixXd k = CantileverStiffnessMatrix(n, height, ei, ga);
  const Eigen::VectorXd u = k.ldlt().solve(Eigen::VectorXd::Unit(n, n - 1));
  for (int i = 0; i < n; ++i) {
    const double z = height * (i + 1) / n;
    const double expected = z * z * (3.0 * height - z) / (6.0 * ei) + z / ga;
    EXPECT_NEAR(u(i), expected, kStaticRelTol * expected) << "floor " << i + 1;
  }
}

TEST(CantileverStiffness, RigidInShearIsAnEulerBernoulliCantilever) {
  // β_j L of a uniform cantilever: 1.8751, 4.6941, 7.8548; f_j ∝ (β_j L)². Lumping the mass
  // at 76 floors moves the ratios by ~2e-4 and f₁ by ~1 % (a full floor mass at the roof).
  constexpr double kLumpingRelTol = 1e-3;
  constexpr double kLumpingF1RelTol = 1.5e-2;
  const double b1 = 1.87510407, b2 = 4.69409113, b3 = 7.85475744;
  const int n = 76;
  const double height = 306.0, mass = 1.53e8, ei = 1e15;
  const Eigen::MatrixXd m = Eigen::MatrixXd::Identity(n, n) * (mass / n);
  const Eigen::VectorXd f =
      ModesOf(CantileverStiffnessMatrix(n, height, ei, 1e12 * ei / (height * height)), m)
          .frequency_hz;
  EXPECT_NEAR(f(1) / f(0), (b2 / b1) * (b2 / b1), kLumpingRelTol * (b2 / b1) * (b2 / b1));
  EXPECT_NEAR(f(2) / f(0), (b3 / b1) * (b3 / b1), kLumpingRelTol * (b3 / b1) * (b3 / b1));
  const double f1 = b1 * b1 / kTwoPi * std::sqrt(ei * height / (mass * std::pow(height, 4)));
  EXPECT_NEAR(f(0), f1, kLumpingF1RelTol * f1);
}

TEST(CantileverStiffness, RigidInBendingIsAShearChain) {
  // ω_j = 2 √(k/m) sin((2j − 1)π / (2(2n + 1))) for a uniform chain of storey stiffness
  // k = GA/h; a finite EI (1e-12 of the shear compliance here) leaves ~1e-12.
  constexpr double kChainRelTol = 1e-9;
  const int n = 40;
  const double height = 160.0, floor_mass = 5e5, ga = 4e9;
  const double k = ga / (height / n);
  const Eigen::MatrixXd m = Eigen::MatrixXd::Identity(n, n) * floor_mass;
  const Eigen::VectorXd f =
      ModesOf(CantileverStiffnessMatrix(n, height, 1e12 * ga * height * height, ga), m)
          .frequency_hz;
  for (int j = 1; j <= 5; ++j) {
    const double expected = 2.0 * std::sqrt(k / floor_mass) *
                            std::sin((2 * j - 1) * std::numbers::pi / (2.0 * (2 * n + 1))) / kTwoPi;
    EXPECT_NEAR(f(j - 1), expected, kChainRelTol * expected) << "mode " << j;
  }
}

TEST(CantileverStiffness, RefusesNonPositiveSection) {
  EXPECT_EQ(MessageOf([] { CantileverStiffnessMatrix(0, 10.0, 1.0, 1.0); }),
            "floors = 0: must be >= 1");
  EXPECT_EQ(MessageOf([] { CantileverStiffnessMatrix(3, 10.0, -1.0, 1.0); }),
            "bending_stiffness_n_m2 = -1: must be a finite number > 0");
  EXPECT_EQ(MessageOf([] { CantileverStiffnessMatrix(3, 10.0, 1.0, 0.0); }),
            "shear_stiffness_n = 0: must be a finite number > 0");
}

// The reason BuildTower matches the first and the last target: a uniform beam fitted to the
// first two (f₂/f₁ = 4.78) has its fifth and sixth frequencies below the fourth and fifth
// targets.
TEST(UpdateLowestFrequencies, RefusesTargetsThatWouldReorderTheModes) {
  const int n = 76;
  const double height = 306.0;
  const Eigen::MatrixXd m = Eigen::MatrixXd::Identity(n, n) * (1.53e8 / n);
  const double alpha = std::exp(3.5);  // f₂/f₁ ≈ 4.78
  const Eigen::MatrixXd unit = CantileverStiffnessMatrix(n, height, 1.0, alpha / (height * height));
  const double ei = std::pow(0.16 / ModesOf(unit, m).frequency_hz(0), 2);
  const Eigen::MatrixXd k =
      CantileverStiffnessMatrix(n, height, ei, alpha * ei / (height * height));
  const Eigen::VectorXd f = ModesOf(k, m).frequency_hz;
  ASSERT_NEAR(f(1) / f(0), 4.78, 0.02);
  ASSERT_LT(f(5), 6.395);
  const std::string message =
      MessageOf([&] { UpdateLowestFrequencies(m, k, TowerSpec{}.target_frequencies_hz); });
  EXPECT_EQ(message.rfind("target_frequencies_hz[4] = 6.395: must be below the frequency of "
                          "mode 6 before the update, ",
                          0),
            0u)
      << message;
  EXPECT_NE(message.find("the modes would reorder"), std::string::npos) << message;
  // Even the fourth target is above that beam's fifth frequency (3.59 Hz); three fit.
  EXPECT_NE(MessageOf([&] {
              UpdateLowestFrequencies(m, k, {0.16, 0.765, 1.992, 3.79});
            }).find("target_frequencies_hz[3] = 3.79: must be below the frequency of mode 5"),
            std::string::npos);
  const Eigen::MatrixXd updated = UpdateLowestFrequencies(m, k, {0.16, 0.765, 1.992});
  const Eigen::VectorXd g = ModesOf(updated, m).frequency_hz;
  EXPECT_NEAR(g(2), 1.992, kTargetRelTol * 1.992);
  EXPECT_NEAR(g(3), f(3), kUnchangedRelTol * f(3));
}

TEST(UpdateLowestFrequencies, RefusesBadTargets) {
  const Eigen::MatrixXd m = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::MatrixXd k = CantileverStiffnessMatrix(3, 9.0, 1.0, 1.0);
  EXPECT_EQ(MessageOf([&] { UpdateLowestFrequencies(m, k, {}, "f"); }),
            "f has 0 entries: expected 1 to 3 (at most one per degree of freedom)");
  EXPECT_EQ(MessageOf([&] {
              UpdateLowestFrequencies(m, k, {0.1, 0.1}, "f");
            }),
            "f[1] = 0.1: must be greater than f[0] = 0.1 (lowest mode first, increasing)");
}

TEST(TowerSpecErrors, NameTheFieldTheValueAndWhatIsExpected) {
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.floors = 1; }), "floors = 1: must be in [2, 500]");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.floors = 501; }), "floors = 501: must be in [2, 500]");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.height_m = -306; }),
            "height_m = -306: must be a finite number > 0");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.total_mass_kg = 0; }),
            "total_mass_kg = 0: must be a finite number > 0");
  EXPECT_EQ(
      SpecMessage([](TowerSpec& s) { s.total_mass_kg = std::numeric_limits<double>::quiet_NaN(); }),
      "total_mass_kg = nan: must be a finite number > 0");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.target_frequencies_hz[2] = -1.992; }),
            "target_frequencies_hz[2] = -1.992: must be a finite number > 0");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.target_frequencies_hz[3] = 1.5; }),
            "target_frequencies_hz[3] = 1.5: must be greater than target_frequencies_hz[2] = "
            "1.992 (lowest mode first, increasing)");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.floors = 4; }),
            "target_frequencies_hz has 5 entries: expected 2 to 4 (2 fix the section, at most "
            "one per floor: floors = 4)");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.target_frequencies_hz = {0.16}; }),
            "target_frequencies_hz has 1 entries: expected 2 to 76 (2 fix the section, at most "
            "one per floor: floors = 76)");
}

TEST(TowerSpecErrors, RefusesASpacingNoUniformCantileverHas) {
  const std::string too_close = SpecMessage([](TowerSpec& s) {
    s.target_frequencies_hz = {0.16, 0.4};
  });
  EXPECT_EQ(too_close.rfind("target_frequencies_hz[1] = 0.4 is 2.5 times "
                            "target_frequencies_hz[0]: a uniform 76-floor cantilever has its "
                            "frequency 2 between 2.99958 (shear chain) and 6.2675 (bending)",
                            0),
            0u)
      << too_close;
  const std::string too_far = SpecMessage([](TowerSpec& s) {
    s.target_frequencies_hz = {0.16, 0.765, 1.992, 3.79, 10};
  });
  EXPECT_NE(too_far.find("target_frequencies_hz[4] = 10 is 62.5 times"), std::string::npos)
      << too_far;
  EXPECT_NE(too_far.find("(bending) times its first: change the first or the last target"),
            std::string::npos)
      << too_far;
}

TEST(TowerSpecErrors, UseTheGivenNamesForTheCommandLine) {
  const TowerFieldNames flags{"--floors", "--height-m", "--mass-kg", "--freqs-hz"};
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.floors = 1; }, flags),
            "--floors = 1: must be in [2, 500]");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.height_m = 0; }, flags),
            "--height-m = 0: must be a finite number > 0");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.total_mass_kg = -1; }, flags),
            "--mass-kg = -1: must be a finite number > 0");
  EXPECT_EQ(SpecMessage([](TowerSpec& s) { s.target_frequencies_hz[1] = 0.1; }, flags),
            "--freqs-hz[1] = 0.1: must be greater than --freqs-hz[0] = 0.16 (lowest mode "
            "first, increasing)");
}

TEST(MatrixCsv, RoundTripsBitExactly) {
  const fs::path path = TempFile("roundtrip.csv");
  WriteMatrixCsv(path, Preset().stiffness_n_per_m);
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  ExpectBitEqual(ToMatrix(ReadNumericCsvNoHeader(path)), Preset().stiffness_n_per_m);

  Eigen::MatrixXd awkward(2, 4);
  awkward << 0.1, 1.0 / 3.0, -0.0, std::numeric_limits<double>::denorm_min(),
      std::numeric_limits<double>::max(), -std::numeric_limits<double>::min(), 2.0 / 3.0e-300,
      -123456789.01234567;
  WriteMatrixCsv(path, awkward);
  ExpectBitEqual(ToMatrix(ReadNumericCsvNoHeader(path)), awkward);
  fs::remove(path);
}

TEST(MatrixCsv, WritesOneRowPerLineWithoutHeader) {
  const fs::path path = TempFile("layout.csv");
  Eigen::MatrixXd m(2, 3);
  m << 1, 0.5, -2, 0, 1e20, 0.1;
  WriteMatrixCsv(path, m);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  char buf[256] = {};
  const std::size_t got = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  EXPECT_EQ(std::string(buf, got), "1,0.5,-2\n0,1e+20,0.10000000000000001\n");
  fs::remove(path);
}

TEST(MatrixCsv, RefusesNonFiniteEntriesAndWritesNothing) {
  const fs::path path = TempFile("nonfinite.csv");
  fs::remove(path);
  Eigen::MatrixXd m = Eigen::MatrixXd::Ones(2, 2);
  m(1, 0) = std::numeric_limits<double>::infinity();
  try {
    WriteMatrixCsv(path, m);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("entry (1, 0) = inf: only finite numbers"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
}

}  // namespace
}  // namespace amdtdc::model
