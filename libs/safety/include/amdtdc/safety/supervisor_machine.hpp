#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "amdtdc/safety/alarms.hpp"
#include "amdtdc/safety/modes.hpp"

namespace amdtdc::safety {

/// The severity of a wire code, from the one table of libs/safety (alarms.hpp); a code
/// outside the table is kInfo (the supervisor counts and reports it as unknown).
Severity SeverityOf(const std::string& code);

/// The supervisor's view of the services, refreshed by the caller before every Tick.
struct Health {
  bool plant_running = false;      ///< the plant's loop has started and not finished
  bool plant_stream_ok = true;     ///< plant outputs arrived within safety.stream_timeout_s
  Mode actuator = Mode::kStandby;  ///< the actuator's own mode (plant outputs)
  std::vector<std::string> lost;   ///< services whose heartbeat timed out
  bool any_controller_alive = false;
};

/// A change the supervisor decided: its new mode and, if the actuator must follow, the
/// directive to send.
struct Decision {
  Mode from = Mode::kStandby;
  Mode to = Mode::kStandby;
  std::string code;    ///< what caused it: an alarm code, "operator_arm", "recovered", ...
  std::string reason;  ///< a sentence for the operator
  bool direct = true;  ///< send an actuator-mode directive
  bool latched = false;
};

/// The supervisor's mode logic, free of DDS and clocks (times are passed in):
///   STANDBY ──arm (all alive, loop running)──► ACTIVE ◄──clean readmit_s── DEGRADED
///   ACTIVE ──degrade alarm──► DEGRADED;  ACTIVE/DEGRADED ──safe alarm──► SAFE
///   SAFE ──clean readmit_s, not latched, a controller alive──► ACTIVE
///   any ──operator safe / divergence──► SAFE (latched) ──operator resume, clean──► ACTIVE
/// The actuator's own trip (no valid command for safety.hold_s) is first DEGRADED: it may
/// still ride through (docs/safety.md). Only an actuator that stays SAFE for release_ns (its
/// whole release) makes the supervisor SAFE (actuator_safe).
class SupervisorMachine {
 public:
  SupervisorMachine(std::int64_t readmit_ns, Mode initial, std::string reason,
                    bool latched, std::int64_t now_ns, std::int64_t release_ns = 300'000'000);

  std::optional<Decision> OnAlarm(const std::string& code, const std::string& detail,
                                  std::int64_t now_ns);
  /// "arm", "safe" or "resume". A refused request returns a Decision with from == to and
  /// direct == false, whose reason says why.
  std::optional<Decision> OnOperator(const std::string& request, std::int64_t now_ns);
  std::optional<Decision> Tick(const Health& h, std::int64_t now_ns);

  Mode mode() const { return mode_; }
  const std::string& reason() const { return reason_; }
  bool latched() const { return latched_; }
  /// Alarm codes raised within the last readmit_ns.
  std::vector<std::string> ActiveAlarms(std::int64_t now_ns) const;

 private:
  bool Clean(std::int64_t now_ns, Severity at_least) const;
  void Raise(const std::string& code, std::int64_t now_ns);
  Decision Go(Mode to, const std::string& code, const std::string& reason,
              std::int64_t now_ns);

  std::int64_t readmit_ns_;
  std::int64_t release_ns_;
  std::int64_t actuator_safe_since_ns_ = -1;  ///< the actuator seen SAFE by itself since then
  Mode mode_;
  std::string reason_;
  bool latched_;
  bool arm_requested_ = false;
  std::int64_t last_directive_ns_;
  std::int64_t quiet_until_ns_;
  std::map<std::string, std::int64_t> last_raised_;
};

}  // namespace amdtdc::safety
