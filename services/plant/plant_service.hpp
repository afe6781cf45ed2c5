#pragma once

#include <algorithm>
#include <array>
#include <memory>
#include <string_view>
#include <vector>

#include "amdtdc/loop/plant_loop.hpp"
#include "amdtdc/safety/actuator_guard.hpp"
#include "amdtdc/service/service.hpp"
#include "amdtdc/sim/plant.hpp"
#include "amdtdc/sim/setup.hpp"
#include "record.hpp"

namespace amdtdc::plant {

/// The building and its actuator as a service: a DDS adapter around loop::PlantLoop (libs/loop),
/// which holds every rule of the loop (pacing, command arrival and exact integration, the
/// actuator guard and its tiers, late/lost accounting, the plant's alarms) in simulated time.
/// This class moves samples between the topics and the loop, keeps the wind ring, the record
/// and the latency statistics, and formats the loop's events for the event topic.
///   lockstep: step k advances only when command k has arrived (deterministic; equals
///             `amdtdc simulate`).
///   realtime: 1 kHz on the wall clock with absolute-time waits; a command takes effect when
///             it arrives (at 1 µs resolution within the period); late and lost commands are
///             counted, never waited for.
/// In a real building this process is replaced by the DAQ and the actuator driver: the topics
/// stay the same.
class PlantService {
 public:
  PlantService(const service::ServiceOptions& options, const sim::SimSetup& setup,
               const config::SafetyConfig& safety, transport::Participant& participant,
               service::Counters& counters);
  /// Runs until every step is done or stop is requested. Returns the exit code.
  int Run();

 private:
  bool WaitForWind(std::uint64_t k, bool block);
  const double* WindRow(std::uint64_t k);
  void Publish(const sim::PlantOutput& o, std::int64_t t_publish_ns);
  void RunLockstep();
  void RunRealtime();
  /// The period's row (and every floor, when due) for the record.
  void Record(const loop::PeriodReport& r, double latency_us, double wind_top, bool floors_due,
              const transport::CommandMsg* cmd);
  void AddLatency(double latency_us);
  void UpdateLatencyStats();
  std::string Unmatched() const;
  /// Actuator modes from the supervisor (amdtdc/actuator), and a STOP on amdtdc/directive,
  /// remembered for the end. An actuator mode on amdtdc/directive is refused and counted.
  void TakeDirectives(std::int64_t now_ns);
  /// A command through the loop: counts, late-command latency and record.
  loop::PlantLoop::CommandResult Apply(const transport::CommandMsg& cmd, std::int64_t t_rx);
  /// The loop's events to the event topic (formatted only when sent) and the log.
  void ForwardEvents();
  /// Counters the loop keeps, to the heartbeat.
  void SyncCounters();
  loop::PlantLoopConfig LoopConfig(bool realtime) const;

  const service::ServiceOptions& options_;
  const sim::SimSetup& setup_;
  service::Counters& counters_;
  std::uint64_t steps_;
  std::int64_t period_ns_;
  std::unique_ptr<transport::Writer<transport::PlantOutputMsg>> outputs_;
  std::unique_ptr<transport::Reader<transport::CommandMsg>> commands_;
  std::unique_ptr<transport::Reader<transport::WindBlockMsg>> wind_;
  std::unique_ptr<transport::Reader<transport::DirectiveMsg>> directives_;
  std::unique_ptr<transport::Reader<transport::DirectiveMsg>> actuator_;
  std::unique_ptr<Recorder> recorder_;
  service::DeadlineCounter command_deadline_;
  const config::SafetyConfig& safety_;
  safety::GuardParams guard_params_;
  safety::Mode initial_mode_ = safety::Mode::kStandby;
  std::unique_ptr<loop::PlantLoop> loop_;
  service::EventPublisher events_;
  transport::DirectiveMsg directive_;    ///< reused: taking a directive does not allocate
  service::EventText directive_reason_;  ///< the last directive's, for its transition event
  bool stop_directed_ = false;
  std::uint64_t misdirected_ = 0;  ///< actuator modes that came on amdtdc/directive (refused)
  std::uint64_t reader_rejected_seen_ = 0;
  std::uint64_t lost_seen_ = 0, overruns_seen_ = 0;

  // Wind rows received and not yet used: a ring of `wind_capacity_` rows.
  std::vector<double> wind_ring_;
  std::uint64_t wind_capacity_ = 0;
  std::uint64_t wind_until_k_ = 0;  ///< rows [.., wind_until_k_) have arrived
  std::vector<double> last_wind_;
  std::uint64_t wind_missing_ = 0;
  transport::WindBlockMsg block_;

  std::int64_t loop_start_ns_ = 0;  ///< host clock when the loop began (plant.csv wall_s)
  sim::FloorResponse floors_;  ///< every floor at the end of the last period that took them
  std::vector<std::uint32_t> latency_histogram_;  ///< 10 µs bins
  std::uint64_t latency_count_ = 0;
  double latency_max_us_ = 0.0;
};

}  // namespace amdtdc::plant
