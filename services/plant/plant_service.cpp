#include "plant_service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "amdtdc/common/realtime.hpp"

namespace amdtdc::plant {
namespace {

using transport::ServiceState;
constexpr int kSubsteps = 1000;            // a command switches the force at 1 µs resolution
constexpr std::uint64_t kWindRingSeconds = 30;
constexpr std::uint64_t kMaxWindBlock = 1000;
constexpr std::int64_t kLockstepTimeoutNs = 10'000'000'000;
constexpr double kLatencyBinUs = 10.0;
constexpr std::size_t kLatencyBins = 2000;

}  // namespace

PlantService::PlantService(const service::ServiceOptions& options, const sim::SimSetup& setup,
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
  for (std::uint64_t k = 0; k < steps_ && !service::StopRequested(); ++k) {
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
    const double* wind = WindRow(k);
    const bool floors_due = k % static_cast<std::uint64_t>(every) == 0;
    Record(k, out, std::isfinite(cmd.force_n) ? cmd.force_n : 0.0, latency_us,
           wind[setup_.wind.columns() - 1], floors_due, &cmd);
    // Floors of sample k+1 need the accelerations at the end of this period.
    const bool next_floors = (k + 1) % static_cast<std::uint64_t>(every) == 0;
    plant_.Step(state_, cmd.force_n, wind, next_floors ? &floor_accel_ : nullptr);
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
  std::vector<std::int64_t> published_ns(1024, 0);  // t_publish of recent samples
  std::vector<std::uint8_t> answered(1024, 1);
  service::AllocationMeter meter(counters_);
  std::uint64_t last_applied_k = 0;
  bool any_applied = false;
  double force = 0.0;
  const int every = setup_.output_every;
  std::int64_t t0 = rt::MonotonicNs() + 2'000'000;
  for (std::uint64_t k = 0; k < steps_ && !service::StopRequested(); ++k) {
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
    WaitForWind(k, false);
    const sim::PlantOutput out = plant_.Output(state_);
    // A sample still unanswered 1024 periods later is lost.
    const std::size_t slot = k % answered.size();
    if (k >= answered.size() && !answered[slot]) {
      counters_.lost.fetch_add(1, std::memory_order_relaxed);
    }
    answered[slot] = 0;
    const std::int64_t t_pub = rt::MonotonicNs();
    published_ns[slot] = t_pub;
    Publish(k, t_pub);
    const double* wind = WindRow(k);
    int pos = 0;
    double latency_us = -1.0;
    transport::CommandMsg on_time;
    for (std::int64_t now = rt::MonotonicNs(); now < next_tick; now = rt::MonotonicNs()) {
      if (!commands_->Wait(std::chrono::nanoseconds(next_tick - now))) continue;
      while (commands_->Take(cmd)) {
        const std::int64_t t_rx = rt::MonotonicNs();
        counters_.samples_in.fetch_add(1, std::memory_order_relaxed);
        command_deadline_.OnSample(t_rx);
        if (cmd.k > k || k - cmd.k >= answered.size() ||
            (any_applied && cmd.k <= last_applied_k)) {
          counters_.rejected.fetch_add(1, std::memory_order_relaxed);  // future, stale, repeated
          continue;
        }
        const auto idx = static_cast<int>(std::clamp<std::int64_t>(
            (t_rx - tick) * kSubsteps / period_ns_, pos, kSubsteps));
        plant_.AdvancePartial(state_, parts[static_cast<std::size_t>(idx - pos)], force, wind);
        pos = idx;
        force = plant_.Limit(state_, cmd.force_n);
        last_applied_k = cmd.k;
        any_applied = true;
        answered[cmd.k % answered.size()] = 1;
        if (cmd.k == k) {
          latency_us = static_cast<double>(t_rx - t_pub) * 1e-3;
          on_time = cmd;
        } else {
          counters_.late.fetch_add(1, std::memory_order_relaxed);
          const double late_us =
              static_cast<double>(t_rx - published_ns[cmd.k % published_ns.size()]) * 1e-3;
          AddLatency(late_us);
          if (recorder_) recorder_->AddLate(cmd.k, late_us);
        }
      }
    }
    plant_.AdvancePartial(state_, parts[static_cast<std::size_t>(kSubsteps - pos)], force, wind);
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
  const std::uint64_t tail = std::min<std::uint64_t>(steps_, answered.size());
  for (std::uint64_t j = steps_ - tail; j < steps_; ++j) {
    if (!answered[j % answered.size()]) counters_.lost.fetch_add(1, std::memory_order_relaxed);
  }
}

int PlantService::Run() {
  counters_.state.store(ServiceState::kStarting);
  if (!service::WaitForStart(*directives_, options_.name, counters_, [this] { return Unmatched(); })) {
    return 0;
  }
  counters_.state.store(ServiceState::kRunning);
  spdlog::info("running {} steps ({} s) in {} pacing", steps_, steps_ * setup_.dt_s,
               options_.pacing == service::Pacing::kLockstep ? "lockstep" : "realtime");
  if (options_.pacing == service::Pacing::kLockstep) {
    RunLockstep();
  } else {
    RunRealtime();
  }
  UpdateLatencyStats();
  counters_.deadline_missed.store(command_deadline_.closed(), std::memory_order_relaxed);
  counters_.rejected.fetch_add(static_cast<std::uint64_t>(state_.rejected_commands));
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
  while (!service::StopRequested() && !service::StopDirected(*directives_, options_.name)) {
    directives_->Wait(std::chrono::milliseconds(50));
  }
  return 0;
}

}  // namespace amdtdc::plant
