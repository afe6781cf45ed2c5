// `amdtdc tower`, run as a separate process on real files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "amdtdc/common/csv.hpp"
#include "test_util.hpp"

namespace {

using namespace amdtdc::testing;

// The committed preset against a fresh generation, relative to the largest entry. Measured:
// a build without -march=native (SSE2, not AVX-512) differs by 1 ulp of the largest entries
// (1.5e-16 of them); the smallest entries (~2e3 N/m against 4e11 on the diagonal, left by
// cancellation in the condensation) then differ by up to 2e-9 of themselves, so entries are
// not compared one by one.
constexpr double kPresetRelTol = 1e-15;

const fs::path kScenarios = fs::path(AMDTDC_SOURCE_DIR) / "deploy/scenarios";

Result Tower(const std::string& args) { return RunBin("amdtdc", "tower " + args); }

void ExpectSameMatrix(const fs::path& got_file, const fs::path& want_file) {
  const auto got = amdtdc::ReadNumericCsvNoHeader(got_file);
  const auto want = amdtdc::ReadNumericCsvNoHeader(want_file);
  ASSERT_EQ(got.size(), want.size()) << got_file;
  double scale = 0.0;
  for (const auto& row : want) {
    for (double v : row) scale = std::max(scale, std::abs(v));
  }
  for (std::size_t r = 0; r < want.size(); ++r) {
    ASSERT_EQ(got[r].size(), want[r].size()) << got_file << " row " << r + 1;
    for (std::size_t c = 0; c < want[r].size(); ++c) {
      EXPECT_NEAR(got[r][c], want[r][c], kPresetRelTol * scale)
          << got_file << " (" << r + 1 << ", " << c + 1 << ")";
    }
  }
}

TEST(Tower, DefaultsGiveTheCommittedPresetAndPrintTheFit) {
  const fs::path dir = TempDir("tower");
  const Result r = Tower("--out-prefix " + (dir / "t").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tower: 76 floors, 306 m, 153000000 kg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fitted uniform section: EI = "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(", GA = "), std::string::npos) << r.output;
  for (const char* row : {"\n   1  ", "\n   5  ", "\n   8  "}) {
    EXPECT_NE(r.output.find(row), std::string::npos) << row << " in\n" << r.output;
  }
  EXPECT_EQ(r.output.find("\n   9  "), std::string::npos) << r.output;
  ExpectSameMatrix(dir / "t-mass.csv", kScenarios / "tower-76-mass.csv");
  ExpectSameMatrix(dir / "t-stiffness.csv", kScenarios / "tower-76-stiffness.csv");
}

TEST(Tower, OtherSpecsAreBuiltFromTheFlags) {
  const fs::path dir = TempDir("tower-small");
  const Result r = Tower("--floors 10 --height-m 40 --mass-kg 1e6 --freqs-hz 1,5,13 --out-prefix " +
                         (dir / "sub" / "t").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\n   3  "), std::string::npos) << r.output;
  const auto k = amdtdc::ReadNumericCsvNoHeader(dir / "sub" / "t-stiffness.csv");
  ASSERT_EQ(k.size(), 10u);
  EXPECT_EQ(k.front().size(), 10u);
  const auto m = amdtdc::ReadNumericCsvNoHeader(dir / "sub" / "t-mass.csv");
  EXPECT_EQ(m[3][3], 1e5);
}

TEST(Tower, BadFlagsExitNonZeroNamingTheFlagAndWriteNothing) {
  const fs::path dir = TempDir("tower-bad");
  const std::string out = " --out-prefix " + (dir / "t").string();
  const struct {
    std::string args;
    std::string message;
  } cases[] = {
      {"--floors 1", "amdtdc: error: --floors = 1: must be in [2, 500]\n"},
      {"--height-m -3", "amdtdc: error: --height-m = -3: must be a finite number > 0\n"},
      {"--mass-kg 0", "amdtdc: error: --mass-kg = 0: must be a finite number > 0\n"},
      {"--freqs-hz 0.16,0.1",
       "amdtdc: error: --freqs-hz[1] = 0.1: must be greater than --freqs-hz[0] = 0.16 (lowest "
       "mode first, increasing)\n"},
      {"--freqs-hz 0.16,abc",
       "amdtdc: error: --freqs-hz 0.16,abc: 'abc' is not a number: expected numbers separated "
       "by commas, e.g. 0.51,1,5\n"},
  };
  for (const auto& c : cases) {
    const Result r = Tower(c.args + out);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_EQ(r.output, c.message) << c.args;
  }
  const Result spacing = Tower("--freqs-hz 0.16,0.765,1.992,3.79,10" + out);
  EXPECT_EQ(spacing.exit_code, 2);
  EXPECT_EQ(
      spacing.output.rfind("amdtdc: error: --freqs-hz[4] = 10 is 62.5 times --freqs-hz[0]", 0), 0u)
      << spacing.output;
  const Result no_prefix = Tower("");
  EXPECT_NE(no_prefix.exit_code, 0);
  EXPECT_NE(no_prefix.output.find("--out-prefix is required"), std::string::npos)
      << no_prefix.output;
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
