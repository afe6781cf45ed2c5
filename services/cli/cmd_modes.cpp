#include <cmath>
#include <cstdio>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/error.hpp"
#include "amdtdc/common/json.hpp"
#include "amdtdc/common/progress.hpp"
#include "amdtdc/sim/modes_study.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

std::vector<int> Counts(const ModesOptions& o, int n) {
  if (o.modes.empty()) return sim::DefaultModeCounts(n);
  std::vector<int> counts;
  for (double v : ParseNumberList("--modes", o.modes)) {
    if (v != std::floor(v) || v < 1 || v > n) {
      throw InputError("--modes " + o.modes + ": " + FormatSignificant(v, 6) +
                       " is not a mode count in 1.." + std::to_string(n));
    }
    counts.push_back(static_cast<int>(v));
  }
  return counts;
}

void WriteStudy(const std::filesystem::path& dir, const sim::ModeStudy& study, int n) {
  CsvWriter csv(dir / "modes.csv",
                {"modes", "highest_kept_hz", "response_error", "uncontrolled_peak_error",
                 "uncontrolled_rms_error", "controlled_peak_error", "controlled_rms_error",
                 "controlled_stable"});
  for (const sim::ModeCountRow& r : study.rows) {
    csv.Row({static_cast<double>(r.modes), r.highest_kept_hz, r.response_error,
             r.uncontrolled_peak_error, r.uncontrolled_rms_error, r.controlled_peak_error,
             r.controlled_rms_error, r.controlled_stable ? 1.0 : 0.0});
  }
  csv.Close();
  JsonWriter j;
  j.BeginObject();
  j.Integer("floors", n);
  j.Number("accuracy", study.accuracy);
  j.Number("band_hz", study.band_hz);
  j.Integer("needed_modes", study.needed);
  j.Number("full_controlled_peak_accel_mps2", study.full.controlled.peak_top_accel_mps2);
  j.Number("full_uncontrolled_peak_accel_mps2", study.full.uncontrolled.peak_top_accel_mps2);
  j.EndObject();
  WriteFileAtomically(dir / "modes.json", j.str());
}

}  // namespace

int StudyModes(const ModesOptions& o) {
  const config::Scenario scenario = LoadScenario(o.scenario);
  const sim::SimSetup setup = sim::BuildSetup(scenario, o.scenario.allow_unstable);
  const int n = setup.building.dofs();
  const std::vector<int> counts = Counts(o, n);
  std::filesystem::path dir;
  if (!o.out.empty()) {
    dir = o.out;
    PrepareOutDir(dir);
  }
  ProgressBar bar("modes", static_cast<long long>(counts.size()) + 1);
  const sim::ModeStudy study =
      sim::StudyModes(setup, counts, o.accuracy, o.band_hz, [&](int, int) { bar.Advance(); });
  bar.Finish();
  std::printf("%d floors, %.0f s of the scenario's wind; errors against all %d modes "
              "(top-floor acceleration)\n",
              n, scenario.sim.duration_s, n);
  std::printf("%6s %10s %12s %12s %12s %12s %12s\n", "modes", "f_r Hz", "H err <band", "unc peak",
              "unc rms", "ctl peak", "ctl rms");
  for (const sim::ModeCountRow& r : study.rows) {
    std::printf("%6d %10.4g %12.3e %12.3e %12.3e %12.3e %12.3e%s\n", r.modes, r.highest_kept_hz,
                r.response_error, r.uncontrolled_peak_error, r.uncontrolled_rms_error,
                r.controlled_peak_error, r.controlled_rms_error,
                r.controlled_stable ? "" : "  (controlled run diverged)");
  }
  std::printf("H err: max |H_r - H| / max |H| of the top-floor acceleration per newton of top "
              "force, 0..%g Hz\n",
              study.band_hz);
  std::printf("needed: building.modes: %d keeps peak and RMS within %g %% (controlled and "
              "uncontrolled)%s\n",
              study.needed, 100.0 * study.accuracy,
              study.needed == n ? " — no reduced count tried meets it: use the full building"
                                : "");
  if (!dir.empty()) {
    WriteStudy(dir, study, n);
    std::printf("wrote %s/{modes.csv,modes.json}\n", dir.string().c_str());
  }
  return 0;
}

}  // namespace amdtdc::cli
