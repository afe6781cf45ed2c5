#include "plant_service.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/sim/command_ledger.hpp"

namespace amdtdc::plant {
namespace {

using transport::ServiceState;
constexpr int kSubsteps = 1000;            // a command switches the force at 1 µs resolution
constexpr std::uint64_t kWindRingSeconds = 30;
constexpr std::uint64_t kMaxWindBlock = 1000;
constexpr std::int64_t kLockstepTimeoutNs = 10'000'000'000;
constexpr double kLatencyBinUs = 10.0;
constexpr std::size_t kLatencyBins = 2000;

/// Nanoseconds as milliseconds, for a message (printed with {:.3g}: 0.5 ms stays 0.5).
double Ms(std::int64_t ns) { return static_cast<double>(ns) * 1e-6; }

}  // namespace

PlantService::PlantService(const service::ServiceOptions& options, const sim::SimSetup& setup,
                           const config::SafetyConfig& safety,
                           transport::Participant& participant, service::Counters& counters)
    : options_(options),
      setup_(setup),
      counters_(counters),
      plant_(setup.discrete, setup.actuator, setup.wind.columns()),
      state_(plant_.InitialState()),
      steps_(options.duration_s > 0
                 ? static_cast<std::uint64_t>(std::llround(options.duration_s / setup.dt_s))
                 : static_cast<std::uint64_t>(setup.steps)),
      period_ns_(std::llround(setup.dt_s * 1e9)),
      outputs_(participant.MakeWriter<transport::PlantOutputMsg>(transport::kPlantOutputTopic,
                                                                 service::LoopWriterProfile(options.pacing))),
      commands_(participant.MakeReader<transport::CommandMsg>(transport::kCommandTopic,
                                                              service::LoopReaderProfile(options.pacing))),
      wind_(participant.MakeReader<transport::WindBlockMsg>(transport::kWindTopic,
                                                            transport::profile::kWindReader)),
      directives_(participant.MakeReader<transport::DirectiveMsg>(
          transport::kDirectiveTopic, transport::profile::kDirectiveReader)),
      command_deadline_(period_ns_),
      safety_(safety),
      events_(participant, "plant", setup.dt_s),
      twin_(plant_.InitialState()),
      floor_accel_(Eigen::VectorXd::Zero(setup.building.dofs())),
      latency_histogram_(kLatencyBins, 0) {
  const auto columns = static_cast<std::uint64_t>(setup.wind.columns());
  wind_capacity_ =
      static_cast<std::uint64_t>(std::llround(kWindRingSeconds / setup.dt_s)) + kMaxWindBlock;
  wind_ring_.assign(wind_capacity_ * columns, 0.0);
  last_wind_.assign(columns, 0.0);
  block_.forces_n.reserve(kMaxWindBlock * columns);
  if (!options.out.empty()) {
    recorder_ = std::make_unique<Recorder>(options.out, setup.building.dofs());
  }
  // Without a force limit the guard still refuses non-finite commands; its limit is then so
  // large that it never acts.
  const double limit = std::isfinite(setup.actuator.force_limit_n) ? setup.actuator.force_limit_n
                                                                   : 1e15;
  guard_params_.force_limit_n = limit;
  guard_params_.degraded_fraction = safety.degraded_force_fraction;
  guard_params_.reject_factor = safety.reject_factor;
  guard_params_.gap_ns = std::llround(safety.command_timeout_s * 1e9);
  guard_params_.hold_ns = std::llround(safety.hold_s * 1e9);
  guard_params_.release_ns = std::llround(safety.release_s * 1e9);
  guard_params_.blend_ns = std::llround(safety.blend_s * 1e9);
  guard_params_.takeover_ns = std::llround(safety.takeover_s * 1e9);
  safety::Validate(guard_params_);
}

void PlantService::NoteMode(std::uint64_t k, std::string_view code, std::string_view detail) {
  const safety::Mode m = guard_->mode();
  counters_.mode.store(static_cast<std::uint8_t>(m), std::memory_order_relaxed);
  if (m == reported_mode_) return;
  spdlog::info("actuator {} → {} at sample {}: {}", safety::ModeName(reported_mode_),
               safety::ModeName(m), k, detail);
  events_.Transition(k, static_cast<double>(k) * setup_.dt_s,
                     static_cast<std::uint8_t>(reported_mode_), static_cast<std::uint8_t>(m),
                     code, detail);
  reported_mode_ = m;
}

void PlantService::TakeDirectives(std::uint64_t k, std::int64_t now_ns) {
  transport::DirectiveMsg d;
  while (directives_->Take(d)) {
    if (d.target != "*" && d.target != options_.name) continue;
    if (d.kind == transport::DirectiveKind::kStop) stop_directed_ = true;
    if (d.kind != transport::DirectiveKind::kActuatorMode) continue;
    guard_->Direct(static_cast<safety::Mode>(d.mode), now_ns);
    // A latched SAFE is carried in the heartbeat, for a supervisor that restarts.
    const bool safe = guard_->mode() == safety::Mode::kSafe;
    counters_.latched.store(safe && d.latched, std::memory_order_relaxed);
    counters_.SetDetail(safe ? d.reason : std::string());
    service::EventText text;
    text.Format("directed by the supervisor: {}", d.reason);
    NoteMode(k, "directive", text.view());
  }
}

safety::Verdict PlantService::Judge(const transport::CommandMsg& cmd, std::uint64_t k,
                                    std::int64_t t_rx) {
  const safety::Verdict v = guard_->OnCommand({cmd.k, cmd.force_n, cmd.source}, k, t_rx);
  if (guard_->RodeThrough()) {
    NoteMode(k, "ride_through",
             "valid commands came back during the release: blending back to them");
  }
  if (v.reject != safety::Reject::kNone) {
    counters_.rejected.fetch_add(1, std::memory_order_relaxed);
    if (const auto alarm = safety::AlarmOf(v.reject)) {
      events_.AlarmWith(k, *alarm, cmd.force_n, [&](service::EventText& t) {
        t.Format("command for sample {} rejected ({}) at sample {}", cmd.k,
                 safety::RejectName(v.reject), k);
      });
    }
  } else {
    period_valid_ = 1;
  }
  if (v.took_over) {
    const bool standby = cmd.source == 1;
    events_.Info(k, static_cast<double>(k) * setup_.dt_s,
                 standby ? "standby_takeover" : "primary_regained",
                 standby ? "the hot-standby controller's commands are applied"
                         : "the primary controller's commands are applied again",
                 static_cast<double>(cmd.source));
    spdlog::warn("sample {}: {} controller owns the actuator", k, standby ? "standby" : "primary");
  }
  if (v.applied) period_source_ = cmd.source;
  return v;
}

void PlantService::Watch(std::uint64_t k, std::int64_t now_ns, const sim::PlantOutput& out,
                         const double* wind, bool on_time) {
  // The first samples' misses are the start-up transient (first wake-ups, page faults). A
  // stream that has stopped altogether is the command timeout's business, not this alarm's.
  const bool stream_alive =
      guard_->last_valid_ns() >= 0 && now_ns - guard_->last_valid_ns() < 2 * period_ns_;
  if (!on_time && stream_alive && k >= kMissSpan * 2 && guard_->mode() != safety::Mode::kSafe) {
    missed_k_[missed_count_ % kMissWindow] = k;
    ++missed_count_;
    const std::uint64_t oldest = missed_k_[missed_count_ % kMissWindow];
    if (missed_count_ >= kMissWindow && k - oldest < kMissSpan) {
      events_.AlarmWith(k, safety::Alarm::kCommandMissing, static_cast<double>(kMissWindow),
                        [](service::EventText& t) {
                          t.Format("{} of the last {} samples had no command by the end of "
                                   "their period (delayed or lost)",
                                   kMissWindow, kMissSpan);
                        });
    }
  }
  const std::int64_t last = guard_->last_valid_ns();
  const double silent_ms = last < 0 ? -1.0 : static_cast<double>(now_ns - last) * 1e-6;
  // The tiers (docs/safety.md): a gap holds the force, the hold time trips to SAFE.
  if (guard_->GapBegan(now_ns)) {
    events_.AlarmWith(k, safety::Alarm::kCommandGap, silent_ms, [&](service::EventText& t) {
      t.Format("no valid command for {:.3g} ms: holding the last force for up to {:.3g} ms",
               Ms(guard_params_.gap_ns), Ms(guard_params_.hold_ns));
    });
  }
  if (guard_->Check(now_ns)) {
    service::EventText text;
    text.Format("no valid command for {:.3g} ms: releasing the force over {:.3g} ms",
                Ms(guard_params_.hold_ns), Ms(guard_params_.release_ns));
    NoteMode(k, "command_timeout", text.view());
  }
  if (guard_->mode() == safety::Mode::kSafe && guard_->tripped_at_ns() >= 0 &&
      (last < 0 || now_ns - last >= guard_params_.hold_ns)) {
    events_.AlarmWith(k, safety::Alarm::kCommandTimeout, silent_ms, [&](service::EventText& t) {
      t.Format("no valid command for {:.3g} ms: the actuator is SAFE (is amdtdc-controller "
               "running?)",
               Ms(guard_params_.hold_ns));
    });
  }
  // Commands the transport refused (CRC mismatch: corrupted on the way).
  if (const std::uint64_t r = commands_->rejected(); r != reader_rejected_seen_) {
    counters_.rejected.fetch_add(r - reader_rejected_seen_, std::memory_order_relaxed);
    reader_rejected_seen_ = r;
    events_.Alarm(k, safety::Alarm::kCommandCorrupt, static_cast<double>(r),
                  "a command failed its CRC check and was discarded");
  }
  guard_->EndPeriod();
  if (const std::uint64_t sat = guard_->saturated_periods(); sat != saturated_seen_) {
    saturated_seen_ = sat;
    ++saturated_run_;
    const double saturated_s = static_cast<double>(saturated_run_) * setup_.dt_s;
    if (saturated_s >= safety_.saturation_alarm_s) {
      events_.AlarmWith(k, safety::Alarm::kForceSaturated, saturated_s,
                        [&](service::EventText& t) {
                          t.Format("the force has been at its limit for {:.3g} s", saturated_s);
                        });
    }
  } else {
    saturated_run_ = 0;
  }
  // Divergence: the closed loop beyond the uncontrolled twin's envelope (with a floor for
  // the first seconds, when both are nearly still), for 0.1 s in a row while the loop is
  // closed and settled. Not while SAFE or just after a change of mode: releasing or taking up
  // a force of kilonewtons moves the acceleration by force / floor mass at once, which is no
  // divergence.
  plant_.Step(twin_, 0.0, wind, nullptr);
  twin_envelope_mps2_ = std::max(twin_envelope_mps2_, std::abs(plant_.Output(twin_).accel_mps2));
  const double bound = safety_.divergence_factor * std::max(twin_envelope_mps2_, 0.05);
  const bool closed = guard_->mode() == safety::Mode::kActive ||
                      guard_->mode() == safety::Mode::kDegraded;
  if (!closed) settled_from_k_ = k + static_cast<std::uint64_t>(std::llround(1.0 / setup_.dt_s));
  diverging_run_ = closed && k >= settled_from_k_ && std::abs(out.accel_mps2) > bound
                       ? diverging_run_ + 1
                       : 0;
  if (static_cast<double>(diverging_run_) * setup_.dt_s >= 0.1) {
    events_.AlarmWith(k, safety::Alarm::kDivergence, out.accel_mps2, [&](service::EventText& t) {
      t.Format("top-floor acceleration beyond {:.3g} × the uncontrolled envelope",
               safety_.divergence_factor);
    });
  }
  if (wind_missing_ != wind_missing_seen_) {
    wind_missing_seen_ = wind_missing_;
    events_.Alarm(k, safety::Alarm::kWindMissing, static_cast<double>(wind_missing_),
                  "no wind load for this sample: holding the last one (is amdtdc-wind running?)");
  }
}

std::string PlantService::Unmatched() const {
  std::string missing;
  if (outputs_->MatchedReaders() < 1) missing += "a reader of plant outputs (sensor); ";
  if (commands_->MatchedWriters() < 1) missing += "a writer of commands (controller); ";
  if (wind_->MatchedWriters() < 1) missing += "a writer of wind (wind); ";
  return missing;
}

bool PlantService::WaitForWind(std::uint64_t k, bool block) {
  const auto columns = static_cast<std::size_t>(setup_.wind.columns());
  const std::int64_t give_up = rt::MonotonicNs() + kLockstepTimeoutNs;
  while (k >= wind_until_k_ || (!block && wind_until_k_ + kMaxWindBlock <= k + wind_capacity_)) {
    if (!wind_->Take(block_)) {
      if (!block) return k < wind_until_k_;
      if (service::StopRequested()) return false;
      if (rt::MonotonicNs() > give_up) {
        throw std::runtime_error("no wind load for step " + std::to_string(k) +
                                 " after 10 s: is amdtdc-wind running on this domain?");
      }
      wind_->Wait(std::chrono::milliseconds(50));
      continue;
    }
    const bool shape_ok = block_.columns == columns && block_.count > 0 &&
                          block_.count <= kMaxWindBlock &&
                          block_.forces_n.size() == block_.count * columns &&
                          std::abs(block_.dt_s - setup_.dt_s) <= 1e-9 * setup_.dt_s &&
                          block_.first_k >= wind_until_k_;
    const bool finite = std::all_of(block_.forces_n.begin(), block_.forces_n.end(),
                                    [](double f) { return std::isfinite(f); });
    if (!shape_ok || !finite) {
      counters_.rejected.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    // A gap (a lost block) is filled by holding the last row, and counted.
    for (; wind_until_k_ < block_.first_k; ++wind_until_k_, ++wind_missing_) {
      std::copy(last_wind_.begin(), last_wind_.end(),
                wind_ring_.begin() + (wind_until_k_ % wind_capacity_) * columns);
    }
    for (std::uint32_t i = 0; i < block_.count; ++i, ++wind_until_k_) {
      std::copy_n(block_.forces_n.begin() + i * columns, columns,
                  wind_ring_.begin() + (wind_until_k_ % wind_capacity_) * columns);
    }
    std::copy_n(block_.forces_n.end() - static_cast<std::ptrdiff_t>(columns), columns,
                last_wind_.begin());
  }
  return true;
}

const double* PlantService::WindRow(std::uint64_t k) {
  if (k < wind_until_k_) {
    return wind_ring_.data() + (k % wind_capacity_) * static_cast<std::size_t>(setup_.wind.columns());
  }
  ++wind_missing_;
  return last_wind_.data();
}

void PlantService::Publish(std::uint64_t k, std::int64_t t_publish_ns) {
  const sim::PlantOutput o = plant_.Output(state_);
  transport::PlantOutputMsg m;
  m.k = k;
  m.t_publish_ns = t_publish_ns;
  m.disp_m = o.disp_m;
  m.vel_mps = o.vel_mps;
  m.accel_mps2 = o.accel_mps2;
  m.applied_force_n = o.applied_force_n;
  m.actuator_mode = static_cast<std::uint8_t>(guard_->mode());
  outputs_->Write(m);
  counters_.samples_out.fetch_add(1, std::memory_order_relaxed);
}

void PlantService::Record(std::uint64_t k, const sim::PlantOutput& out, double command_force,
                          double latency_us, double wind_top, bool floors_due,
                          const transport::CommandMsg* cmd) {
  if (latency_us >= 0) AddLatency(latency_us);
  counters_.k.store(k, std::memory_order_relaxed);
  counters_.top_accel_mps2.store(out.accel_mps2, std::memory_order_relaxed);
  counters_.force_n.store(command_force, std::memory_order_relaxed);
  if (!recorder_) return;
  const double t_s = static_cast<double>(k) * setup_.dt_s;
  SampleRow row{k, t_s, out.accel_mps2, out.disp_m, out.vel_mps, out.applied_force_n,
                command_force, latency_us, wind_top};
  row.actuator_mode = static_cast<int>(guard_->mode());
  row.command_valid = period_valid_;
  row.command_source = period_source_;
  if (cmd && cmd->k == k) {  // the hops of command k, from the times it carries
    row.sensor_us = static_cast<double>(cmd->t_sensor_ns - cmd->t_plant_ns) * 1e-3;
    row.controller_us = static_cast<double>(cmd->t_publish_ns - cmd->t_plant_ns) * 1e-3;
  }
  recorder_->Add(row);
  if (floors_due) {
    recorder_->AddFloors(k, t_s, state_.z.data(), floor_accel_.data());
  }
}

void PlantService::AddLatency(double latency_us) {
  const auto bin = std::min<std::size_t>(static_cast<std::size_t>(latency_us / kLatencyBinUs),
                                         kLatencyBins - 1);
  ++latency_histogram_[bin];
  ++latency_count_;
  latency_max_us_ = std::max(latency_max_us_, latency_us);
}

void PlantService::UpdateLatencyStats() {
  if (latency_count_ == 0) return;
  auto percentile = [&](double q) {
    const auto want = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(latency_count_)));
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < kLatencyBins; ++b) {
      seen += latency_histogram_[b];
      if (seen >= want) return (static_cast<double>(b) + 0.5) * kLatencyBinUs;
    }
    return latency_max_us_;
  };
  counters_.latency_p50_us.store(percentile(0.5), std::memory_order_relaxed);
  counters_.latency_p99_us.store(percentile(0.99), std::memory_order_relaxed);
  counters_.latency_max_us.store(latency_max_us_, std::memory_order_relaxed);
}

