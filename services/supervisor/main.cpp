// amdtdc-supervisor: the system's mode (STANDBY, ACTIVE, DEGRADED, SAFE; docs/safety.md). It
// watches every service's heartbeat, the plant's output stream and the alarms every service
// raises, directs the actuator accordingly, takes operators' requests (`amdtdc ctl`), and
// publishes its status (TRANSIENT_LOCAL: dashboards joining late get the latest). A restarted
// supervisor takes up the mode the actuator is in, without tripping the loop.
#include <spdlog/spdlog.h>

#include <map>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"
#include "amdtdc/safety/supervisor_machine.hpp"

namespace {

using namespace amdtdc;
using safety::Mode;
const char* const kServices[] = {"wind", "plant", "sensor", "controller"};
const char* const kOptional[] = {"controller-standby", "recorder"};

struct Tracked {
  transport::HeartbeatMsg last;
  std::int64_t received_ns = -1;
};

class Supervisor {
 public:
  Supervisor(const service::ServiceOptions& o, const config::Scenario& s)
      : o_(o),
        dt_s_(s.sim.dt_s),
        safety_(s.safety),
        participant_(service::ParticipantFor(o, "amdtdc-supervisor")),
        heartbeats_(participant_.MakeReader<transport::HeartbeatMsg>(
            transport::kHeartbeatTopic, transport::profile::kStatusReader)),
        outputs_(participant_.MakeReader<transport::PlantOutputMsg>(
            transport::kPlantOutputTopic, transport::profile::kMonitorReader)),
        events_in_(participant_.MakeReader<transport::EventMsg>(transport::kEventTopic,
                                                                transport::profile::kEventReader)),
        directives_(participant_.MakeReader<transport::DirectiveMsg>(
            transport::kDirectiveTopic, transport::profile::kDirectiveReader)),
        status_writer_(participant_.MakeWriter<transport::StatusMsg>(
            transport::kStatusTopic, transport::profile::kStatusWriter)),
        actuator_writer_(participant_.MakeWriter<transport::DirectiveMsg>(
            transport::kActuatorTopic, transport::profile::kDirectiveWriter)),
        heartbeat_(participant_, o.name, counters_),
        events_(participant_, o.name, s.sim.dt_s),
        started_ns_(rt::MonotonicNs()),
        machine_(std::llround(s.safety.readmit_s * 1e9), Mode::kStandby, "starting", false,
                 started_ns_, std::llround(s.safety.release_s * 1e9)) {
    for (const char* name : kServices) tracked_[name];
  }

  int Run() {
    counters_.state.store(transport::ServiceState::kRunning);
    Recover();
    std::int64_t next_status = 0, next_tick = 0;
    std::int64_t last_iteration = rt::MonotonicNs();
    while (!service::StopRequested()) {
      outputs_->Wait(std::chrono::milliseconds(5));
      const std::int64_t now = rt::MonotonicNs();
      counters_.Alive(now);
      ForgiveOwnStall(now - last_iteration, now);
      last_iteration = now;
      TakeOutputs(now);
      TakeHeartbeats(now);
      if (TakeDirectives(now)) break;
      TakeEvents(now);
      if (now >= next_tick && !finished_) {
        next_tick = now + 10'000'000;
        Apply(machine_.Tick(HealthNow(now), now), now);
      }
      if (now >= next_status) {
        next_status = now + 100'000'000;  // 10 Hz, and at once on every transition
        PublishStatus(now);
      }
    }
    return 0;
  }

 private:
  /// This process was stalled by its host (or stopped) for `gap`: nothing reached it, its
  /// transport threads included, so the silence of the others during that time is its own,
  /// not theirs. Their last arrivals move forward by the stall; they are judged again on
  /// what arrives from now on (docs/safety.md, supervisor stall rows).
  void ForgiveOwnStall(std::int64_t gap, std::int64_t now) {
    constexpr std::int64_t kSelfStallNs = 20'000'000;  // the loop wakes every 5 ms
    if (gap < kSelfStallNs) return;
    for (auto& [name, t] : tracked_) {
      if (t.received_ns >= 0) t.received_ns = std::min(now, t.received_ns + gap);
    }
    if (have_output_) last_output_ns_ = std::min(now, last_output_ns_ + gap);
    spdlog::warn("this supervisor was stalled for {:.1f} ms: the others' silence meanwhile is "
                 "not held against them",
                 static_cast<double>(gap) * 1e-6);
  }

