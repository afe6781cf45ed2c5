#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <sstream>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/progress.hpp"
#include "amdtdc/report/figures.hpp"
#include "amdtdc/report/outputs.hpp"
#include "amdtdc/sim/sweep.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

/// "Almost completely mitigated" read as a peak reduced by at least 90 %.
constexpr double kAlmostCompletely = 0.10;

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

struct Run {
  double ratio;
  std::string folder;
  sim::PairResult result;
};

bool Monotone(const sim::SweepResult& s, bool increasing_accel) {
  for (std::size_t i = 1; i < s.points.size(); ++i) {
    const auto& a = s.points[i - 1].controlled;
    const auto& b = s.points[i].controlled;
    if (!a.stable || !b.stable) return false;
    if (increasing_accel ? b.peak_top_accel_mps2 < a.peak_top_accel_mps2
                         : b.peak_force_n > a.peak_force_n) {
      return false;
    }
  }
  return true;
}

std::string Report(const sim::SimSetup& setup, const config::Scenario& scenario,
                   const sim::SweepResult& sweep, const std::vector<Run>& runs,
                   const sim::RunMetrics& at_049, double wall_s) {
  const auto& modes = setup.building.modes();
  const double u_peak = sweep.uncontrolled.peak_top_accel_mps2;
  auto norm = [&](const sim::RunMetrics& m) { return m.peak_top_accel_mps2 / u_peak; };
  const sim::SweepPoint& first = sweep.points.front();
  const sim::SweepPoint& last = sweep.points.back();
  const bool accel_up = Monotone(sweep, true);
  const bool force_down = Monotone(sweep, false);
  auto run = [&](double ratio) -> const Run& {
    for (const Run& r : runs) {
      if (r.ratio == ratio) return r;
    }
    return runs.front();
  };
  const Run& r1 = run(1);
  const Run& r5 = run(5);
  const Run& r8000 = run(8000);
  const double table1[5] = {0.52, 1.73, 2.95, 3.68, 5.38};
  const int n = setup.building.dofs();
  const double m_n = setup.building.mass()(n - 1, n - 1);

  std::ostringstream o;
  o << "# amdtdc reproduction of Jang, Jung & Moon, AMD with TDC\n\n";
  o << "Scenario `" << scenario.file.string() << "`, " << scenario.sim.duration_s << " s at "
    << setup.dt_s * 1e3 << " ms, " << (scenario.controller.tde == control::TdeMode::kAligned ? "time-aligned" : "paper")
    << " delay estimate, wind seed " << scenario.wind.seed << ". Made by `amdtdc reproduce-paper` in "
    << Fmt("%.1f", wall_s) << " s.\n\n";
  o << "## The paper's statements beside our numbers\n\n";
  o << "| what the paper states | paper | amdtdc | holds |\n|---|---|---|---|\n";
  std::string freqs;
  double max_err = 0.0;
  for (int j = 0; j < n; ++j) {
    freqs += (j ? ", " : "") + Fmt("%.4f", modes.frequency_hz[j]);
    if (n == 5) max_err = std::max(max_err, std::abs(modes.frequency_hz[j] / table1[j] - 1));
  }
  o << "| Table 1 natural frequencies (Hz) | 0.52, 1.73, 2.95, 3.68, 5.38 | " << freqs
    << " | " << (n == 5 && max_err < 1e-6 ? "yes" : "no") << " |\n";
  o << "| b_r = Σ 1/m̄_j; b̂ = n/m_n ≈ 5 b_r for m_n = 20 t (Eq. 27, Sec. 3.3) | 5/20000 = 2.5e-4 ≈ 5 b_r | b_r = "
    << Fmt("%.6g", modes.b_r) << " 1/kg = 1/m_n exactly; n/m_n = " << Fmt("%.6g", n / m_n)
    << " = " << Fmt("%.6g", n / m_n / modes.b_r) << " b_r | "
    << (std::abs(modes.b_r * m_n - 1) < 1e-9 ? "yes" : "no") << " |\n";
  o << "| stable for b̂ > b/2 (Eq. 26); the sweep starts at 0.51 | 0.51 stable | 0.51: "
    << (first.controlled.stable ? "stable" : "diverged") << " over " << scenario.sim.duration_s
    << " s; 0.49: " << (at_049.stable ? "stable (!)" : "diverged, stopped at t = " + Fmt("%.3f", at_049.stopped_at_s) + " s")
    << " | " << (first.controlled.stable && !at_049.stable ? "yes" : "no") << " |\n";
  o << "| normalised max top-floor accel increases from b̂/b = 0.51 to 8000 (Fig. 5a) | increasing | "
    << Fmt("%.4f", norm(first.controlled)) << " → " << Fmt("%.4f", norm(last.controlled))
    << (accel_up ? ", monotone" : ", NOT monotone") << " | " << (accel_up ? "yes" : "no") << " |\n";
  o << "| required max control force decreases (Fig. 5b) | decreasing | "
    << Fmt("%.4g", first.controlled.peak_force_n) << " N → " << Fmt("%.4g", last.controlled.peak_force_n)
    << (force_down ? " N, monotone" : " N, NOT monotone") << " | " << (force_down ? "yes" : "no") << " |\n";
  o << "| b̂/b = 1: acceleration almost completely mitigated (Fig. 6a) | almost completely | normalised peak "
    << Fmt("%.4f", r1.result.normalized_peak_accel()) << ", peak force "
    << Fmt("%.4g", r1.result.controlled.peak_force_n) << " N | "
    << (r1.result.normalized_peak_accel() <= kAlmostCompletely ? "yes" : "no") << " |\n";
  o << "| b̂/b = 8000: control performance very poor (Fig. 6c) | very poor | normalised peak "
    << Fmt("%.4f", r8000.result.normalized_peak_accel()) << " | "
    << (r8000.result.normalized_peak_accel() > 0.5 ? "yes" : "no") << " |\n";
  o << "| b̂/b = 5: max response almost completely mitigated, reasonable force (Fig. 7) | almost completely | normalised peak "
    << Fmt("%.4f", r5.result.normalized_peak_accel()) << ", rms " << Fmt("%.4f", r5.result.normalized_rms_accel())
    << ", peak force " << Fmt("%.4g", r5.result.controlled.peak_force_n) << " N | "
    << (r5.result.normalized_peak_accel() <= kAlmostCompletely ? "yes" : "no") << " |\n\n";
  o << "\"Almost completely mitigated\" is read here as a peak reduced by at least "
    << Fmt("%.0f", 100 * (1 - kAlmostCompletely)) << " % (normalised peak ≤ " << kAlmostCompletely
    << "); \"very poor\" as a normalised peak above 0.5.\n\n";
  o << "## Runs\n\n| b̂/b | stable | peak accel (m/s²) | uncontrolled (m/s²) | normalised peak | normalised rms | peak force (N) | rms force (N) | folder |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Run& r : runs) {
    const auto& c = r.result.controlled;
    o << "| " << r.ratio << " | " << (c.stable ? "yes" : "no") << " | " << Fmt("%.4g", c.peak_top_accel_mps2)
      << " | " << Fmt("%.4g", r.result.uncontrolled.peak_top_accel_mps2) << " | "
      << Fmt("%.4f", r.result.normalized_peak_accel()) << " | " << Fmt("%.4f", r.result.normalized_rms_accel())
      << " | " << Fmt("%.4g", c.peak_force_n) << " | " << Fmt("%.4g", c.rms_force_n) << " | `" << r.folder << "/` |\n";
  }
  o << "\n## Fig. 5 sweep (sweep.csv)\n\n| b̂/b | stable | normalised peak | normalised rms | peak force (N) | rms force (N) |\n|---|---|---|---|---|---|\n";
  for (const sim::SweepPoint& p : sweep.points) {
    const auto& c = p.controlled;
    o << "| " << Fmt("%.4g", p.bhat_over_b) << " | " << (c.stable ? "yes" : "no") << " | "
      << Fmt("%.4f", norm(c)) << " | " << Fmt("%.4f", c.rms_top_accel_mps2 / sweep.uncontrolled.rms_top_accel_mps2)
      << " | " << Fmt("%.4g", c.peak_force_n) << " | " << Fmt("%.4g", c.rms_force_n) << " |\n";
  }
  o << "\nFigures: `fig5.png` (Fig. 5), `fig6.png` (Fig. 6), `fig7.png` (Fig. 7). Uncontrolled peak top-floor "
       "acceleration "
    << Fmt("%.4g", u_peak) << " m/s², rms " << Fmt("%.4g", sweep.uncontrolled.rms_top_accel_mps2) << " m/s².\n";
  return o.str();
}

}  // namespace