void PlantService::RunLockstep() {
  transport::CommandMsg cmd;
  service::AllocationMeter meter(counters_);
  const int every = setup_.output_every;
  for (std::uint64_t k = 0; k < steps_ && !service::StopRequested() && !stop_directed_; ++k) {
    // Lockstep time is sample time: the guard's clock advances one period per step.
    const std::int64_t now = static_cast<std::int64_t>(k) * period_ns_;
    TakeDirectives(k, now);
    period_valid_ = 0;
    period_source_ = -1;
    if (!WaitForWind(k, true)) return;
    const sim::PlantOutput out = plant_.Output(state_);
    const std::int64_t t_pub = rt::MonotonicNs();
    Publish(k, t_pub);
    bool got = false;
    const std::int64_t give_up = t_pub + kLockstepTimeoutNs;
    while (!got) {
      while (commands_->Take(cmd)) {
        counters_.samples_in.fetch_add(1, std::memory_order_relaxed);
        command_deadline_.OnSample(rt::MonotonicNs());
        if (cmd.k == k) {
          got = true;
          break;
        }
        counters_.rejected.fetch_add(1, std::memory_order_relaxed);  // stale or from the future
      }
      if (got) break;
      if (service::StopRequested()) return;
      if (rt::MonotonicNs() > give_up) {
        throw std::runtime_error("no command for sample " + std::to_string(k) +
                                 " after 10 s: is amdtdc-controller running on this domain?");
      }
      commands_->Wait(std::chrono::milliseconds(50));
    }
    const double latency_us = static_cast<double>(rt::MonotonicNs() - t_pub) * 1e-3;
    Judge(cmd, k, now);
    const double force = guard_->Force(now);
    const double* wind = WindRow(k);
    const bool floors_due = k % static_cast<std::uint64_t>(every) == 0;
    Watch(k, now, out, wind, true);
    Record(k, out, force, latency_us, wind[setup_.wind.columns() - 1], floors_due, &cmd);
    // Floors of sample k+1 need the accelerations at the end of this period.
    const bool next_floors = (k + 1) % static_cast<std::uint64_t>(every) == 0;
    plant_.Step(state_, force, wind, next_floors ? &floor_accel_ : nullptr);
    if (meter.Tick()) {
      counters_.deadline_missed.store(command_deadline_.closed(), std::memory_order_relaxed);
      UpdateLatencyStats();
    }
  }
}