  /// A supervisor that starts while the loop runs (a restart) takes the actuator's mode.
  void Recover() {
    // Long enough for discovery of a loaded host: the plant's heartbeat (TRANSIENT_LOCAL) and
    // its outputs (up to 3 s).
    const std::int64_t until = started_ns_ + 3'000'000'000;
    while (rt::MonotonicNs() < until && !service::StopRequested()) {
      heartbeats_->Wait(std::chrono::milliseconds(20));
      const std::int64_t now = rt::MonotonicNs();
      counters_.Alive(now);
      TakeHeartbeats(now);
      TakeOutputs(now);
      if (tracked_["plant"].received_ns >= 0 &&
          (have_output_ || tracked_["plant"].last.state != transport::ServiceState::kRunning)) {
        break;
      }
    }
    const Tracked& plant = tracked_["plant"];
    if (plant.received_ns < 0 || plant.last.state != transport::ServiceState::kRunning) {
      spdlog::info("no loop running yet ({}, {}): STANDBY",
                   plant.received_ns < 0 ? "no plant heartbeat" : "plant not running",
                   have_output_ ? "plant outputs seen" : "no plant output");
      return;
    }
    const Mode m = have_output_ ? actuator_ : static_cast<Mode>(plant.last.mode);
    const bool latched = plant.last.latched;
    machine_ = safety::SupervisorMachine(std::llround(safety_.readmit_s * 1e9), m,
                                             "taken up from the actuator after a supervisor start",
                                             latched, rt::MonotonicNs(), ReleaseNs());
    spdlog::warn("the loop is already running: taking up the actuator's mode {}{}",
                 safety::ModeName(m), latched ? " (latched)" : "");
    // Tell the record (launcher, recorder) once one of them has matched this new writer, as
    // well as this supervisor's own event reader (up to 0.5 s).
    for (int i = 0; i < 50 && events_.MatchedReaders() < 2; ++i) {
      rt::SleepUntilNs(rt::MonotonicNs() + 10'000'000);
    }
    events_.Info(last_k_, EstimatedTime(rt::MonotonicNs()), "supervisor_recovered",
                 std::string("took up the actuator's mode ") + safety::ModeName(m), 0.0,
                 static_cast<std::uint8_t>(m));
  }

  void TakeOutputs(std::int64_t now) {
    transport::PlantOutputMsg m;
    while (outputs_->Take(m)) {
      have_output_ = true;
      last_k_ = m.k;
      last_output_ns_ = now;
      actuator_ = static_cast<Mode>(m.actuator_mode);
    }
  }

  void TakeHeartbeats(std::int64_t now) {
    transport::HeartbeatMsg hb;
    while (heartbeats_->Take(hb)) {
      counters_.samples_in.fetch_add(1, std::memory_order_relaxed);
      if (hb.service == o_.name) continue;
      const bool known = tracked_.count(hb.service) != 0 ||
                         std::find(std::begin(kOptional), std::end(kOptional), hb.service) !=
                             std::end(kOptional);
      if (!known) {
        counters_.rejected.fetch_add(1, std::memory_order_relaxed);  // not a service of ours
        continue;
      }
      Tracked& t = tracked_[hb.service];
      t.last = hb;
      t.received_ns = now;
    }
  }

  /// Operators' requests (and STOP). Only requests made after this supervisor started count:
  /// the directive topic keeps the last few for late joiners. Returns true on STOP.
  bool TakeDirectives(std::int64_t now) {
    transport::DirectiveMsg d;
    while (directives_->Take(d)) {
      if (d.target != "*" && d.target != o_.name) continue;
      if (d.kind == transport::DirectiveKind::kStop) return true;
      if (d.t_ns < started_ns_) continue;
      const char* request = d.kind == transport::DirectiveKind::kArm      ? "arm"
                            : d.kind == transport::DirectiveKind::kSafe   ? "safe"
                            : d.kind == transport::DirectiveKind::kResume ? "resume"
                                                                          : nullptr;
      if (request == nullptr) continue;
      spdlog::info("operator request: {} ({})", request, d.reason);
      Apply(machine_.OnOperator(request, now), now);
    }
    return false;
  }

