// amdtdc-supervisor: tracks every service's health from its heartbeats and the loop
// statistics, and publishes a status (TRANSIENT_LOCAL: dashboards joining late get the latest).
#include <spdlog/spdlog.h>

#include <map>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"

namespace {

using namespace amdtdc;
constexpr std::int64_t kHeartbeatTimeoutNs = 500'000'000;  // 5 missed heartbeats
const char* const kServices[] = {"wind", "plant", "sensor", "controller"};

struct Tracked {
  transport::HeartbeatMsg last;
  std::int64_t received_ns = -1;
};

int RunSupervisor(const service::ServiceOptions& o, double dt_s) {
  transport::Participant participant({o.domain, "amdtdc-supervisor", o.qos_file});
  auto heartbeats = participant.MakeReader<transport::HeartbeatMsg>(
      transport::kHeartbeatTopic, transport::profile::kStatusReader);
  auto status_writer = participant.MakeWriter<transport::StatusMsg>(
      transport::kStatusTopic, transport::profile::kStatusWriter);
  auto directives = participant.MakeReader<transport::DirectiveMsg>(
      transport::kDirectiveTopic, transport::profile::kDirectiveReader);
  service::Counters counters;
  service::HeartbeatPublisher heartbeat(participant, o.name, counters);
  std::map<std::string, Tracked> tracked;
  for (const char* s : kServices) tracked[s];
  counters.state.store(transport::ServiceState::kRunning);

  transport::HeartbeatMsg hb;
  transport::StatusMsg status;
  std::int64_t next_status = rt::MonotonicNs();
  while (!service::StopRequested()) {
    heartbeats->Wait(std::chrono::milliseconds(20));
    while (heartbeats->Take(hb)) {
      counters.samples_in.fetch_add(1, std::memory_order_relaxed);
      if (hb.service == o.name) continue;
      auto it = tracked.find(hb.service);
      if (it == tracked.end()) {
        counters.rejected.fetch_add(1, std::memory_order_relaxed);  // not a service of ours
        continue;
      }
      it->second.last = hb;
      it->second.received_ns = rt::MonotonicNs();
    }
    if (service::StopDirected(*directives, o.name)) break;
    const std::int64_t now = rt::MonotonicNs();
    if (now < next_status) continue;
    next_status = now + 100'000'000;  // 10 Hz

    status.t_ns = now;
    ++status.seq;
    status.services.clear();
    bool all_alive = true;
    for (const auto& [name, t] : tracked) {
      transport::ServiceHealthMsg h;
      h.service = name;
      h.pid = t.last.pid;
      h.state = t.last.state;
      h.alive = t.received_ns >= 0 && now - t.received_ns < kHeartbeatTimeoutNs;
      h.heartbeat_age_s = t.received_ns >= 0 ? (now - t.received_ns) * 1e-9 : -1.0;
      h.k = t.last.k;
      h.rejected = t.last.rejected;
      h.deadline_missed = t.last.deadline_missed;
      all_alive &= h.alive;
      status.services.push_back(h);
    }
    const transport::HeartbeatMsg& plant = tracked["plant"].last;
    // 0 STANDBY (not every service alive, or the loop not running), 1 ACTIVE (controlling).
    status.mode = all_alive && plant.state == transport::ServiceState::kRunning ? 1 : 0;
    status.k = plant.k;
    status.t_s = static_cast<double>(plant.k) * dt_s;
    status.top_accel_mps2 = plant.top_accel_mps2;
    status.force_n = plant.force_n;
    status.late_commands = plant.late;
    status.lost_commands = plant.lost;
    status.deadline_missed = plant.deadline_missed;
    status.latency_p50_us = plant.latency_p50_us;
    status.latency_p99_us = plant.latency_p99_us;
    status.latency_max_us = plant.latency_max_us;
    status_writer->Write(status);
    counters.samples_out.fetch_add(1, std::memory_order_relaxed);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  service::ServiceOptions o;
  o.name = "supervisor";
  if (int rc = service::ParseOptions(argc, argv, o); rc >= 0) return rc;
  return service::RunService(o, [&] {
    const config::Scenario scenario = service::LoadScenario(o);
    spdlog::info("scenario {}:\n{}", scenario.file.string(), scenario.Describe());
    return RunSupervisor(o, scenario.sim.dt_s);
  });
}
