#include <spdlog/spdlog.h>

#include <cstdio>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/progress.hpp"
#include "amdtdc/report/figures.hpp"
#include "amdtdc/report/outputs.hpp"
#include "amdtdc/sim/sweep.hpp"
#include "commands.hpp"

namespace amdtdc::cli {

int Simulate(const SimulateOptions& o) {
  const config::Scenario scenario = LoadScenario(o.scenario);
  const sim::SimSetup setup = sim::BuildSetup(scenario, o.scenario.allow_unstable);
  const std::filesystem::path dir = o.out;
  PrepareOutDir(dir);
  spdlog::info("simulating {} s at dt = {} s ({} steps), controlled and uncontrolled",
               scenario.sim.duration_s, setup.dt_s, setup.steps);
  const sim::PairResult r = RunAndWrite(setup, scenario, dir, o.figures, scenario.file.filename().string());
  PrintPair("simulate", setup, r);
  if (!r.controlled.stable) {
    std::printf("controlled run stopped at t = %.3f s: %s (limit %g × the uncontrolled peak)\n",
                r.controlled.stopped_at_s, r.controlled.stop_reason.c_str(),
                setup.divergence_factor);
  }
  std::printf("wrote %s/{summary.json,timeseries.csv,psd.csv%s}\n", dir.string().c_str(),
              o.figures ? ",timeseries.png,psd.png" : "");
  return 0;
}

namespace {

std::vector<double> SweepRatios(const SweepOptions& o) {
  if (o.ratios.empty() == o.ratios_log.empty()) {
    throw InputError("sweep: give exactly one of --ratios A,B,C and --ratios-log LO:HI:COUNT");
  }
  if (!o.ratios.empty()) return ParseNumberList("--ratios", o.ratios);
  std::string text = o.ratios_log;
  for (char& c : text) c = c == ':' ? ',' : c;
  std::vector<double> v = ParseNumberList("--ratios-log", text);
  if (v.size() != 3 || !(v[0] > 0) || !(v[1] > v[0]) || v[2] < 2 || v[2] != static_cast<int>(v[2])) {
    throw InputError("--ratios-log " + o.ratios_log +
                     ": expected LO:HI:COUNT with 0 < LO < HI and a whole COUNT >= 2, "
                     "e.g. 0.51:8000:30");
  }
  return sim::LogSpace(v[0], v[1], static_cast<int>(v[2]));
}

}  // namespace

int Sweep(const SweepOptions& o) {
  const std::vector<double> ratios = SweepRatios(o);
  const config::Scenario scenario = LoadScenario(o.scenario);
  const sim::SimSetup setup = sim::BuildSetup(scenario, true);
  for (double r : ratios) {
    if (!(r > 0)) throw InputError("sweep: ratio " + std::to_string(r) + " must be > 0");
    if (!o.scenario.allow_unstable && !(r > 0.5)) {
      throw InputError("sweep: b̂/b = " + std::to_string(r) +
                       " is at or below the stability bound 0.5 (Eq. 26): remove it, or pass "
                       "--allow-unstable for a stability study");
    }
  }
  const std::filesystem::path dir = o.out;
  PrepareOutDir(dir);
  const auto t0 = std::chrono::steady_clock::now();
  sim::SweepResult result;
  {
    ProgressBar bar("sweep", static_cast<long long>(ratios.size()) + 1);
    result = sim::RunSweep(setup, ratios, o.threads, [&] { bar.Advance(); });
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report::WriteSweepCsv(dir / "sweep.csv", result);
  report::PlotSweep(dir);
  std::printf("%12s %7s %10s %10s %14s %14s\n", "bhat_over_b", "stable", "norm_peak",
              "norm_rms", "peak_force_n", "rms_force_n");
  for (const sim::SweepPoint& p : result.points) {
    std::printf("%12.5g %7s %10.4f %10.4f %14.5g %14.5g\n", p.bhat_over_b,
                p.controlled.stable ? "yes" : "NO",
                p.controlled.peak_top_accel_mps2 / result.uncontrolled.peak_top_accel_mps2,
                p.controlled.rms_top_accel_mps2 / result.uncontrolled.rms_top_accel_mps2,
                p.controlled.peak_force_n, p.controlled.rms_force_n);
  }
  std::printf("%zu runs of %lld steps + the uncontrolled twin in %.2f s; wrote %s/{sweep.csv,fig5.png}\n",
              ratios.size(), static_cast<long long>(setup.steps), wall, dir.string().c_str());
  return 0;
}

}  // namespace amdtdc::cli
