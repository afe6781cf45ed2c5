#pragma once

#include <cstdint>
#include <string_view>

namespace amdtdc::safety {

/// Operating mode of the damper, shared by the supervisor, the controllers and the actuator.
enum class Mode : std::uint8_t {
  kStandby = 0,   ///< Not controlling; force held at 0 (after a ramp).
  kActive = 1,    ///< Commands applied within the full force limit.
  kDegraded = 2,  ///< Commands applied within a reduced force limit.
  kSafe = 3,      ///< Fault reaction: force ramped to 0, commands not applied.
};

/// "STANDBY", "ACTIVE", "DEGRADED", "SAFE"; "UNKNOWN" for a value outside the enum.
const char* ModeName(Mode m);

/// Parses a mode name (case-insensitive, as printed by ModeName). Returns false and leaves
/// `out` unchanged if `s` is not one of the four names.
bool ParseMode(std::string_view s, Mode& out);

}  // namespace amdtdc::safety
