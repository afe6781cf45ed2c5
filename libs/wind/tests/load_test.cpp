#include "amdtdc/wind/load.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "amdtdc/common/error.hpp"

namespace amdtdc::wind {
namespace {

constexpr double kDt = 0.001;
constexpr int kFloors = 5;

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("amdtdc_wind_" + name);
}

std::filesystem::path WriteTemp(const std::string& name, const std::string& text) {
  const auto path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

std::string ReadMessage(const std::filesystem::path& path) {
  try {
    ReadWindCsv(path, kFloors, kDt);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

WindLoad PaperLoad(std::uint64_t seed, bool independent) {
  return GenerateKaimalLoad(KaimalParams{}, SpectralParams{}, LoadParams{}, kDt, seed, kFloors,
                            independent);
}

TEST(WindForce, IsEquation28WithoutStaticTerm) {
  // ρ C A = 1.225 · 1.3 · 35 = 55.7375 kg/m; F = ρCA (V̄ v + v²/2).
  const LoadParams p;
  constexpr double kRelTol = 1e-15;  // three products and a sum
  EXPECT_NEAR(WindForce(2.0, 20.0, p), 55.7375 * 42.0, kRelTol * 55.7375 * 42.0);
  EXPECT_NEAR(WindForce(-3.0, 20.0, p), 55.7375 * (-60.0 + 4.5), kRelTol * 55.7375 * 60.0);
  EXPECT_EQ(WindForce(0.0, 20.0, p), 0.0);
}

TEST(GenerateKaimalLoad, StoresOneFullPeriodOfForceFromTheSynthesisedVelocity) {
  const WindLoad load = PaperLoad(11, false);
  const SpectralParams spectral;
  const KaimalParams kaimal;
  ASSERT_EQ(load.columns(), 1);
  ASSERT_EQ(load.rows(), 2 * 81920);
  EXPECT_TRUE(load.periodic());
  EXPECT_EQ(load.dt_s(), kDt);
  EXPECT_TRUE(load.Covers(600000));

  const std::vector<double> v =
      SynthesizeFft(spectral, Amplitudes(spectral, [&](double w) { return KaimalPsd(w, kaimal); }),
                    RandomPhases(spectral.n_frequencies, 11), kDt);
  for (std::size_t p = 0; p < v.size(); p += 97) {
    const auto k = static_cast<std::int64_t>(p);
    // Same arithmetic in the same order: bit-identical.
    ASSERT_EQ(load.At(k, 0), WindForce(v[p], kaimal.mean_speed_mps, LoadParams{}));
    ASSERT_EQ(load.At(k + 81920, 3), WindForce(-v[p], kaimal.mean_speed_mps, LoadParams{}));
    // Periodic with 2 T0.
    ASSERT_EQ(load.At(k + 5 * 163840, 2), load.At(k, 2));
  }
}

TEST(GenerateKaimalLoad, IndependentFloorsDrawPhasesBottomToTopFromOneGenerator) {
  const WindLoad shared = PaperLoad(5, false);
  const WindLoad independent = PaperLoad(5, true);
  ASSERT_EQ(independent.columns(), kFloors);
  ASSERT_EQ(independent.rows(), shared.rows());
  int differing = 0;
  for (std::int64_t k = 0; k < independent.rows(); k += 101) {
    // Floor 1 takes the first N draws, exactly the shared load's phases.
    ASSERT_EQ(independent.At(k, 0), shared.At(k, 0));
    differing += independent.At(k, 1) != independent.At(k, 0);
    differing += independent.At(k, 4) != independent.At(k, 3);
  }
  EXPECT_GT(differing, 3000);
}

TEST(GenerateKaimalLoad, SameSeedGivesSameBitsDifferentSeedDiffers) {
  const WindLoad a = PaperLoad(123, true);
  const WindLoad b = PaperLoad(123, true);
  const WindLoad c = PaperLoad(124, true);
  const std::size_t bytes = static_cast<std::size_t>(a.rows() * a.columns()) * sizeof(double);
  EXPECT_EQ(std::memcmp(a.Row(0), b.Row(0), bytes), 0);
  EXPECT_NE(std::memcmp(a.Row(0), c.Row(0), bytes), 0);
}

TEST(GenerateKaimalLoad, NamesTheKeyOfABadParameter) {
  auto message = [](auto&& call) -> std::string {
    try {
      call();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  KaimalParams kaimal;
  kaimal.mean_speed_mps = 0.0;
  EXPECT_EQ(message([&] {
              GenerateKaimalLoad(kaimal, SpectralParams{}, LoadParams{}, kDt, 1, kFloors, false);
            }),
            "wind.mean_speed_mps = 0: must be finite and > 0");
  SpectralParams spectral;
  spectral.period_s = 81.9205;
  EXPECT_EQ(message([&] {
              GenerateKaimalLoad(KaimalParams{}, spectral, LoadParams{}, kDt, 1, kFloors, false);
            }),
            "wind.period_s = 81.9205: wind.period_s / sim.dt_s = 81920.5 must be an integer "
            "(choose a period that is a whole number of control periods)");
  EXPECT_EQ(message([&] {
              GenerateKaimalLoad(KaimalParams{}, SpectralParams{}, LoadParams{}, kDt, 1, 0, true);
            }),
            "floors = 0: must be >= 1");
}

TEST(WindLoad, NonPeriodicLoadCoversOnlyItsRows) {
  const WindLoad load({1.0, 2.0, 3.0, 4.0, 5.0, 6.0}, 2, false, kDt);
  EXPECT_EQ(load.rows(), 3);
  EXPECT_TRUE(load.Covers(3));
  EXPECT_FALSE(load.Covers(4));
  EXPECT_EQ(load.At(2, 1), 6.0);
  const WindLoad periodic({1.0, 2.0, 3.0}, 1, true, kDt);
  EXPECT_TRUE(periodic.Covers(1000));
  EXPECT_EQ(periodic.At(7, 4), 2.0);  // one column: the same load on every floor
}

TEST(WindLoad, WithoutAProfileTheColumnsAreTheFloorsForces) {
  EXPECT_TRUE(PaperLoad(3, false).profile().empty());
  EXPECT_TRUE(WindLoad({1.0, 2.0}, 2, false, kDt).profile().empty());
}

TEST(WindLoad, AtScalesTheSingleHistoryByTheFloorsProfile) {
  const std::vector<double> profile{0.25, 0.5, 1.0};
  const WindLoad load({2.0, -4.0, 8.0}, profile, true, kDt);
  EXPECT_EQ(load.columns(), 1);
  EXPECT_EQ(load.rows(), 3);
  EXPECT_EQ(load.profile(), profile);
  EXPECT_EQ(load.Row(1)[0], -4.0);  // the rows stay g(t)
  EXPECT_EQ(load.At(1, 0), -1.0);
  EXPECT_EQ(load.At(1, 1), -2.0);
  EXPECT_EQ(load.At(1, 2), -4.0);
  EXPECT_EQ(load.At(5, 2), 8.0);  // periodic, as without a profile
  EXPECT_THROW(WindLoad({1.0}, std::vector<double>{}, true, kDt), std::invalid_argument);
  EXPECT_THROW(WindLoad({1.0}, std::vector<double>{1.0, std::nan("")}, true, kDt), std::invalid_argument);
}

TEST(ReadWindCsv, AcceptsOneColumnForEveryFloor) {
  const auto path = WriteTemp("one.csv", "t_s,f_n\n0,1.5\n0.001,-2\n0.002,3\n");
  const WindLoad load = ReadWindCsv(path, kFloors, kDt);
  EXPECT_EQ(load.columns(), 1);
  EXPECT_EQ(load.rows(), 3);
  EXPECT_FALSE(load.periodic());
  EXPECT_EQ(load.dt_s(), kDt);
  EXPECT_EQ(load.At(1, 4), -2.0);
  EXPECT_EQ(load.At(2, 0), 3.0);
}

TEST(ReadWindCsv, AcceptsOneColumnPerFloorBottomToTop) {
  const auto path =
      WriteTemp("per_floor.csv", "# comment\nt_s,a,b,c,d,e\n0,1,2,3,4,5\n0.001,6,7,8,9,10\n");
  const WindLoad load = ReadWindCsv(path, kFloors, kDt);
  EXPECT_EQ(load.columns(), kFloors);
  EXPECT_EQ(load.rows(), 2);
  EXPECT_EQ(load.At(0, 0), 1.0);
  EXPECT_EQ(load.At(1, 4), 10.0);
}

TEST(ReadWindCsv, AcceptsTimesWithinOneMillionthOfAStep) {
  const auto path = WriteTemp("jitter.csv", "t_s,f\n0,1\n0.0010000009,1\n0.0019999991,1\n");
  EXPECT_EQ(ReadWindCsv(path, kFloors, kDt).rows(), 3);
}

TEST(ReadWindCsv, RejectsBadHeaderNamingItsLine) {
  const auto path = WriteTemp("header.csv", "time,f\n0,1\n0.001,1\n");
  EXPECT_EQ(ReadMessage(path), path.string() + ":1: header column 1 = 'time': expected 't_s'");
  const auto commented = WriteTemp("header2.csv", "# load\n\nt,f\n0,1\n0.001,1\n");
  EXPECT_EQ(ReadMessage(commented),
            commented.string() + ":3: header column 1 = 't': expected 't_s'");
}

TEST(ReadWindCsv, RejectsWrongNumberOfForceColumns) {
  const auto path = WriteTemp("columns.csv", "t_s,a,b,c\n0,1,2,3\n0.001,1,2,3\n");
  EXPECT_EQ(ReadMessage(path),
            path.string() +
                ": has 3 force columns: expected 1 (same load on every floor) or 5 (one per "
                "floor, bottom to top)");
  const auto none = WriteTemp("no_force.csv", "t_s\n0\n0.001\n");
  EXPECT_EQ(ReadMessage(none),
            none.string() +
                ": has 0 force columns: expected 1 (same load on every floor) or 5 (one per "
                "floor, bottom to top)");
  try {
    ReadWindCsv(path, 1, kDt);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path.string() + ": has 3 force columns: expected 1 (the building has one floor)");
  }
}

TEST(ReadWindCsv, RejectsFewerThanTwoRows) {
  const auto path = WriteTemp("short.csv", "t_s,f\n0,1\n");
  EXPECT_EQ(ReadMessage(path), path.string() +
                                   ": has 1 data row: expected at least 2 (t_s = 0 and one "
                                   "step of sim.dt_s = 0.001 s)");
  const auto empty = WriteTemp("empty_rows.csv", "t_s,f\n");
  EXPECT_EQ(ReadMessage(empty), empty.string() +
                                    ": has 0 data rows: expected at least 2 (t_s = 0 and one "
                                    "step of sim.dt_s = 0.001 s)");
}

TEST(ReadWindCsv, RejectsFirstTimeOtherThanZero) {
  const auto path = WriteTemp("start.csv", "t_s,f\n0.5,1\n0.501,1\n");
  EXPECT_EQ(ReadMessage(path),
            path.string() + ":2: t_s = 0.5: expected 0 (the first row is step 0)");
}

TEST(ReadWindCsv, RejectsFirstStepThatDoesNotMatchControlPeriod) {
  const auto path = WriteTemp("step.csv", "t_s,f\n0,1\n0.002,1\n0.004,1\n");
  EXPECT_EQ(ReadMessage(path),
            path.string() + ":3: t_s = 0.002: step 0.002 s does not match sim.dt_s = 0.001 s");
}

TEST(ReadWindCsv, RejectsNonUniformLaterStep) {
  const auto path =
      WriteTemp("uniform.csv", "t_s,f\n0,1\n0.001,1\n0.002,1\n0.003,1\n0.004,1\n0.0025,1\n");
  EXPECT_EQ(ReadMessage(path), path.string() +
                                   ":7: t_s = 0.0025: expected 0.005 (uniform step of sim.dt_s "
                                   "= 0.001 s)");
}

TEST(ReadWindCsv, PassesOnValueErrorsOfTheCsvReader) {
  const auto text = WriteTemp("text.csv", "t_s,f_n\n0,1\n0.001,abc\n");
  EXPECT_EQ(ReadMessage(text), text.string() + ":3: column f_n = 'abc': expected a number");
  const auto nan = WriteTemp("nan.csv", "t_s,f_n\n0,nan\n0.001,1\n");
  EXPECT_EQ(ReadMessage(nan), nan.string() + ":2: column f_n = nan: expected a finite number");
  const auto fields = WriteTemp("fields.csv", "t_s,f_n\n0,1\n0.001,1,2\n");
  EXPECT_EQ(ReadMessage(fields),
            fields.string() + ":3: row has 3 fields: expected 2 (one per header column)");
  EXPECT_EQ(ReadMessage("/nonexistent/wind.csv"),
            "/nonexistent/wind.csv: cannot open file for reading");
}

TEST(WriteWindCsv, RoundTripsThroughReadWindCsv) {
  const WindLoad load = PaperLoad(77, true);
  const auto path = TempPath("round_trip.csv");
  constexpr std::int64_t kSteps = 2000;
  WriteWindCsv(path, load, kSteps, kFloors);
  {
    std::ifstream in(path);
    std::string header;
    std::getline(in, header);
    EXPECT_EQ(header, "t_s,f1_n,f2_n,f3_n,f4_n,f5_n");
  }
  const WindLoad back = ReadWindCsv(path, kFloors, kDt);
  ASSERT_EQ(back.rows(), kSteps);
  ASSERT_EQ(back.columns(), kFloors);
  EXPECT_FALSE(back.periodic());
  for (std::int64_t k = 0; k < kSteps; ++k) {
    for (int f = 0; f < kFloors; ++f) {
      // CsvWriter keeps 12 significant digits: half a unit in the 12th digit.
      ASSERT_NEAR(back.At(k, f), load.At(k, f), 5e-12 * std::abs(load.At(k, f)))
          << "k = " << k << " floor " << f;
    }
  }
  // A shared load is written once per floor column.
  const WindLoad shared = PaperLoad(77, false);
  WriteWindCsv(path, shared, 10, kFloors);
  const WindLoad shared_back = ReadWindCsv(path, kFloors, kDt);
  EXPECT_EQ(shared_back.columns(), kFloors);
  EXPECT_EQ(shared_back.At(9, 4), shared_back.At(9, 0));
  std::filesystem::remove(path);
}

TEST(WriteWindCsv, WritesAProfiledLoadAsOneColumnPerFloorWithTheRamp) {
  const std::vector<double> profile{0.5, 0.75, 1.0};
  WindLoad load({4.0, 8.0, -2.0, 6.0}, profile, true, kDt);
  load.set_ramp_steps(2);
  const auto path = TempPath("profiled.csv");
  WriteWindCsv(path, load, 6, 3);
  const WindLoad back = ReadWindCsv(path, 3, kDt);
  ASSERT_EQ(back.columns(), 3);
  ASSERT_EQ(back.rows(), 6);
  EXPECT_TRUE(back.profile().empty());
  for (std::int64_t k = 0; k < 6; ++k) {
    const double ramp = k == 0 ? 0.0 : k == 1 ? 0.5 : 1.0;  // ½(1 − cos(πk/2))
    for (int f = 0; f < 3; ++f) {
      const double expected = ramp * load.At(k, f);
      EXPECT_NEAR(back.At(k, f), expected, 1e-12 * std::abs(expected))
          << "k = " << k << " floor " << f;
    }
  }
  EXPECT_THROW(WriteWindCsv(path, load, 6, 4), std::invalid_argument);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace amdtdc::wind