void PlantService::RunRealtime() {
  const std::vector<sim::Plant::PartialStep> parts =
      plant_.MakePartialSteps(setup_.building, kSubsteps);
  // Buffer the first 200 ms of wind before the clock starts.
  WaitForWind(std::min<std::uint64_t>(steps_ - 1, 200), true);
  transport::CommandMsg cmd;
  sim::CommandLedger ledger(1024);
  std::uint64_t lost_seen = 0;
  service::AllocationMeter meter(counters_);
  double force = 0.0;
  const int every = setup_.output_every;
  std::int64_t t0 = rt::MonotonicNs() + 2'000'000;
  // The watchdog starts with the clock (not while the wind was buffered).
  guard_ = std::make_unique<safety::ActuatorGuard>(guard_params_, guard_->mode(), t0);
  guard_clock_ = t0;
  for (std::uint64_t k = 0; k < steps_ && !service::StopRequested() && !stop_directed_; ++k) {
    std::int64_t tick = t0 + static_cast<std::int64_t>(k) * period_ns_;
    rt::SleepUntilNs(tick);
    // Woken more than half a period late, the host stalled this process: slip the schedule
    // instead of cramming the missed periods, which would hold the force over them without
    // giving the controller a chance — a building never pauses, only its simulator does.
    if (const std::int64_t behind = rt::MonotonicNs() - tick; behind > period_ns_ / 2) {
      t0 += behind;
      tick += behind;
      counters_.overruns.fetch_add(1, std::memory_order_relaxed);
    }
    const std::int64_t next_tick = tick + period_ns_;
    TakeDirectives(k, GuardTime(tick));
    period_valid_ = 0;
    period_source_ = -1;
    force = guard_->Force(GuardTime(tick));
    WaitForWind(k, false);
    const sim::PlantOutput out = plant_.Output(state_);
    const std::int64_t t_pub = rt::MonotonicNs();
    // A sample still unanswered 1024 periods later is lost.
    ledger.Publish(k, t_pub);
    if (ledger.lost() != lost_seen) {
      counters_.lost.fetch_add(ledger.lost() - lost_seen, std::memory_order_relaxed);
      lost_seen = ledger.lost();
    }
    Publish(k, t_pub);
    const double* wind = WindRow(k);
    int pos = 0;
    double latency_us = -1.0;
    transport::CommandMsg on_time;
    // Until the period ends, and one more look after it: a command that arrived while this
    // process was stalled by the host counts before the watchdog judges the silence.
    for (bool last = false; !last;) {
      const std::int64_t now = rt::MonotonicNs();
      last = now >= next_tick;
      if (!commands_->Wait(std::chrono::nanoseconds(last ? 0 : next_tick - now))) continue;
      while (commands_->Take(cmd)) {
        const std::int64_t t_rx = GuardTime(rt::MonotonicNs());
        counters_.samples_in.fetch_add(1, std::memory_order_relaxed);
        command_deadline_.OnSample(t_rx);
        const safety::Verdict v = Judge(cmd, k, t_rx);
        const safety::Mode mode = guard_->mode();
        const sim::CommandLedger::Result arrival = ledger.OnCommand(
            cmd.k, k, v.reject == safety::Reject::kNone, v.applied,
            mode == safety::Mode::kActive || mode == safety::Mode::kDegraded, t_rx);
        // Only an applied command switches the force (not a rejected one, nor one held by the
        // guard: SAFE, STANDBY, or a standby's while the primary owns).
        if (arrival.arrival != sim::CommandLedger::Arrival::kOnTime &&
            arrival.arrival != sim::CommandLedger::Arrival::kLate) {
          continue;
        }
        const auto idx = static_cast<int>(std::clamp<std::int64_t>(
            (t_rx - tick) * kSubsteps / period_ns_, pos, kSubsteps));
        plant_.AdvancePartial(state_, parts[static_cast<std::size_t>(idx - pos)], force, wind);
        pos = idx;
        force = guard_->Force(t_rx);
        if (arrival.arrival == sim::CommandLedger::Arrival::kOnTime) {
          latency_us = arrival.latency_us;
          on_time = cmd;
        } else {
          counters_.late.fetch_add(1, std::memory_order_relaxed);
          AddLatency(arrival.latency_us);
          if (recorder_) recorder_->AddLate(cmd.k, arrival.latency_us);
        }
      }
    }
    plant_.AdvancePartial(state_, parts[static_cast<std::size_t>(kSubsteps - pos)], force, wind);
    Watch(k, GuardTime(rt::MonotonicNs()), out, wind, latency_us >= 0);
    const bool next_floors = (k + 1) % static_cast<std::uint64_t>(every) == 0;
    Record(k, out, force, latency_us, wind[setup_.wind.columns() - 1],
           k % static_cast<std::uint64_t>(every) == 0, latency_us >= 0 ? &on_time : nullptr);
    plant_.CompleteSample(state_, force, wind, next_floors ? &floor_accel_ : nullptr);
    if (meter.Tick()) {
      counters_.deadline_missed.store(command_deadline_.Total(rt::MonotonicNs()),
                                      std::memory_order_relaxed);
      UpdateLatencyStats();
    }
  }
  // Commands of the last samples that never came are lost too.
  ledger.Finish(std::min<std::uint64_t>(steps_, counters_.k.load() + 1));
  counters_.lost.fetch_add(ledger.lost() - lost_seen, std::memory_order_relaxed);
}

