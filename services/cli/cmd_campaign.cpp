// amdtdc fault-campaign: every fault of docs/safety.md, one realtime launch each, checked
// against its bounds; writes DIR/campaign.md and DIR/campaign.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/error.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

namespace fs = std::filesystem;

/// One row of the campaign: a launch with one fault, and what must hold.
struct Row {
  const char* name;
  const char* fault;       ///< with T for the injection time, e.g. "controller:kill@T"
  bool standby = false;
  const char* expect;      ///< the documented outcome, for the table
  /// > 0: the row's own run length, the fault at its middle (the ridden-through stall rows
  /// run as long as the main job, so that their normalised peak is on its scale).
  double duration_s = 0;
};

const Row kRows[] = {
    {"controller-kill", "controller:kill@T", false,
     "actuator SAFE ≤ hold_s + 10 ms after the last valid command; top-floor acceleration after it ≤ 1.4 × uncontrolled (docs/safety.md)"},
    {"controller-stop", "controller:stop@T+0.5", false,
     "as controller-kill; control resumes after SIGCONT"},
    {"controller-stall-30ms", "controller:stop@T+0.03", false,
     "ridden through: no SAFE, stable, normalised peak ≤ 0.2", 60.0},
    {"plant-stall-30ms", "plant:stop@T+0.03", false,
     "ridden through: no SAFE, stable, normalised peak ≤ 0.2", 60.0},
    {"sensor-stall-30ms", "sensor:stop@T+0.03", false,
     "ridden through: no SAFE, stable, normalised peak ≤ 0.2", 60.0},
    {"wind-stall-30ms", "wind:stop@T+0.03", false,
     "ridden through: no SAFE, stable, normalised peak ≤ 0.2", 60.0},
    {"supervisor-stall-30ms", "supervisor:stop@T+0.03", false,
     "ridden through: no SAFE, stable, normalised peak ≤ 0.2", 60.0},
    {"plant-stall-500ms", "plant:stop@T+0.5", false,
     "actuator SAFE ≤ hold_s + 10 ms after the last valid command; back to ACTIVE after"},
    {"sensor-stall-500ms", "sensor:stop@T+0.5", false,
     "actuator SAFE ≤ hold_s + 10 ms after the last valid command; back to ACTIVE after"},
    {"wind-stall-500ms", "wind:stop@T+0.5", false,
     "the wind is buffered ahead: no SAFE, stable, normalised peak ≤ 0.2", 60.0},
    {"supervisor-stall-500ms", "supervisor:stop@T+0.5", false,
     "the loop runs on without it: no SAFE, stable, normalised peak ≤ 0.2", 60.0},
    {"controller-restart", "controller:restart@T", false,
     "DEGRADED (ridden through if it is back within the release) or SAFE, then resumes with a force step ≤ 5 % of the limit"},
    {"standby-takeover", "controller:kill@T", true,
     "the hot standby takes over ≤ 10 ms, force step ≤ 5 % of the limit, actuator not tripped"},
    {"sensor-dropout", "sensor:dropout@T+1", false,
     "detected ≤ 10 ms; SAFE; back to ACTIVE after the stream returns"},
    {"sensor-stuck", "sensor:stuck@T+1", false,
     "detected within the stuck window (50 samples) + 10 ms; SAFE; back to ACTIVE after"},
    {"sensor-nan", "sensor:nan@T", false, "detected ≤ 10 ms; DEGRADED; back to ACTIVE"},
    {"sensor-spike", "sensor:spike@T", false, "detected ≤ 10 ms; DEGRADED; back to ACTIVE"},
    {"command-delay", "command:delay=2ms@T+3", false, "late commands counted; stable"},
    {"command-drop", "command:drop=10%@T+3", false, "missing commands counted; stable"},
    {"command-corrupt", "command:corrupt@T", false,
     "rejected by its CRC and counted; never applied"},
    {"plant-kill", "plant:kill@T", false, "the others hold; supervisor SAFE and says why"},
    {"supervisor-kill", "supervisor:kill@T", false, "the loop continues to the end"},
    {"supervisor-restart", "supervisor:restart@T", false,
     "the loop continues; the new supervisor takes up the actuator's mode"},
    {"wind-kill", "wind:kill@T", false, "the plant holds the last wind; DEGRADED, says why"},
};