  void TakeEvents(std::int64_t now) {
    transport::EventMsg e;
    while (events_in_->Take(e)) {
      if (e.source == "plant" && e.code == "loop_finished") {
        Finish(now);
        continue;
      }
      if (finished_ || e.source == o_.name || e.kind != transport::EventKind::kAlarm) continue;
      if (!safety::ParseAlarm(e.code)) {
        // Not in the alarm table (a mistyped code, another vendor's tool): counted and
        // reported, never acted on as if it were harmless.
        counters_.rejected.fetch_add(1, std::memory_order_relaxed);
        spdlog::warn("alarm '{}' from {} is not a known alarm code: ignored (see docs/safety.md)",
                     e.code, e.source);
        continue;
      }
      Apply(machine_.OnAlarm(e.code, e.source + ": " + e.detail, now), now);
    }
  }

  /// The loop is over: back to STANDBY, and the silence that follows is no alarm.
  void Finish(std::int64_t now) {
    if (finished_) return;
    finished_ = true;
    const Mode from = machine_.mode();
    machine_ = safety::SupervisorMachine(std::llround(safety_.readmit_s * 1e9), Mode::kStandby,
                                             "the loop finished", false, now, ReleaseNs());
    if (from != Mode::kStandby) {
      Apply(safety::Decision{from, Mode::kStandby, "loop_finished",
                                 "the plant ran its last step", false, false},
            now);
    }
  }

  safety::Health HealthNow(std::int64_t now) {
    safety::Health h;
    const Tracked& plant = tracked_["plant"];
    h.plant_running = have_output_ && plant.last.state != transport::ServiceState::kFinished;
    // Lockstep runs on sample time, not the wall clock: its pauses are not silence.
    h.plant_stream_ok = o_.pacing == service::Pacing::kLockstep ||
                        now - last_output_ns_ < std::llround(safety_.stream_timeout_s * 1e9);
    h.actuator = actuator_;
    const std::int64_t timeout = std::llround(safety_.heartbeat_timeout_s * 1e9);
    for (const auto& [name, t] : tracked_) {
      const bool alive = t.received_ns >= 0 && now - t.received_ns < timeout;
      if (!alive && t.received_ns >= 0 && name != "recorder" && name != "controller-standby") {
        h.lost.push_back(name);
      }
      if (alive && (name == "controller" || name == "controller-standby")) {
        h.any_controller_alive = true;
      }
    }
    return h;
  }

  std::int64_t ReleaseNs() const { return std::llround(safety_.release_s * 1e9); }

  double EstimatedTime(std::int64_t now) const {
    if (!have_output_) return 0.0;
    return (static_cast<double>(last_k_) +
            static_cast<double>(now - last_output_ns_) / (dt_s_ * 1e9)) *
           dt_s_;
  }

  void Apply(const std::optional<safety::Decision>& d, std::int64_t now) {
    if (!d) return;
    if (d->from == d->to) {
      spdlog::warn("{}", d->reason);
      events_.Info(last_k_, EstimatedTime(now), "request_refused", d->reason);
      return;
    }
    const double t_s = EstimatedTime(now);
    spdlog::warn("{} → {} at t = {:.3f} s ({}): {}", safety::ModeName(d->from),
                 safety::ModeName(d->to), t_s, d->code, d->reason);
    events_.Transition(last_k_, t_s, static_cast<std::uint8_t>(d->from),
                       static_cast<std::uint8_t>(d->to), d->code, d->reason);
    since_s_ = t_s;
    counters_.mode.store(static_cast<std::uint8_t>(d->to), std::memory_order_relaxed);
    // Lockstep is a study pacing that must equal the offline simulation: the supervisor
    // reports there, it never directs the actuator.
    if (d->direct && o_.pacing == service::Pacing::kRealtime) {
      transport::DirectiveMsg m;
      m.seq = ++directive_seq_;
      m.t_ns = now;
      m.kind = transport::DirectiveKind::kActuatorMode;
      m.target = "plant";
      m.mode = static_cast<std::uint8_t>(d->to);
      m.latched = d->latched && d->to == Mode::kSafe;
      m.reason = d->code + ": " +
                 d->reason;
      actuator_writer_->Write(m);
    }
    PublishStatus(now);
  }

