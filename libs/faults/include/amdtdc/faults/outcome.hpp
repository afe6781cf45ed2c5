#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "amdtdc/common/fault_spec.hpp"

namespace amdtdc::faults {

/// One event of a run as the evaluation needs it (from the event topic).
struct Event {
  enum class Kind : std::uint8_t { kAlarm, kTransition, kFault, kInfo };
  std::string source;        ///< "plant", "controller", "supervisor", "launcher", ...
  std::int64_t t_ns = 0;     ///< when, by the host's monotonic clock
  double t_s = 0.0;          ///< when, in simulated time
  Kind kind = Kind::kAlarm;
  std::string code;
  std::uint8_t to_mode = 0;  ///< transitions: the mode entered (safety::Mode)
};

/// One period of the plant's record (plant.csv) as the evaluation needs it.
struct PlantRow {
  double t_s = 0.0;
  double accel_mps2 = 0.0;
  double disp_m = 0.0;
  double force_n = 0.0;   ///< force_command_n: acting at the end of the period
  int actuator_mode = 0;  ///< safety::Mode
  bool command_valid = false;
};

/// The uncontrolled twin of the same run: top-floor acceleration every period, displacement
/// every `every`-th period.
struct Twin {
  std::vector<double> accel_mps2;
  std::vector<double> disp_m;
  int every = 1;
};

/// What one injected fault did, from the run's events and the plant's record (summary.json
/// `faults`, the campaign's rows). Times are simulated seconds; −1: did not happen.
struct Outcome {
  std::string spec;
  double injected_at_s = -1;
  double detected_at_s = -1;
  std::string detected_by;        ///< "source:code" of the first detecting event (DetectingCodes)
  std::vector<std::string> unrelated;  ///< "source:code" of the other alarms and transitions meanwhile (20 at most)
  int safe_transitions = 0;       ///< supervisor transitions to SAFE from the injection to the end
  double recovered_at_s = -1;     ///< supervisor back to ACTIVE (or the standby took over)
  double max_force_step_n = 0;    ///< largest |Δforce| between periods, injection to 0.2 s after recovery
  std::string mode_at_injection;  ///< the supervisor's mode when the fault came
  std::string mode_reached;       ///< the supervisor's most severe mode from the injection until recovery
  double actuator_safe_at_s = -1; ///< first period the actuator was SAFE after it
  double last_valid_command_s = -1;  ///< last period with a valid command before that
  double supervisor_safe_at_s = -1;
  double takeover_at_s = -1;      ///< standby_takeover event
  double peak_force_after_n = 0;
  double peak_accel_after_mps2 = 0;        ///< top floor, from the injection until control resumes
  double uncontrolled_envelope_mps2 = 0;  ///< the twin's peak from the start until then
  double peak_disp_after_m = 0;          ///< top floor, from the injection until control resumes
  double uncontrolled_disp_envelope_m = 0;  ///< the twin's peak displacement from the start until then
  long long non_finite_forces = 0;
};

/// The "source:code" events that detect a fault of this kind (docs/safety.md): only these
/// count as its detection; every other alarm or transition after it is listed as unrelated.
std::vector<std::string> DetectingCodes(const fault::FaultSpec& f);

/// Evaluates one fault injected at injected_at_s (< 0: it never was) against the run's events
/// (in arrival order) and the plant's record. dt_s: the control period.
///  - Detection: the first detecting event after the injection by the host's clock (a
///    stopped process reports late), up to the plant's loop_finished.
///  - mode_reached: the supervisor's most severe mode from the injection until recovery (the
///    tiers go DEGRADED, then SAFE), or the mode it was already in if that was at least as
///    severe; recovery: back to ACTIVE after a DEGRADED or SAFE, a restarted supervisor's
///    supervisor_recovered, or a standby's takeover.
///  - The response is compared with the twin's while the fault acts: until recovery (or the
///    end); the force steps until 0.2 s after recovery.
Outcome Evaluate(const fault::FaultSpec& spec, double injected_at_s, double dt_s,
                 const std::vector<Event>& events, const std::vector<PlantRow>& record,
                 const Twin& twin);

}  // namespace amdtdc::faults
