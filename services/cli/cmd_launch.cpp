#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/fault_spec.hpp"
#include "amdtdc/common/error.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/report/figures.hpp"
#include "amdtdc/report/outputs.hpp"
#include "amdtdc/transport/participant.hpp"
#include "commands.hpp"
#include "launch.hpp"
#include "launch_faults.hpp"

namespace amdtdc::cli {
namespace {

namespace fs = std::filesystem;
using transport::ServiceState;
const char* const kCoreServices[] = {"wind", "plant", "sensor", "controller", "supervisor"};

std::atomic<int> g_signal{0};
void OnSignal(int s) { g_signal.store(s); }

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// What the launcher has heard from each service.
struct Heard {
  std::map<std::string, transport::HeartbeatMsg> last;
  void Take(transport::Reader<transport::HeartbeatMsg>& r) {
    transport::HeartbeatMsg hb;
    while (r.Take(hb)) last[hb.service] = hb;
  }
  bool Ready(const std::string& s) const {
    auto it = last.find(s);
    return it != last.end() && it->second.state != ServiceState::kStarting &&
           it->second.state != ServiceState::kFailed;
  }
};

std::string Missing(const Heard& heard, const std::vector<std::string>& services, int domain,
                    const fs::path& logs) {
  std::string out;
  for (const std::string& s : services) {
    std::string item;
    auto it = heard.last.find(s);
    if (it == heard.last.end()) {
      item = "amdtdc-" + s + " sent no heartbeat on domain " + std::to_string(domain) +
             " (see " + (logs / (s + ".log")).string() + ")";
    } else if (!heard.Ready(s)) {
      item = "amdtdc-" + s + " is " +
             (it->second.detail.empty() ? std::string("not ready") : it->second.detail);
    }
    if (!item.empty()) out += (out.empty() ? "" : "; ") + item;
  }
  return out;
}

std::string Died(const ProcessGroup::Child& c) {
  std::string how = c.signal ? "was killed by signal " + std::to_string(c.signal)
                             : "exited with code " + std::to_string(c.exit_code);
  return "amdtdc-" + c.name + " (pid " + std::to_string(c.pid) + ") " + how +
         "; stopped the others. Last lines of " + c.log_file + ":\n" + Tail(c.log_file, 8);
}

void Progress(const transport::StatusMsg& s, double duration_s, bool tty) {
  std::fprintf(stderr,
               "%st = %7.2f / %.0f s  top accel %+9.4f m/s²  force %+11.1f N  late %llu  lost "
               "%llu  latency p50 %.0f µs%s",
               tty ? "\r" : "", s.t_s, duration_s, s.top_accel_mps2, s.force_n,
               static_cast<unsigned long long>(s.late_commands),
               static_cast<unsigned long long>(s.lost_commands), s.latency_p50_us,
               tty ? "   " : "\n");
  std::fflush(stderr);
}

struct LoopFigures {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;
};

LoopFigures Percentiles(std::vector<double> v) {
  LoopFigures f;
  if (v.empty()) return f;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * v.size())) - 1)];
  };
  f.p50 = at(0.5);
  f.p99 = at(0.99);
  f.p999 = at(0.999);
  f.max = v.back();
  return f;
}

}  // namespace