  void PublishStatus(std::int64_t now) {
    transport::StatusMsg& status = status_;
    status.t_ns = now;
    ++status.seq;
    status.mode = static_cast<std::uint8_t>(machine_.mode());
    status.mode_reason = machine_.reason();
    status.mode_since_s = since_s_;
    status.alarms = machine_.ActiveAlarms(now);
    status.services.clear();
    const std::int64_t timeout = std::llround(safety_.heartbeat_timeout_s * 1e9);
    for (const auto& [name, t] : tracked_) {
      transport::ServiceHealthMsg h;
      h.service = name;
      h.pid = t.last.pid;
      h.state = t.last.state;
      h.alive = t.received_ns >= 0 && now - t.received_ns < timeout;
      h.heartbeat_age_s = t.received_ns >= 0 ? static_cast<double>(now - t.received_ns) * 1e-9 : -1.0;
      h.k = t.last.k;
      h.rejected = t.last.rejected;
      h.deadline_missed = t.last.deadline_missed;
      status.services.push_back(h);
    }
    const transport::HeartbeatMsg& plant = tracked_["plant"].last;
    status.k = have_output_ ? last_k_ : plant.k;
    status.t_s = static_cast<double>(status.k) * dt_s_;
    status.top_accel_mps2 = plant.top_accel_mps2;
    status.force_n = plant.force_n;
    status.late_commands = plant.late;
    status.lost_commands = plant.lost;
    status.deadline_missed = plant.deadline_missed;
    status.latency_p50_us = plant.latency_p50_us;
    status.latency_p99_us = plant.latency_p99_us;
    status.latency_max_us = plant.latency_max_us;
    status_writer_->Write(status);
    counters_.samples_out.fetch_add(1, std::memory_order_relaxed);
  }

  const service::ServiceOptions& o_;
  double dt_s_;
  config::SafetyConfig safety_;
  transport::Participant participant_;
  std::unique_ptr<transport::Reader<transport::HeartbeatMsg>> heartbeats_;
  std::unique_ptr<transport::Reader<transport::PlantOutputMsg>> outputs_;
  std::unique_ptr<transport::Reader<transport::EventMsg>> events_in_;
  std::unique_ptr<transport::Reader<transport::DirectiveMsg>> directives_;
  std::unique_ptr<transport::Writer<transport::StatusMsg>> status_writer_;
  std::unique_ptr<transport::Writer<transport::DirectiveMsg>> actuator_writer_;
  service::Counters counters_;
  service::HeartbeatPublisher heartbeat_;
  service::EventPublisher events_;
  std::int64_t started_ns_;
  safety::SupervisorMachine machine_;
  std::map<std::string, Tracked> tracked_;
  bool have_output_ = false;
  std::uint64_t last_k_ = 0;
  std::int64_t last_output_ns_ = 0;
  Mode actuator_ = Mode::kStandby;
  double since_s_ = 0.0;
  bool finished_ = false;
  std::uint64_t directive_seq_ = 0;
  transport::StatusMsg status_;
};

}  // namespace

int main(int argc, char** argv) {
  service::ServiceOptions o;
  o.name = "supervisor";
  if (int rc = service::ParseOptions(argc, argv, o); rc >= 0) return rc;
  return service::RunService(o, [&] {
    const config::Scenario scenario = service::LoadScenario(o);
    spdlog::info("scenario {}:\n{}", scenario.file.string(), scenario.Describe());
    Supervisor supervisor(o, scenario);
    return supervisor.Run();
  });
}