int PlantService::Run() {
  counters_.state.store(ServiceState::kStarting);
  if (!service::WaitForStart(*directives_, options_.name, counters_, [this] { return Unmatched(); })) {
    return 0;
  }
  counters_.state.store(ServiceState::kRunning);
  // The guard's clock: sample time in lockstep, the monotonic clock in realtime.
  const std::int64_t t_start =
      options_.pacing == service::Pacing::kLockstep ? 0 : rt::MonotonicNs();
  guard_ = std::make_unique<safety::ActuatorGuard>(
      guard_params_, options_.armed ? safety::Mode::kActive : safety::Mode::kStandby, t_start);
  reported_mode_ = guard_->mode();
  counters_.mode.store(static_cast<std::uint8_t>(reported_mode_));
  spdlog::info("actuator starts {} (force limit {} N)", safety::ModeName(reported_mode_),
               guard_params_.force_limit_n);
  spdlog::info("running {} steps ({} s) in {} pacing", steps_, steps_ * setup_.dt_s,
               options_.pacing == service::Pacing::kLockstep ? "lockstep" : "realtime");
  if (options_.pacing == service::Pacing::kLockstep) {
    RunLockstep();
  } else {
    RunRealtime();
  }
  UpdateLatencyStats();
  events_.Info(counters_.k.load(), static_cast<double>(counters_.k.load()) * setup_.dt_s,
               "loop_finished", "the plant ran its last step");
  counters_.deadline_missed.store(command_deadline_.closed(), std::memory_order_relaxed);
  counters_.rejected.fetch_add(static_cast<std::uint64_t>(state_.rejected_commands));
  if (guard_->standby_ignored() > 0) {
    spdlog::info("{} commands of the hot standby were not needed", guard_->standby_ignored());
  }
  if (recorder_ && !recorder_->Close()) {
    throw std::runtime_error(options_.out + ": writing the plant record failed (disk full?)");
  }
  if (wind_missing_ > 0) {
    spdlog::warn("{} steps had no wind sample and held the last one", wind_missing_);
  }
  if (recorder_ && recorder_->dropped() > 0) {
    spdlog::warn("{} record rows were dropped (the disk was too slow)", recorder_->dropped());
  }
  spdlog::info("done: {} steps, {} late, {} lost, {} rejected commands", counters_.k.load() + 1,
               counters_.late.load(), counters_.lost.load(), counters_.rejected.load());
  counters_.state.store(ServiceState::kFinished);
  while (!stop_directed_ && !service::StopRequested() &&
         !service::StopDirected(*directives_, options_.name)) {
    directives_->Wait(std::chrono::milliseconds(50));
  }
  return 0;
}

}  // namespace amdtdc::plant