int ReproducePaper(const ReproduceOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::filesystem::path preset = o.config.empty() ? PaperPreset() : std::filesystem::path(o.config);
  ScenarioOptions so{preset.string(), {}, true};
  const config::Scenario scenario = LoadScenario(so);
  const sim::SimSetup setup = sim::BuildSetup(scenario, true);
  const std::filesystem::path dir = o.out;
  PrepareOutDir(dir);
  std::printf("reproducing the paper with %s (%lld steps per run)\n", preset.string().c_str(),
              static_cast<long long>(setup.steps));

  const std::vector<double> ratios = sim::LogSpace(0.51, 8000, 30);
  sim::SweepResult sweep;
  {
    ProgressBar bar("Fig. 5 sweep", static_cast<long long>(ratios.size()) + 1);
    sweep = sim::RunSweep(setup, ratios, o.threads, [&] { bar.Advance(); });
  }
  report::WriteSweepCsv(dir / "sweep.csv", sweep);
  report::PlotSweep(dir);

  control::TdcParams below = setup.tdc;
  below.bhat_per_kg = 0.49 * setup.b_true_per_kg;
  const sim::RunMetrics at_049 = sim::RunControlled(
      setup, below, sim::DivergenceLimits::From(sweep.uncontrolled, setup.divergence_factor),
      nullptr, 1);

  std::vector<Run> runs;
  for (double ratio : {1.0, 100.0, 8000.0, 5.0}) {
    sim::SimSetup s = setup;
    s.tdc.bhat_per_kg = ratio * setup.b_true_per_kg;
    const std::string folder = "ratio-" + Fmt("%g", ratio);
    PrepareOutDir(dir / folder);
    sim::PairResult r = RunAndWrite(s, scenario, dir / folder, false, folder);
    PrintPair(folder, s, r);
    runs.push_back(Run{ratio, folder, r});
  }
  const std::string runs6[3] = {"ratio-1", "ratio-100", "ratio-8000"};
  const std::string labels6[3] = {"b̂/b = 1", "b̂/b = 100", "b̂/b = 8000"};
  report::PlotFig6(dir, runs6, labels6);
  report::PlotFig7(dir, "ratio-5", "b̂/b = 5 (b̂ = n/m_n)");
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::string md = Report(setup, scenario, sweep, runs, at_049, wall);
  WriteFileAtomically(dir / "report.md", md);
  std::printf("\n%s\nwrote %s/{report.md,sweep.csv,fig5.png,fig6.png,fig7.png} in %.1f s\n",
              md.substr(md.find("## The paper"), md.find("## Runs") - md.find("## The paper")).c_str(),
              dir.string().c_str(), wall);
  return 0;
}

}  // namespace amdtdc::cli
