#include "amdtdc/safety/alarms.hpp"

#include <array>
#include <cstddef>

namespace amdtdc::safety {
namespace {

using S = Severity;

constexpr std::array<AlarmInfo, static_cast<std::size_t>(Alarm::kCount)> kTable = {{
    {Alarm::kCommandGap, "command_gap", S::kDegrade, false},
    {Alarm::kCommandTimeout, "command_timeout", S::kDegrade, false},
    {Alarm::kCommandNonFinite, "command_non_finite", S::kDegrade, true},
    {Alarm::kCommandImplausible, "command_implausible", S::kDegrade, true},
    {Alarm::kCommandFuture, "command_future", S::kDegrade, true},
    {Alarm::kCommandStale, "command_stale", S::kDegrade, true},
    {Alarm::kCommandDuplicate, "command_duplicate", S::kDegrade, true},
    {Alarm::kCommandCorrupt, "command_corrupt", S::kDegrade, true},
    {Alarm::kCommandMissing, "command_missing", S::kDegrade, true},
    {Alarm::kForceSaturated, "force_saturated", S::kDegrade, true},
    {Alarm::kDivergence, "divergence", S::kLatch, true},
    {Alarm::kWindMissing, "wind_missing", S::kDegrade, true},
    {Alarm::kMeasurementGap, "measurement_gap", S::kDegrade, false},
    {Alarm::kMeasurementLost, "measurement_lost", S::kSafe, true},
    {Alarm::kMeasurementBadQuality, "measurement_bad_quality", S::kDegrade, true},
    {Alarm::kMeasurementNonFinite, "measurement_non_finite", S::kDegrade, true},
    {Alarm::kMeasurementOutOfRange, "measurement_out_of_range", S::kDegrade, true},
    {Alarm::kMeasurementSpike, "measurement_spike", S::kDegrade, true},
    {Alarm::kMeasurementStuck, "measurement_stuck", S::kSafe, true},
    {Alarm::kPlantLost, "plant_lost", S::kSafe, true},
    {Alarm::kSensorLost, "sensor_lost", S::kSafe, true},
    {Alarm::kWindLost, "wind_lost", S::kDegrade, true},
    {Alarm::kControllerLost, "controller_lost", S::kSafe, true},
    {Alarm::kPrimaryControllerLost, "primary_controller_lost", S::kDegrade, true},
    {Alarm::kPlantSilent, "plant_silent", S::kSafe, true},
    {Alarm::kActuatorSafe, "actuator_safe", S::kSafe, true},
    {Alarm::kOperatorSafe, "operator_safe", S::kLatch, true},
}};

// The table is indexed by the enum: each row must sit at its own value.
constexpr bool Ordered() {
  for (std::size_t i = 0; i < kTable.size(); ++i) {
    if (static_cast<std::size_t>(kTable[i].alarm) != i) return false;
  }
  return true;
}
static_assert(Ordered(), "kTable rows must follow the order of enum Alarm");

}  // namespace

const char* SeverityName(Severity s) {
  switch (s) {
    case Severity::kInfo: return "info";
    case Severity::kDegrade: return "degrade";
    case Severity::kSafe: return "safe";
    case Severity::kLatch: return "latch";
  }
  return "unknown";
}

const AlarmInfo& Info(Alarm a) {
  static constexpr AlarmInfo kUnknown{Alarm::kCount, "unknown", Severity::kInfo, false};
  const auto i = static_cast<std::size_t>(a);
  return i < kTable.size() ? kTable[i] : kUnknown;
}

std::optional<Alarm> ParseAlarm(std::string_view name) {
  for (const AlarmInfo& row : kTable) {
    if (name == row.name) return row.alarm;
  }
  return std::nullopt;
}

std::optional<Alarm> AlarmOf(Reject r) {
  switch (r) {
    case Reject::kNonFinite: return Alarm::kCommandNonFinite;
    case Reject::kImplausible: return Alarm::kCommandImplausible;
    case Reject::kFuture: return Alarm::kCommandFuture;
    case Reject::kStale: return Alarm::kCommandStale;
    case Reject::kDuplicate: return Alarm::kCommandDuplicate;
    case Reject::kNone:
    case Reject::kCount: break;
  }
  return std::nullopt;
}

std::optional<Alarm> AlarmOf(SampleFault f) {
  switch (f) {
    case SampleFault::kBadQuality: return Alarm::kMeasurementBadQuality;
    case SampleFault::kNonFinite: return Alarm::kMeasurementNonFinite;
    case SampleFault::kOutOfRange: return Alarm::kMeasurementOutOfRange;
    case SampleFault::kSpike: return Alarm::kMeasurementSpike;
    case SampleFault::kStuck: return Alarm::kMeasurementStuck;
    case SampleFault::kGap: return Alarm::kMeasurementGap;
    case SampleFault::kNone:
    case SampleFault::kCount: break;
  }
  return std::nullopt;
}

}  // namespace amdtdc::safety
