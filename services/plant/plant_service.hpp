#pragma once

#include <algorithm>
#include <array>
#include <memory>
#include <string_view>
#include <vector>

#include "amdtdc/safety/actuator_guard.hpp"
#include "amdtdc/service/service.hpp"
#include "amdtdc/sim/plant.hpp"
#include "amdtdc/sim/setup.hpp"
#include "record.hpp"

namespace amdtdc::plant {

/// The building and its actuator as a service: publishes the plant outputs of every sample,
/// applies the commands that come back, integrates exactly (ZOH) between events.
///   lockstep: step k advances only when command k has arrived (deterministic; equals
///             `amdtdc simulate`).
///   realtime: 1 kHz on the wall clock with absolute-time waits; a command takes effect when
///             it arrives (at 1 µs resolution within the period); late and lost commands are
///             counted, never waited for.
/// Every command passes the actuator guard (libs/safety): the local fail-safe that needs no
/// supervisor (no valid command for safety.command_timeout_s → SAFE, force ramped to zero),
/// command plausibility, the force limit, and the hot standby's takeover. The plant also
/// raises the alarms only it can see: command timeout and rejections, force saturation,
/// divergence beyond its uncontrolled twin's envelope, missing wind.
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
  void Publish(std::uint64_t k, std::int64_t t_publish_ns);
  void RunLockstep();
  void RunRealtime();
  void Record(std::uint64_t k, const sim::PlantOutput& out, double command_force,
              double latency_us, double wind_top, bool floors_due,
              const transport::CommandMsg* cmd = nullptr);
  void AddLatency(double latency_us);
  void UpdateLatencyStats();
  std::string Unmatched() const;
  /// Actuator-mode directives from the supervisor (and a STOP, remembered for the end).
  void TakeDirectives(std::uint64_t k, std::int64_t now_ns);
  /// Passes a command through the guard; returns its verdict, raises alarms for rejections.
  safety::Verdict Judge(const transport::CommandMsg& cmd, std::uint64_t k, std::int64_t t_rx);
  /// Once per period: the guard's watchdog, saturation, divergence, wind, corrupt commands.
  void Watch(std::uint64_t k, std::int64_t now_ns, const sim::PlantOutput& out, const double* wind,
             bool on_time);
  void NoteMode(std::uint64_t k, std::string_view code, std::string_view detail);
  /// The guard's clock never goes back (a command taken after its period is later than the
  /// next period's scheduled start).
  std::int64_t GuardTime(std::int64_t t) { return guard_clock_ = std::max(guard_clock_, t); }

  const service::ServiceOptions& options_;
  const sim::SimSetup& setup_;
  service::Counters& counters_;
  sim::Plant plant_;
  sim::PlantState state_;
  std::uint64_t steps_;
  std::int64_t period_ns_;
  std::unique_ptr<transport::Writer<transport::PlantOutputMsg>> outputs_;
  std::unique_ptr<transport::Reader<transport::CommandMsg>> commands_;
  std::unique_ptr<transport::Reader<transport::WindBlockMsg>> wind_;
  std::unique_ptr<transport::Reader<transport::DirectiveMsg>> directives_;
  std::unique_ptr<Recorder> recorder_;
  service::DeadlineCounter command_deadline_;
  const config::SafetyConfig& safety_;
  safety::GuardParams guard_params_;
  std::unique_ptr<safety::ActuatorGuard> guard_;
  service::EventPublisher events_;
  safety::Mode reported_mode_ = safety::Mode::kStandby;
  bool stop_directed_ = false;
  std::int64_t guard_clock_ = 0;
  // Uncontrolled twin under the same wind: the envelope the divergence detector compares with.
  sim::PlantState twin_;
  double twin_envelope_mps2_ = 0.0;
  std::uint64_t saturated_run_ = 0;
  std::uint64_t diverging_run_ = 0;
  std::uint64_t settled_from_k_ = 0;  ///< the divergence check waits 1 s after engaging
  std::uint64_t saturated_seen_ = 0;
  std::uint64_t reader_rejected_seen_ = 0;
  std::uint64_t wind_missing_seen_ = 0;
  int period_valid_ = 0;
  // Samples whose command was not there by the end of their period: the last few, to tell a
  // stalling command stream (delay, drops) from the host's rare stall.
  static constexpr std::size_t kMissWindow = 5;
  static constexpr std::uint64_t kMissSpan = 100;
  std::array<std::uint64_t, kMissWindow> missed_k_{};
  std::uint64_t missed_count_ = 0;
  int period_source_ = -1;

  // Wind rows received and not yet used: a ring of `wind_capacity_` rows.
  std::vector<double> wind_ring_;
  std::uint64_t wind_capacity_ = 0;
  std::uint64_t wind_until_k_ = 0;  ///< rows [.., wind_until_k_) have arrived
  std::vector<double> last_wind_;
  std::uint64_t wind_missing_ = 0;
  transport::WindBlockMsg block_;

  Eigen::VectorXd floor_accel_;
  std::vector<std::uint32_t> latency_histogram_;  ///< 10 µs bins
  std::uint64_t latency_count_ = 0;
  double latency_max_us_ = 0.0;
};

}  // namespace amdtdc::plant
