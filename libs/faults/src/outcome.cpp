#include "amdtdc/faults/outcome.hpp"

#include <algorithm>
#include <cmath>

#include "amdtdc/safety/modes.hpp"

namespace amdtdc::faults {
namespace {

using fault::Kind;
using fault::Target;

int Severity(const std::string& mode) {
  if (mode == "SAFE") return 3;
  if (mode == "DEGRADED") return 2;
  if (mode == "ACTIVE") return 1;
  return 0;
}

std::string ModeOf(std::uint8_t m) { return safety::ModeName(static_cast<safety::Mode>(m)); }

}  // namespace

std::vector<std::string> DetectingCodes(const fault::FaultSpec& f) {
  switch (f.target) {
    case Target::kController:
      return {"plant:command_gap", "plant:command_timeout", "supervisor:controller_lost",
              "supervisor:primary_controller_lost", "plant:standby_takeover"};
    case Target::kSensor:
      switch (f.kind) {
        case Kind::kStuck: return {"controller:measurement_stuck"};
        case Kind::kNan: return {"controller:measurement_non_finite"};
        case Kind::kSpike:
          return {"controller:measurement_spike", "controller:measurement_out_of_range"};
        default:  // dropout, stop: the stream falls silent
          return {"controller:measurement_gap", "controller:measurement_lost",
                  "plant:command_gap", "supervisor:sensor_lost"};
      }
    case Target::kCommand:
      if (f.kind == Kind::kCorrupt) return {"plant:command_corrupt"};
      return {"plant:command_missing", "plant:command_gap", "plant:command_stale"};
    case Target::kPlant:
      return {"supervisor:plant_silent", "supervisor:plant_lost", "controller:measurement_gap",
              "controller:measurement_lost"};
    case Target::kSupervisor:
      return {"supervisor:supervisor_recovered"};
    case Target::kWind:
      return {"plant:wind_missing", "supervisor:wind_lost"};
  }
  return {};
}

Outcome Evaluate(const fault::FaultSpec& spec, double injected_at_s, double dt_s,
                 const std::vector<Event>& events, const std::vector<PlantRow>& record,
                 const Twin& twin) {
  Outcome o;
  o.spec = spec.text;
  o.injected_at_s = injected_at_s;
  if (injected_at_s < 0) return o;
  const double t0 = injected_at_s - 0.5 * dt_s;
  // What happens once the loop has finished (the silence of stopping services) is no
  // detection of anything.
  double t_end = 1e300;
  for (const Event& e : events) {
    if (e.source == "plant" && e.code == "loop_finished") t_end = e.t_s;
  }
  // The supervisor's mode when the fault came (a stall of the host may have made it SAFE or
  // DEGRADED already).
  std::string mode_at = "STANDBY";
  for (const Event& e : events) {
    if (e.source == "supervisor" && e.kind == Event::Kind::kTransition && e.t_s < t0) {
      mode_at = ModeOf(e.to_mode);
    }
  }
  o.mode_at_injection = mode_at;
  if (mode_at == "SAFE") o.supervisor_safe_at_s = injected_at_s;
  // Detection and recovery from the events: only the events that detect this kind of fault
  // count; the others (a stall of the host, the fault's consequences) are listed.
  const std::vector<std::string> detecting = DetectingCodes(spec);
  // Already in a mode at least as severe (a stall of the host): the fault kept it there.
  int worst = Severity(mode_at) >= 2 ? Severity(mode_at) : 0;
  if (worst >= 2) o.mode_reached = mode_at;
  std::int64_t detected_ns = 0;
  for (const Event& e : events) {
    if (e.source == "launcher" || e.t_s < t0 || e.t_s > t_end) continue;
    const std::string what = e.source + ":" + e.code;
    const bool detects = std::find(detecting.begin(), detecting.end(), what) != detecting.end();
    // The first to notice, by the host's clock (a stopped process reports late).
    if (detects && (o.detected_at_s < 0 || e.t_ns < detected_ns)) {
      o.detected_at_s = e.t_s;
      o.detected_by = what;
      detected_ns = e.t_ns;
    } else if (!detects &&
               (e.kind == Event::Kind::kAlarm || e.kind == Event::Kind::kTransition)) {
      if (o.unrelated.size() < 20) o.unrelated.push_back(what);
    }
    const bool supervisor_transition =
        e.source == "supervisor" && e.kind == Event::Kind::kTransition;
    if (supervisor_transition && e.to_mode == static_cast<std::uint8_t>(safety::Mode::kSafe)) {
      ++o.safe_transitions;
    }
    if (e.kind == Event::Kind::kInfo && e.code == "standby_takeover" && o.takeover_at_s < 0) {
      o.takeover_at_s = e.t_s;
    }
    // A restarted supervisor has recovered once it has taken up the actuator's mode.
    if (e.kind == Event::Kind::kInfo && e.code == "supervisor_recovered" && o.recovered_at_s < 0) {
      o.recovered_at_s = e.t_s;
    }
    if (supervisor_transition && e.code != "loop_finished") {
      // The mode the fault led to: the most severe of its course, from the injection until
      // control is back (the tiers go DEGRADED before SAFE; later transitions may be the
      // host's own stalls).
      const std::string to = ModeOf(e.to_mode);
      if (to == "SAFE" && o.supervisor_safe_at_s < 0) o.supervisor_safe_at_s = e.t_s;
      if (o.recovered_at_s < 0) {
        if (to == "ACTIVE" && worst >= 2) {
          o.recovered_at_s = e.t_s;
        } else if (Severity(to) > worst) {
          worst = Severity(to);
          o.mode_reached = to;
        }
      }
    }
  }
  if (o.mode_reached.empty()) o.mode_reached = mode_at == "STANDBY" ? "ACTIVE" : mode_at;
  // With a hot standby, control recovers when the standby takes over.
  if (o.takeover_at_s >= 0 && (o.recovered_at_s < 0 || o.takeover_at_s < o.recovered_at_s)) {
    o.recovered_at_s = o.takeover_at_s;
  }
  // The plant's record from the injection on, compared with the twin's while the fault acts:
  // until control resumes (or the end).
  const double t_resumed = o.recovered_at_s >= 0 ? o.recovered_at_s : 1e300;
  const auto every = static_cast<std::size_t>(std::max(twin.every, 1));
  double prev = std::nan("");
  double last_valid = -1;
  for (std::size_t r = 0; r < record.size(); ++r) {
    const PlantRow& row = record[r];
    const double t = row.t_s, f = row.force_n;
    if (r < twin.accel_mps2.size() && t <= t_resumed) {
      o.uncontrolled_envelope_mps2 =
          std::max(o.uncontrolled_envelope_mps2, std::abs(twin.accel_mps2[r]));
    }
    if (r / every < twin.disp_m.size() && t <= t_resumed) {
      o.uncontrolled_disp_envelope_m =
          std::max(o.uncontrolled_disp_envelope_m, std::abs(twin.disp_m[r / every]));
    }
    if (!std::isfinite(f)) ++o.non_finite_forces;
    if (t < t0) {
      prev = f;
      if (row.command_valid) last_valid = t;
      continue;
    }
    // Force steps of the fault's own course: until 0.2 s after control resumed (the blend is
    // 50 ms); later ones belong to whatever happens next.
    if (std::isfinite(prev) && std::isfinite(f) && t <= t_resumed + 0.2) {
      o.max_force_step_n = std::max(o.max_force_step_n, std::abs(f - prev));
    }
    prev = f;
    o.peak_force_after_n = std::max(o.peak_force_after_n, std::abs(f));
    if (t <= t_resumed) {
      o.peak_accel_after_mps2 = std::max(o.peak_accel_after_mps2, std::abs(row.accel_mps2));
      o.peak_disp_after_m = std::max(o.peak_disp_after_m, std::abs(row.disp_m));
    }
    if (o.actuator_safe_at_s < 0) {
      if (row.actuator_mode == static_cast<int>(safety::Mode::kSafe)) {
        o.actuator_safe_at_s = t;
        o.last_valid_command_s = last_valid;
      } else if (row.command_valid) {
        last_valid = t;
      }
    }
  }
  return o;
}

}  // namespace amdtdc::faults