std::string Num(double v, int digits = 3) {
  if (v < 0) return "—";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

std::string Fault(const Row& row, double at_s) {
  std::string f = row.fault;
  const auto p = f.find("@T");
  char t[32];
  std::snprintf(t, sizeof t, "@%g", at_s);
  return f.replace(p, 2, t);
}

bool Has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

/// The bounds of docs/safety.md for one row; returns what failed (empty: the row passes).
std::vector<std::string> Check(const Row& row, const LaunchReport& r) {
  std::vector<std::string> bad;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) bad.push_back(what);
  };
  if (r.faults.size() != 1) {
    bad.push_back("no fault outcome");
    return bad;
  }
  const FaultOutcome& f = r.faults.front();
  const std::string name = row.name;
  const double limit = r.force_limit_n;
  const double hold = r.hold_s;
  const double detect = f.detected_at_s >= 0 ? f.detected_at_s - f.injected_at_s : 1e9;
  need(f.non_finite_forces == 0, "a non-finite force was applied");
  auto safe_in_time = [&] {
    need(f.actuator_safe_at_s >= 0 &&
             f.actuator_safe_at_s - f.last_valid_command_s <= hold + 0.010 + 1e-9,
         "actuator not SAFE within hold_s + 10 ms of the last valid command");
  };
  const bool stall = name.find("-stall-") != std::string::npos;
  const bool ridden = stall && (name.find("-30ms") != std::string::npos ||
                                name.rfind("wind-", 0) == 0 || name.rfind("supervisor-", 0) == 0);
  if (name == "controller-kill" || name == "controller-stop") {
    safe_in_time();
    // The release is smooth: no jolt. A lost controller still lets the building beat past the
    // uncontrolled envelope (free vibration on top of the forced one, up to 1.25 × from rest
    // offline, 1.35 with the release: tests/release_test.cpp), so the bound is 1.4, not 1.0.
    need(f.peak_accel_after_mps2 <= 1.4 * f.uncontrolled_envelope_mps2,
         "top-floor acceleration after the fault beyond 1.4 × the uncontrolled twin's envelope");
    if (name == "controller-stop") need(f.recovered_at_s >= 0, "control did not resume after SIGCONT");
  } else if (ridden) {
    need(f.safe_transitions == 0, "the supervisor went SAFE (" +
                                      std::to_string(f.safe_transitions) + " times)");
    need(r.stable, "unstable");
    need(r.normalized_peak_accel <= 0.2, "normalised peak of the run " +
                                             std::to_string(r.normalized_peak_accel) + " > 0.2");
  } else if (stall) {
    safe_in_time();
    need(f.recovered_at_s >= 0, "not back to ACTIVE after the stall");
  } else if (name == "controller-restart") {
    need(f.mode_reached == "SAFE" || f.mode_reached == "DEGRADED",
         "neither DEGRADED nor SAFE while the controller was down");
    need(f.recovered_at_s >= 0, "control did not resume after the restart");
    need(f.max_force_step_n <= 0.05 * limit, "force step above 5 % of the force limit");
  } else if (name == "standby-takeover") {
    need(f.takeover_at_s >= 0 && f.takeover_at_s - f.injected_at_s <= 0.010 + 1e-9,
         "the standby did not take over within 10 ms");
    need(f.max_force_step_n <= 0.05 * limit, "force step above 5 % of the force limit");
    // A later stall of the host may still trip the actuator; the takeover itself must not.
    need(f.actuator_safe_at_s < 0 || f.actuator_safe_at_s > f.injected_at_s + 0.1,
         "the actuator went SAFE at the takeover");
  } else if (name.rfind("sensor-", 0) == 0) {
    const double window = name == "sensor-stuck" ? 0.050 : 0.0;
    need(detect <= window + 0.010 + 1e-9, "not detected in time");
    // At least as severe as documented (a stall of the host may have made it SAFE already).
    const bool safe = name == "sensor-dropout" || name == "sensor-stuck";
    need(f.mode_reached == "SAFE" || (!safe && f.mode_reached == "DEGRADED"),
         std::string("mode reached ") + f.mode_reached + ", documented " +
             (safe ? "SAFE" : "DEGRADED"));
    need(f.recovered_at_s >= 0, "no recovery after the fault cleared");
  } else if (name == "command-delay") {
    need(r.stable, "unstable");
    need(r.late > 0, "late commands not counted");
  } else if (name == "command-drop") {
    need(r.stable, "unstable");
    need(f.detected_by == "plant:command_missing" || r.lost > 0, "missing commands not counted");
  } else if (name == "command-corrupt") {
    need(r.rejected >= 1, "the corrupt command was not counted");
    need(f.detected_by == "plant:command_corrupt", "not reported as corrupt");
  } else if (name == "plant-kill") {
    need(!r.completed, "the run completed although the plant was killed");
    need(f.supervisor_safe_at_s >= 0, "the supervisor did not go SAFE");
  } else if (name == "supervisor-kill") {
    need(r.completed && r.stable, "the loop did not run to the end, stable");
  } else if (name == "supervisor-restart") {
    need(r.completed && r.stable, "the loop did not run to the end, stable");
    need(Has(r.info_codes, "supervisor_recovered"), "the new supervisor did not take up the mode");
  } else if (name == "wind-kill") {
    need(r.completed, "the loop did not run to the end");
    need(f.mode_reached == "DEGRADED" || f.mode_reached == "SAFE", "no reaction to the lost wind");
  }
  return bad;
}

}  // namespace

