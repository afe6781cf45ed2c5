#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "amdtdc/safety/actuator_guard.hpp"
#include "amdtdc/safety/measurement_monitor.hpp"

namespace amdtdc::safety {

/// What an alarm makes the supervisor do (docs/safety.md has the table).
enum class Severity : std::uint8_t {
  kInfo,     ///< recorded only
  kDegrade,  ///< ACTIVE → DEGRADED; back to ACTIVE after readmit_s without it
  kSafe,     ///< ACTIVE/DEGRADED → SAFE; back to ACTIVE after readmit_s without any alarm
  kLatch,    ///< → SAFE and stays there until an operator resumes
};

/// "info", "degrade", "safe", "latch".
const char* SeverityName(Severity s);

/// Every alarm a service raises or the supervisor decides on. The wire carries the name
/// (AlarmName), so that any subscriber can read it; one table gives name and severity.
enum class Alarm : std::uint8_t {
  // The actuator (plant).
  kCommandGap,          ///< no valid command for safety.command_timeout_s: holding the force
  kCommandTimeout,      ///< no valid command for safety.hold_s: SAFE, releasing the force
  kCommandNonFinite,    ///< a NaN or infinite command, rejected
  kCommandImplausible,  ///< |command| beyond reject_factor × the limit, rejected
  kCommandFuture,       ///< a command for a sample not yet published, rejected
  kCommandStale,        ///< a command too old or out of order, rejected
  kCommandDuplicate,    ///< a second command for the same sample, rejected
  kCommandCorrupt,      ///< a command that failed its CRC, discarded by the transport
  kCommandMissing,      ///< too many samples without an on-time command (delayed or lost)
  kForceSaturated,      ///< the force at its limit for safety.saturation_alarm_s
  kDivergence,          ///< the closed loop beyond divergence_factor × the uncontrolled envelope
  kWindMissing,         ///< no wind load for a sample: the last one is held
  // The controller.
  kMeasurementGap,         ///< no measurement for safety.measurement_gap_s: holding
  kMeasurementLost,        ///< no measurement for safety.hold_s
  kMeasurementBadQuality,  ///< the sensor flagged the sample
  kMeasurementNonFinite,   ///< a NaN or infinite value
  kMeasurementOutOfRange,  ///< a value beyond its plausible range
  kMeasurementSpike,       ///< an acceleration jump beyond safety.spike_mps2
  kMeasurementStuck,       ///< safety.stuck_samples bit-identical samples
  // The supervisor.
  kPlantLost,              ///< no heartbeat from amdtdc-plant
  kSensorLost,             ///< no heartbeat from amdtdc-sensor
  kWindLost,               ///< no heartbeat from amdtdc-wind
  kControllerLost,         ///< no heartbeat from any controller
  kPrimaryControllerLost,  ///< the primary is gone, the hot standby lives
  kPlantSilent,            ///< no plant output for safety.stream_timeout_s
  kActuatorSafe,           ///< the actuator stayed SAFE by itself for its whole release
  kOperatorSafe,           ///< an operator asked for SAFE
  kCount,
};

/// The alarm's table entry.
struct AlarmInfo {
  Alarm alarm;
  const char* name;   ///< on the wire and in every record, e.g. "command_gap"
  Severity severity;
  /// Whether the supervisor's DEGRADED for it also directs the actuator (lowering its force
  /// limit). Not for gaps: the actuator and the controller already hold, and a lower limit
  /// does nothing against silence.
  bool directs;
};

const AlarmInfo& Info(Alarm a);
inline const char* AlarmName(Alarm a) { return Info(a).name; }
inline Severity SeverityOf(Alarm a) { return Info(a).severity; }

/// The alarm of a wire name; nullopt for a name outside the table.
std::optional<Alarm> ParseAlarm(std::string_view name);

/// The actuator's alarm for a rejected command (kNone and kCount have none: nullopt).
std::optional<Alarm> AlarmOf(Reject r);
/// The controller's alarm for a faulty sample (kGap gives kMeasurementGap; kNone nullopt).
std::optional<Alarm> AlarmOf(SampleFault f);

}  // namespace amdtdc::safety