int Launch(const LaunchOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  config::Scenario scenario = LoadScenario(o.scenario);
  scenario.sim.duration_s = o.duration_s;
  sim::SimSetup setup = sim::BuildSetup(scenario, o.scenario.allow_unstable);
  setup.steps = scenario.sim.steps();
  if (!setup.wind.Covers(setup.steps)) {
    throw InputError("--duration " + std::to_string(o.duration_s) +
                     ": longer than the wind load in wind.csv");
  }
  if (std::find(o.external.begin(), o.external.end(), "plant") != o.external.end()) {
    throw InputError("--external plant: the plant must run here, its record makes the results");
  }
  std::vector<fault::FaultSpec> faults;
  for (const std::string& f : o.faults) faults.push_back(fault::ParseFaultSpec(f));
  if (!faults.empty() && o.mode != "realtime") {
    throw InputError("--fault needs --mode realtime: lockstep waits for every sample, so a "
                     "faulty service only stalls it");
  }
  if (o.standby && o.mode != "realtime") {
    throw InputError("--standby needs --mode realtime: in lockstep one controller answers each "
                     "sample");
  }
  for (const fault::FaultSpec& f : faults) {
    if (f.at_s >= o.duration_s) {
      throw InputError("--fault '" + f.text + "': at " + std::to_string(f.at_s) +
                       " s, not before the end of the run (--duration " +
                       std::to_string(o.duration_s) + ")");
    }
  }
  if (!faults.empty() && !std::isfinite(setup.actuator.force_limit_n)) {
    throw InputError("--fault: actuator.force_limit_n is .inf, but the fail-safe's bounds are "
                     "relative to the force limit: set one, e.g. --set actuator.force_limit_n=150000");
  }
  FaultRun fault_run(faults, setup.dt_s);
  fault_run.ExportToChildren();
  const fs::path dir = o.out;
  PrepareOutDir(dir);
  const fs::path logs = dir / "logs";
  PrepareOutDir(logs);
  fs::remove(dir / "plant" / "plant.csv");

  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::vector<std::string> common = {"--config", fs::absolute(o.scenario.config).string(),
                                     "--domain", std::to_string(o.domain),
                                     "--mode",   o.mode,
                                     "--duration", std::to_string(o.duration_s)};
  for (const std::string& s : o.scenario.sets) {
    common.push_back("--set");
    common.push_back(s);
  }
  if (o.scenario.allow_unstable) common.push_back("--allow-unstable");
  std::vector<std::string> services(std::begin(kCoreServices), std::end(kCoreServices));
  if (o.standby) services.push_back("controller-standby");
  if (o.record) services.push_back("recorder");
  ProcessGroup group;
  for (const std::string& s : services) {
    if (std::find(o.external.begin(), o.external.end(), s) != o.external.end()) continue;
    std::vector<std::string> args = common;
    std::string exe;
    if (s == "plant") {
      args.push_back("--out");
      args.push_back((dir / "plant").string());
      if (o.arm) args.push_back("--armed");
    } else if (s == "recorder") {
      args.push_back("--out");
      args.push_back((dir / "recording").string());
    } else if (s == "controller-standby") {
      args.push_back("--role");
      args.push_back("standby");
      exe = "amdtdc-controller";
    }
    group.Start(s, args, (logs / (s + ".log")).string(), exe);
  }
  std::printf("started %zu processes on domain %d (%s, %g s): ", group.children().size(),
              o.domain, o.mode.c_str(), o.duration_s);
  for (const auto& c : group.children()) std::printf("amdtdc-%s[%d] ", c.name.c_str(), c.pid);
  std::printf("\n");
  std::fflush(stdout);

  transport::Participant participant({o.domain, "amdtdc-launch", {}});
  auto heartbeats = participant.MakeReader<transport::HeartbeatMsg>(
      transport::kHeartbeatTopic, transport::profile::kStatusReader);
  auto statuses = participant.MakeReader<transport::StatusMsg>(transport::kStatusTopic,
                                                               transport::profile::kStatusReader);
  auto directives = participant.MakeWriter<transport::DirectiveMsg>(
      transport::kDirectiveTopic, transport::profile::kDirectiveWriter);
  auto events_in = participant.MakeReader<transport::EventMsg>(transport::kEventTopic,
                                                               transport::profile::kEventReader);
  auto events_out = participant.MakeWriter<transport::EventMsg>(transport::kEventTopic,
                                                                transport::profile::kEventWriter);
  // Only a fault run follows the loop sample by sample (to inject at the right time).
  std::unique_ptr<transport::Reader<transport::PlantOutputMsg>> outputs;
  if (fault_run.active()) {
    outputs = participant.MakeReader<transport::PlantOutputMsg>(transport::kPlantOutputTopic,
                                                                transport::profile::kMonitorReader);
  }

  auto fail = [&](const std::string& why) {
    group.StopAll(3000);
    throw std::runtime_error(why);
  };
  // The user's signal first: Ctrl-C reaches the services too, and they exit 0 of it.
  auto check_children = [&] {
    const ProcessGroup::Ended e = group.Poll(g_signal);
    if (e.user_signal) {
      group.StopAll(3000);
      std::fprintf(stderr, "\namdtdc: stopped by signal %d; every service stopped\n",
                   e.user_signal);
      return e.user_signal;
    }
    if (e.died) fail(Died(*e.died));
    return 0;
  };

  // 1. Discovery: every service reports ready (all its readers and writers matched).
  Heard heard;
  const auto t_discovery = std::chrono::steady_clock::now();
  while (true) {
    if (const int s = check_children()) return 128 + s;
    heard.Take(*heartbeats);
    if (Missing(heard, services, o.domain, logs).empty()) break;
    if (Seconds(t_discovery) > o.discovery_timeout_s) {
      fail("discovery timed out after " + std::to_string(static_cast<int>(o.discovery_timeout_s)) +
           " s: " + Missing(heard, services, o.domain, logs));
    }
    heartbeats->Wait(std::chrono::milliseconds(50));
  }
  std::printf("all services matched in %.2f s; starting the loop\n", Seconds(t_discovery));
  std::fflush(stdout);

  // 2. Run: START, then progress until the plant has run every step.
  transport::DirectiveMsg start;
  start.seq = 1;
  start.t_ns = rt::MonotonicNs();
  start.kind = transport::DirectiveKind::kStart;
  start.target = "*";
  directives->Write(start);
  if (o.arm) {
    // The actuator starts armed; the supervisor is told too, so that it re-arms an actuator
    // that tripped before the supervisor saw it ACTIVE.
    transport::DirectiveMsg arm = start;
    arm.seq = 2;
    arm.kind = transport::DirectiveKind::kArm;
    arm.target = "supervisor";
    arm.reason = "amdtdc launch arms at start";
    directives->Write(arm);
  }
  const bool tty = isatty(STDERR_FILENO) != 0;
  const auto t_run = std::chrono::steady_clock::now();
  auto last_print = t_run;
  const double print_every_s = tty ? 0.25 : 5.0;
  const double run_timeout_s = o.mode == "realtime" ? o.duration_s + 30.0 : 1e9;
  transport::StatusMsg status;
  transport::PlantOutputMsg output;
  double t_loop_s = 0.0;
  while (true) {
    if (const int s = check_children()) return 128 + s;
    heard.Take(*heartbeats);
    while (statuses->Take(status)) {
    }
    while (outputs && outputs->Take(output)) {
      t_loop_s = static_cast<double>(output.k) * setup.dt_s;
      fault_run.NoteActuator(t_loop_s, output.actuator_mode);
    }
    fault_run.TakeEvents(*events_in);
    fault_run.Poll(t_loop_s, group, *events_out);
    if (fault_run.PlantGone()) break;
    if (heard.last["plant"].state == ServiceState::kFinished) break;
    if (Seconds(last_print) >= print_every_s) {
      Progress(status, o.duration_s, tty);
      last_print = std::chrono::steady_clock::now();
    }
    if (Seconds(t_run) > run_timeout_s) fail("the plant did not finish in time");
    if (outputs) {
      outputs->Wait(std::chrono::milliseconds(2));
    } else {
      heartbeats->Wait(std::chrono::milliseconds(50));
    }
  }
  const double run_wall_s = Seconds(t_run);
  heard.Take(*heartbeats);
  if (tty) std::fprintf(stderr, "\n");

  // 3. Stop: STOP to everyone; they delete their DDS entities and exit 0.
  std::map<std::string, double> peak_rss_mb;
  for (const auto& c : group.children()) {
    if (c.running) peak_rss_mb[c.name] = ProcessGroup::PeakResidentMb(c.pid);
  }
  fault_run.Finish(group);

  transport::DirectiveMsg stop = start;
  stop.seq = 3;
  stop.kind = transport::DirectiveKind::kStop;
  directives->Write(stop);
  if (!group.WaitAll(5000)) group.StopAll(3000);
  heard.Take(*heartbeats);  // every service's last heartbeat, sent as it stopped
  for (const auto& c : group.children()) {
    if (!c.expected_exit && (c.exit_code != 0 || c.signal != 0)) fail(Died(c));
  }
  fault_run.TakeEvents(*events_in);
  if (fault_run.plant_killed()) {
    const int rc = fault_run.WritePlantLostSummary(dir, o.mode, o.domain);
    if (o.report) {
      o.report->completed = false;
      o.report->faults = fault_run.outcomes();
      o.report->info_codes = fault_run.InfoCodes();
      o.report->force_limit_n = setup.actuator.force_limit_n;
      o.report->hold_s = scenario.safety.hold_s;
    }
    return rc;
  }

  // 4. Results: the plant's record beside the uncontrolled twin computed here.
  const NumericTable rec = ReadNumericCsv(dir / "plant" / "plant.csv");
  const NumericTable floors = ReadNumericCsv(dir / "plant" / "floors.csv");
  const int n = setup.building.dofs();
  sim::Recording recording;
  recording.every = setup.output_every;
  sim::PairResult result;
  result.uncontrolled = sim::RunUncontrolled(setup, &recording.uncontrolled, recording.every);
  const sim::DivergenceLimits limits =
      sim::DivergenceLimits::From(result.uncontrolled, setup.divergence_factor);
  sim::MetricsAccumulator acc;
  std::vector<double> latencies;
  auto& c = recording.controlled;
  bool stable = true;
  double stopped_at = -1;
  std::size_t fr = 0;
  for (std::size_t r = 0; r < rec.rows(); ++r) {
    const double accel = rec.at(r, 2), disp = rec.at(r, 3), applied = rec.at(r, 5);
    if (stable && (std::abs(accel) > limits.accel_mps2 || std::abs(disp) > limits.disp_m)) {
      stable = false;
      stopped_at = rec.at(r, 1);
    }
    acc.Add(accel, disp, applied);
    if (rec.at(r, 7) >= 0) latencies.push_back(rec.at(r, 7));
    c.top_accel_full_mps2.push_back(accel);
    if (r % static_cast<std::size_t>(recording.every) == 0 && fr < floors.rows()) {
      c.top_accel_mps2.push_back(accel);
      c.top_disp_m.push_back(disp);
      c.force_command_n.push_back(rec.at(r, 6));
      c.force_applied_n.push_back(applied);
      for (int i = 0; i < n; ++i) c.floor_disp_m.push_back(floors.at(fr, 2 + i));
      for (int i = 0; i < n; ++i) c.floor_accel_mps2.push_back(floors.at(fr, 2 + n + i));
      ++fr;
    }
  }
  // Commands that came after their period count in the latency figures too.
  if (fs::exists(dir / "plant" / "late.csv")) {
    const NumericTable late = ReadNumericCsv(dir / "plant" / "late.csv");
    for (std::size_t r = 0; r < late.rows(); ++r) latencies.push_back(late.at(r, 1));
  }
  result.controlled = acc.Finish();
  result.controlled.stable = stable;
  result.controlled.stopped_at_s = stopped_at;
  if (!stable) result.controlled.stop_reason = "top-floor response exceeded the divergence limit";
  const transport::HeartbeatMsg& plant = heard.last["plant"];
  result.controlled.rejected_commands = static_cast<std::int64_t>(plant.rejected);
  const LoopFigures lat = Percentiles(latencies);

  report::WriteTimeseriesCsv(dir / "timeseries.csv", setup, recording);
  report::WritePsdCsv(dir / "psd.csv", setup, recording);
  if (o.figures) report::PlotSimulate(dir, "launch " + o.mode + ", " + scenario.file.filename().string());
  report::WriteSummaryJson(
      dir / "summary.json", setup, result, Seconds(t_start), scenario.Describe(),
      [&](JsonWriter& j) {
        j.String("mode", o.mode);
        j.Integer("domain", o.domain);
        j.Number("run_wall_time_s", run_wall_s);
        j.BeginArray("processes");
        for (const auto& ch : group.children()) {
          j.BeginObject().String("name", ch.name).Integer("pid", ch.pid);
          j.Number("peak_resident_mb", peak_rss_mb[ch.name]);
          j.Integer("loop_heap_allocations",
                    static_cast<long long>(heard.last[ch.name].loop_allocations));
          j.Integer("deadline_missed", static_cast<long long>(heard.last[ch.name].deadline_missed));
          j.Integer("rejected", static_cast<long long>(heard.last[ch.name].rejected));
          j.Integer("samples_in", static_cast<long long>(heard.last[ch.name].samples_in));
          j.Integer("samples_out", static_cast<long long>(heard.last[ch.name].samples_out));
          j.EndObject();
        }
        j.EndArray();
        j.BeginObject("loop");
        j.BeginObject("latency_us").Number("p50", lat.p50).Number("p99", lat.p99);
        j.Number("p999", lat.p999).Number("max", lat.max).EndObject();
        j.Integer("samples", static_cast<long long>(rec.rows()));
        j.Integer("late_commands", static_cast<long long>(plant.late));
        j.Integer("lost_commands", static_cast<long long>(plant.lost));
        j.Integer("deadline_missed", static_cast<long long>(plant.deadline_missed));
        j.Integer("rejected_commands", static_cast<long long>(plant.rejected));
        j.Integer("plant_overruns", static_cast<long long>(plant.overruns));
        j.Number("steps_per_s", static_cast<double>(rec.rows()) / run_wall_s);
        j.EndObject();
        fault_run.WriteJson(j, rec, recording.uncontrolled.top_accel_full_mps2,
                            recording.uncontrolled.top_disp_m, recording.every,
                            setup.actuator.force_limit_n);
      });

  // 5. The results table.
  std::printf("\n%-28s %14s %14s\n", "", "controlled", "uncontrolled");
  std::printf("%-28s %14.4g %14.4g\n", "peak top accel (m/s²)",
              result.controlled.peak_top_accel_mps2, result.uncontrolled.peak_top_accel_mps2);
  std::printf("%-28s %14.4g %14.4g\n", "rms top accel (m/s²)",
              result.controlled.rms_top_accel_mps2, result.uncontrolled.rms_top_accel_mps2);
  std::printf("%-28s %14.4g %14.4g\n", "peak top displacement (m)",
              result.controlled.peak_top_disp_m, result.uncontrolled.peak_top_disp_m);
  std::printf("%-28s %14.4g\n", "peak force (N)", result.controlled.peak_force_n);
  std::printf("%-28s %14.4f  (%s)\n", "normalised peak accel", result.normalized_peak_accel(),
              stable ? "stable" : "DIVERGED");
  std::printf("\nloop (%s, %zu samples in %.1f s = %.0f steps/s)\n", o.mode.c_str(), rec.rows(),
              run_wall_s, rec.rows() / run_wall_s);
  std::printf("  latency output k → command k: p50 %.0f µs  p99 %.0f µs  p99.9 %.0f µs  max %.0f µs\n",
              lat.p50, lat.p99, lat.p999, lat.max);
  std::printf("  late commands %llu  lost %llu  deadline missed %llu  rejected %llu  plant "
              "overruns %llu\n",
              static_cast<unsigned long long>(plant.late),
              static_cast<unsigned long long>(plant.lost),
              static_cast<unsigned long long>(plant.deadline_missed),
              static_cast<unsigned long long>(plant.rejected),
              static_cast<unsigned long long>(plant.overruns));
  fault_run.PrintTable();
  if (o.report) {
    LaunchReport& r = *o.report;
    r.completed = rec.rows() == static_cast<std::size_t>(setup.steps);
    r.stable = stable;
    r.normalized_peak_accel = result.normalized_peak_accel();
    r.samples = static_cast<long long>(rec.rows());
    r.late = static_cast<long long>(plant.late);
    r.lost = static_cast<long long>(plant.lost);
    r.rejected = static_cast<long long>(plant.rejected);
    r.force_limit_n = setup.actuator.force_limit_n;
    r.hold_s = scenario.safety.hold_s;
    r.faults = fault_run.outcomes();
    r.info_codes = fault_run.InfoCodes();
  }
  std::printf("wrote %s/{summary.json,timeseries.csv,psd.csv%s}, logs in %s/\n",
              dir.string().c_str(), o.figures ? ",timeseries.png,psd.png" : "",
              logs.string().c_str());
  return 0;
}

}  // namespace amdtdc::cli