int FaultCampaign(const CampaignOptions& o) {
  std::vector<const Row*> rows;
  for (const Row& r : kRows) {
    if (o.only.empty() || Has(o.only, r.name)) rows.push_back(&r);
  }
  for (const std::string& n : o.only) {
    if (std::none_of(std::begin(kRows), std::end(kRows), [&](const Row& r) { return n == r.name; })) {
      std::string names;
      for (const Row& r : kRows) names += std::string(names.empty() ? "" : ", ") + r.name;
      throw InputError("--only " + n + ": no such row; rows: " + names);
    }
  }
  // The bounds are relative to the force limit: a scenario without one gets --force-limit.
  ScenarioOptions scenario = o.scenario;
  if (!std::isfinite(LoadScenario(scenario).actuator.force_limit_n)) {
    char set[64];
    std::snprintf(set, sizeof set, "actuator.force_limit_n=%.17g", o.force_limit_n);
    scenario.sets.insert(scenario.sets.begin(), set);
    std::fprintf(stderr, "the scenario has no actuator force limit: using --force-limit %g N\n",
                 o.force_limit_n);
  }
  const fs::path dir = o.out;
  PrepareOutDir(dir);
  const double duration = o.at_s + o.after_s;
  // Rows go into the temporary files as they come (a crash leaves those); the final names
  // appear only when the campaign is complete.
  const fs::path md_path = dir / "campaign.md", csv_path = dir / "campaign.csv";
  const fs::path md_tmp = dir / "campaign.md.tmp", csv_tmp = dir / "campaign.csv.tmp";
  std::ofstream md(md_tmp);
  std::ofstream csv(csv_tmp);
  if (!md || !csv) throw std::runtime_error(dir.string() + ": cannot write campaign.*.tmp");
  csv << "fault,spec,detection_latency_ms,detected_by,mode_reached,peak_force_after_n,"
         "recovered_at_s,max_force_step_n,late,lost,rejected,pass,failed_bounds\n";
  md << "# Fault campaign\n\n"
     << "Scenario `" << o.scenario.config << "`, realtime, each fault injected at t = " << o.at_s
     << " s of a " << duration << " s run (the ridden-through stall rows: at 30 s of 60 s).\n\n"
     << "| fault | detection (ms) | detected by | mode reached | peak force after (kN) | "
        "recovered at (s) | max force step (N) | late / lost / rejected | within bounds |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  int failed = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& row = *rows[i];
    std::fprintf(stderr, "\n[%zu/%zu] %s\n", i + 1, rows.size(), row.name);
    LaunchReport report;
    LaunchOptions lo;
    lo.scenario = scenario;
    lo.mode = "realtime";
    lo.duration_s = row.duration_s > 0 ? row.duration_s : duration;
    lo.out = (dir / row.name).string();
    lo.domain = o.domain;
    lo.figures = false;
    lo.standby = row.standby;
    lo.faults = {Fault(row, row.duration_s > 0 ? row.duration_s / 2 : o.at_s)};
    lo.report = &report;
    std::vector<std::string> bad;
    try {
      Launch(lo);
      bad = Check(row, report);
    } catch (const std::exception& e) {
      bad = {std::string("the run failed: ") + e.what()};
    }
    const FaultOutcome f = report.faults.empty() ? FaultOutcome{} : report.faults.front();
    const double latency_ms =
        f.detected_at_s >= 0 ? (f.detected_at_s - f.injected_at_s) * 1e3 : -1.0;
    std::string failures;
    for (const std::string& b : bad) failures += (failures.empty() ? "" : "; ") + b;
    if (!bad.empty()) ++failed;
    auto field = [](const std::string& v) { return CsvField(v); };
    auto plain = [](double v, int digits) { return v < 0 ? std::string() : Num(v, digits); };
    csv << row.name << ',' << field(lo.faults.front()) << ',' << plain(latency_ms, 1) << ','
        << field(f.detected_by) << ',' << f.mode_reached << ',' << plain(f.peak_force_after_n, 0)
        << ',' << plain(f.recovered_at_s, 3) << ',' << plain(f.max_force_step_n, 0) << ','
        << report.late << ',' << report.lost << ',' << report.rejected << ','
        << (bad.empty() ? "yes" : "no") << ',' << field(failures) << '\n';
    csv.flush();
    md << "| `" << lo.faults.front() << "`" << (row.standby ? " (hot standby)" : "") << " | "
       << Num(latency_ms, 1) << " | " << f.detected_by << " | " << f.mode_reached << " | "
       << Num(f.peak_force_after_n / 1e3, 1) << " | " << Num(f.recovered_at_s) << " | "
       << Num(f.max_force_step_n, 0) << " | " << report.late << " / " << report.lost << " / "
       << report.rejected << " | " << (bad.empty() ? "yes" : "**no**: " + failures) << " |\n";
    md.flush();
  }
  md << "\nBounds: " << "docs/safety.md. Per row: DIR/<fault>/summary.json.\n";
  md.close();
  csv.close();
  if (!md || !csv) throw std::runtime_error(dir.string() + ": write failed (disk full?)");
  fs::rename(md_tmp, md_path);
  fs::rename(csv_tmp, csv_path);
  std::printf("\ncampaign: %zu rows, %d outside their bounds; wrote %s/campaign.{md,csv}\n",
              rows.size(), failed, dir.string().c_str());
  return failed == 0 ? 0 : 1;
}

}  // namespace amdtdc::cli
