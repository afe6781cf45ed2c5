#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace amdtdc::fault {

/// What a fault is done to: a service process (controller, plant, supervisor, wind) or the
/// samples one writes (sensor: measurements, command: every controller's commands).
enum class Target : std::uint8_t { kController, kSensor, kCommand, kPlant, kSupervisor, kWind };

enum class Kind : std::uint8_t {
  kKill,     ///< SIGKILL the process
  kStop,     ///< SIGSTOP it for D, then SIGCONT
  kRestart,  ///< kill it and start it again
  kDropout,  ///< measurements in the window are not sent
  kStuck,    ///< measurements in the window repeat the last values sent before it
  kNan,      ///< one measurement's acceleration is NaN
  kSpike,    ///< one measurement's acceleration has `value` m/s² added
  kDelay,    ///< commands in the window are sent `value` ms late
  kDrop,     ///< commands in the window are dropped with probability value/100
  kCorrupt,  ///< commands in the window have one bit flipped after their CRC is computed
};

/// One fault to inject, parsed from `TARGET:KIND[=VALUE]@T[+D]`. Times are simulated seconds
/// since the loop started (sample k is at k × dt); the fault acts on [T, T+D), or at T alone.
struct FaultSpec {
  std::string text;  ///< as given, e.g. "command:drop=10%@5+2"
  Target target = Target::kController;
  Kind kind = Kind::kKill;
  double at_s = 0;        ///< T [s], >= 0
  double duration_s = 0;  ///< D [s] (the "+D" part), > 0; 0 when absent
  /// delay: milliseconds (> 0); drop: percent (0..100]; spike: m/s² added to the acceleration
  /// (finite, non-zero, default 10); 0 for the other kinds.
  double value = 0;

  /// kill, stop, restart: done by the launcher to a process.
  bool process() const;
  /// The others: done by the transport fault layer to the samples a process writes.
  bool message() const;
};

/// "controller", "sensor", ... as in the grammar.
const char* TargetName(Target target);
/// "kill", "stop", ... as in the grammar.
const char* KindName(Kind kind);

/// Parses one fault. Accepted forms (anything else is an InputError that quotes the spec, says
/// what is wrong and shows the accepted form(s), e.g.
/// `--fault 'command:drop=10@5+2': the drop value needs a % sign, e.g. command:drop=10%@5+2`):
///   controller:kill@T   controller:stop@T+D   controller:restart@T
///   sensor:dropout@T+D  sensor:stuck@T+D      sensor:nan@T          sensor:spike[=X]@T
///   command:delay=Xms@T+D   command:drop=P%@T+D   command:corrupt@T[+D]
///   plant:kill@T   supervisor:kill@T   supervisor:restart@T   wind:kill@T
/// with T >= 0, D > 0, X > 0 for delay, 0 < P <= 100, spike X finite and non-zero; every
/// number finite.
FaultSpec ParseFaultSpec(const std::string& text);

/// Parses a ';'-separated list (items trimmed of spaces, empty items skipped; "" gives {}).
/// Throws InputError as ParseFaultSpec for the first bad item.
std::vector<FaultSpec> ParseFaultList(const std::string& list);

/// The inverse of ParseFaultList: the specs' text joined with ';'.
std::string FormatFaultList(const std::vector<FaultSpec>& specs);

}  // namespace amdtdc::fault
