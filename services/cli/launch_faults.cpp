#include "launch_faults.hpp"

#include <signal.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "amdtdc/common/realtime.hpp"
#include "amdtdc/loop/plant_record.hpp"
#include "amdtdc/safety/modes.hpp"

namespace amdtdc::cli {
namespace {

using fault::Kind;
using fault::Target;


std::string ProcessName(Target t) {
  switch (t) {
    case Target::kController: return "controller";
    case Target::kPlant: return "plant";
    case Target::kSensor: return "sensor";
    case Target::kSupervisor: return "supervisor";
    case Target::kWind: return "wind";
    default: return {};
  }
}

}  // namespace

FaultRun::FaultRun(std::vector<fault::FaultSpec> faults, double dt_s) : dt_s_(dt_s) {
  for (fault::FaultSpec& f : faults) {
    Injection i;
    i.spec = std::move(f);
    if (i.spec.message()) i.injected_at_s = i.spec.at_s;
    injections_.push_back(std::move(i));
  }
}

void FaultRun::ExportToChildren() const {
  std::vector<fault::FaultSpec> message;
  for (const Injection& i : injections_) {
    if (i.spec.message()) message.push_back(i.spec);
  }
  if (message.empty()) {
    unsetenv("AMDTDC_FAULTS");
    return;
  }
  char dt[32];
  std::snprintf(dt, sizeof dt, "%.17g", dt_s_);
  setenv("AMDTDC_FAULTS", ("dt=" + std::string(dt) + ";" + fault::FormatFaultList(message)).c_str(),
         1);
}

void FaultRun::TakeEvents(transport::Reader<transport::EventMsg>& r) {
  transport::EventMsg e;
  while (r.Take(e)) events_.push_back(e);
}

void FaultRun::NoteActuator(double t_s, std::uint8_t mode) {
  if (mode != static_cast<std::uint8_t>(safety::Mode::kActive)) {
    active_since_s_ = -1;
  } else if (active_since_s_ < 0) {
    active_since_s_ = t_s;
  }
}

void FaultRun::Poll(double t_s, ProcessGroup& group,
                    transport::Writer<transport::EventMsg>& events) {
  const bool healthy = active_since_s_ >= 0 && t_s - active_since_s_ >= 0.3;
  for (Injection& i : injections_) {
    const fault::FaultSpec& f = i.spec;
    const bool due = f.process() ? t_s >= f.at_s && (healthy || t_s >= f.at_s + 3.0)
                                 : t_s >= f.at_s;
    if (!i.done && due) {
      i.done = true;
      if (f.process()) {
        const std::string name = ProcessName(f.target);
        i.injected_at_s = t_s;
        if (f.kind == Kind::kKill) {
          group.Signal(name, SIGKILL);
          if (f.target == Target::kPlant) {
            plant_killed_ = true;
            plant_killed_wall_ = std::chrono::steady_clock::now();
          }
        } else if (f.kind == Kind::kStop) {
          group.Signal(name, SIGSTOP);
          i.stopped_at = std::chrono::steady_clock::now();
        } else if (f.kind == Kind::kRestart) {
          group.Restart(name);
        }
      }
      std::fprintf(stderr, "\namdtdc: fault %s injected at t = %.3f s\n", f.text.c_str(),
                   i.injected_at_s);
      transport::EventMsg e;
      e.source = "launcher";
      e.seq = ++event_seq_;
      e.t_ns = rt::MonotonicNs();
      e.k = static_cast<std::uint64_t>(std::llround(i.injected_at_s / dt_s_));
      e.t_s = i.injected_at_s;
      e.kind = transport::EventKind::kFault;
      e.code = f.text;
      e.detail = "fault injected";
      events.Write(e);
    }
    if (f.kind == Kind::kStop && i.done && !i.continued &&
        std::chrono::steady_clock::now() - i.stopped_at >=
            std::chrono::duration<double>(f.duration_s)) {
      i.continued = true;
      group.Signal(ProcessName(f.target), SIGCONT);
    }
  }
}

bool FaultRun::PlantGone() const {
  return plant_killed_ &&
         std::chrono::steady_clock::now() - plant_killed_wall_ > std::chrono::seconds(1);
}

void FaultRun::Finish(ProcessGroup& group) {
  for (Injection& i : injections_) {
    if (i.spec.kind == Kind::kStop && i.done && !i.continued) {
      i.continued = true;
      group.Signal(ProcessName(i.spec.target), SIGCONT);
    }
  }
}

// The evaluation's event kinds are the wire's, value for value.
static_assert(static_cast<int>(faults::Event::Kind::kAlarm) ==
                  static_cast<int>(transport::EventKind::kAlarm) &&
              static_cast<int>(faults::Event::Kind::kTransition) ==
                  static_cast<int>(transport::EventKind::kTransition) &&
              static_cast<int>(faults::Event::Kind::kFault) ==
                  static_cast<int>(transport::EventKind::kFault) &&
              static_cast<int>(faults::Event::Kind::kInfo) ==
                  static_cast<int>(transport::EventKind::kInfo));

void FaultRun::Evaluate(const NumericTable& rec, const std::vector<double>& uncontrolled_accel,
                        const std::vector<double>& uncontrolled_disp, int every) {
  std::vector<faults::Event> events;
  events.reserve(events_.size());
  for (const transport::EventMsg& e : events_) {
    events.push_back({e.source, e.t_ns, e.t_s, static_cast<faults::Event::Kind>(e.kind), e.code,
                      e.to_mode});
  }
  std::vector<faults::PlantRow> rows;
  if (rec.rows() > 0) {
    using loop::PlantColumn;
    const loop::PlantColumns col(rec.columns, "plant/plant.csv");
    rows.reserve(rec.rows());
    for (std::size_t r = 0; r < rec.rows(); ++r) {
      rows.push_back({rec.at(r, col[PlantColumn::kT]), rec.at(r, col[PlantColumn::kTopAccel]),
                      rec.at(r, col[PlantColumn::kTopDisp]),
                      rec.at(r, col[PlantColumn::kForceCommand]),
                      static_cast<int>(rec.at(r, col[PlantColumn::kActuatorMode])),
                      rec.at(r, col[PlantColumn::kCommandValid]) > 0});
    }
  }
  const faults::Twin twin{uncontrolled_accel, uncontrolled_disp, every};
  outcomes_.clear();
  for (const Injection& i : injections_) {
    outcomes_.push_back(faults::Evaluate(i.spec, i.injected_at_s, dt_s_, events, rows, twin));
  }
}

std::vector<std::string> FaultRun::InfoCodes() const {
  std::vector<std::string> codes;
  for (const transport::EventMsg& e : events_) {
    if (e.kind == transport::EventKind::kInfo) codes.push_back(e.code);
  }
  return codes;
}

void FaultRun::WriteTransitions(JsonWriter& j) const {
  j.BeginObject("supervisor");
  j.BeginArray("transitions");
  for (const transport::EventMsg& e : events_) {
    if (e.source != "supervisor" || e.kind != transport::EventKind::kTransition) continue;
    j.BeginObject().Number("t_s", e.t_s);
    j.String("from", safety::ModeName(static_cast<safety::Mode>(e.from_mode)));
    j.String("to", safety::ModeName(static_cast<safety::Mode>(e.to_mode)));
    j.String("reason", e.code + ": " + e.detail).EndObject();
  }
  j.EndArray();
  j.EndObject();
  // The actuator guard's own transitions: its trips (command_timeout, ...) and the modes it was
  // directed to (code "directive", the supervisor's on amdtdc/actuator).
  j.BeginObject("actuator");
  j.BeginArray("transitions");
  for (const transport::EventMsg& e : events_) {
    if (e.source != "plant" || e.kind != transport::EventKind::kTransition) continue;
    j.BeginObject().Number("t_s", e.t_s);
    j.String("from", safety::ModeName(static_cast<safety::Mode>(e.from_mode)));
    j.String("to", safety::ModeName(static_cast<safety::Mode>(e.to_mode)));
    j.String("code", e.code);
    j.String("reason", e.code + ": " + e.detail).EndObject();
  }
  j.EndArray();
  j.EndObject();
  j.BeginArray("alarms");
  for (const transport::EventMsg& e : events_) {
    if (e.kind != transport::EventKind::kAlarm) continue;
    j.BeginObject().Number("t_s", e.t_s).String("source", e.source).String("code", e.code);
    j.String("detail", e.detail).EndObject();
  }
  j.EndArray();
  j.BeginArray("events");
  for (const transport::EventMsg& e : events_) {
    if (e.kind != transport::EventKind::kInfo && e.kind != transport::EventKind::kFault) continue;
    j.BeginObject().Number("t_s", e.t_s).String("source", e.source).String("code", e.code);
    j.String("detail", e.detail).EndObject();
  }
  j.EndArray();
}

void FaultRun::WriteFaults(JsonWriter& j) const {
  j.BeginArray("faults");
  for (const FaultOutcome& o : outcomes_) {
    j.BeginObject().String("spec", o.spec).Number("injected_at_s", o.injected_at_s);
    j.Number("detected_at_s", o.detected_at_s).String("detected_by", o.detected_by);
    j.BeginArray("unrelated_events");
    for (const std::string& u : o.unrelated) j.String({}, u);
    j.EndArray();
    j.Integer("safe_transitions", o.safe_transitions);
    j.Number("recovered_at_s", o.recovered_at_s).Number("max_force_step_n", o.max_force_step_n);
    j.String("mode_reached", o.mode_reached);
    j.String("mode_at_injection", o.mode_at_injection);
    j.Number("actuator_safe_at_s", o.actuator_safe_at_s);
    j.Number("last_valid_command_s", o.last_valid_command_s);
    j.Number("supervisor_safe_at_s", o.supervisor_safe_at_s);
    j.Number("takeover_at_s", o.takeover_at_s);
    j.Number("peak_force_after_n", o.peak_force_after_n);
    j.Number("peak_accel_after_mps2", o.peak_accel_after_mps2);
    j.Number("uncontrolled_envelope_mps2", o.uncontrolled_envelope_mps2);
    j.Number("peak_disp_after_m", o.peak_disp_after_m);
    j.Number("uncontrolled_disp_envelope_m", o.uncontrolled_disp_envelope_m);
    j.Integer("non_finite_forces", o.non_finite_forces);
    j.EndObject();
  }
  j.EndArray();
}

void FaultRun::WriteJson(JsonWriter& j, const NumericTable& rec,
                         const std::vector<double>& uncontrolled_accel,
                         const std::vector<double>& uncontrolled_disp, int every,
                         double force_limit_n) {
  Evaluate(rec, uncontrolled_accel, uncontrolled_disp, every);
  j.Number("force_limit_n", std::isfinite(force_limit_n) ? force_limit_n : -1.0);
  WriteTransitions(j);
  WriteFaults(j);
}

int FaultRun::WritePlantLostSummary(const std::filesystem::path& dir, const std::string& mode,
                                    int domain) {
  Evaluate(NumericTable{}, {});
  JsonWriter j;
  j.BeginObject();
  j.Bool("completed", false);
  j.String("stopped_because", "amdtdc-plant was killed by an injected fault: the building's "
                              "record ends there, the other services held");
  j.String("mode", mode).Integer("domain", domain);
  WriteTransitions(j);
  WriteFaults(j);
  j.EndObject();
  std::ofstream out(dir / "summary.json");
  out << j.str() << "\n";
  PrintTable();
  std::printf("the plant was killed: no building results; wrote %s/summary.json\n",
              dir.string().c_str());
  return 0;
}

void FaultRun::PrintTable() const {
  if (outcomes_.empty()) return;
  std::printf("\n%-28s %9s %9s %-32s %-9s %9s %12s\n", "fault", "at s", "detect s", "by",
              "mode", "recov s", "max step N");
  for (const FaultOutcome& o : outcomes_) {
    std::printf("%-28s %9.3f %9.3f %-32s %-9s %9.3f %12.1f\n", o.spec.c_str(), o.injected_at_s,
                o.detected_at_s, o.detected_by.c_str(), o.mode_reached.c_str(), o.recovered_at_s,
                o.max_force_step_n);
  }
}

}  // namespace amdtdc::cli
