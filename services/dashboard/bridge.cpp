#include "bridge.hpp"

#include <nlohmann/json.hpp>

#include <functional>

#include "amdtdc/safety/modes.hpp"

namespace amdtdc::dashboard_service {
namespace {

using nlohmann::json;

const char* ModeName(std::uint8_t m) {
  return m <= static_cast<std::uint8_t>(safety::Mode::kSafe)
             ? safety::ModeName(static_cast<safety::Mode>(m))
             : "UNKNOWN";
}

/// A JSON Schema of a whole-message channel: an object with these properties, each a type and
/// a description (units in brackets).
std::string ObjectSchema(const std::string& title,
                         const std::vector<std::array<const char*, 3>>& properties) {
  json props = json::object();
  for (const auto& [name, type, description] : properties) {
    props[name] = {{"type", type}, {"description", description}};
  }
  return json{{"$schema", "https://json-schema.org/draft/2020-12/schema"},
              {"title", title},
              {"type", "object"},
              {"properties", props}}
      .dump();
}

std::string StatusSchema() {
  return ObjectSchema(
      "amdtdc/status",
      {{"t_ns", "integer", "when the supervisor wrote it [ns, its host's CLOCK_MONOTONIC]"},
       {"seq", "integer", "status sequence number"},
       {"mode", "string", "system mode: STANDBY, ACTIVE, DEGRADED or SAFE"},
       {"k", "integer", "last plant sample seen [periods]"},
       {"t_s", "number", "simulated time of that sample [s]"},
       {"top_accel_mps2", "number", "last top-floor acceleration [m/s^2]"},
       {"force_n", "number", "force acting now [N]"},
       {"late_commands", "integer", "commands that came after their period"},
       {"lost_commands", "integer", "commands that never came"},
       {"deadline_missed", "integer", "periods without a sample on the plant's input"},
       {"latency_p50_us", "number", "output k published -> command k received, median [us]"},
       {"latency_p99_us", "number", "same, 99th percentile [us]"},
       {"latency_max_us", "number", "same, maximum [us]"},
       {"services", "array", "per service: service, pid, state, alive, heartbeat_age_s, k, "
                             "rejected, deadline_missed"},
       {"mode_reason", "string", "why the system is in this mode"},
       {"mode_since_s", "number", "simulated time of the last transition [s]"},
       {"alarms", "array", "alarm codes active now"}});
}

std::string HeartbeatSchema() {
  return ObjectSchema(
      "amdtdc/heartbeat",
      {{"service", "string", "service name"},
       {"host", "string", "host it runs on"},
       {"pid", "integer", "process id"},
       {"seq", "integer", "heartbeat number (10 per second)"},
       {"state", "string", "starting, ready, running, finished or failed"},
       {"detail", "string", "what has not matched yet, or why it failed"},
       {"k", "integer", "last sample handled [periods]"},
       {"samples_in", "integer", "samples received"},
       {"samples_out", "integer", "samples published"},
       {"rejected", "integer", "malformed or invalid samples received"},
       {"late", "integer", "plant: commands after their period"},
       {"lost", "integer", "plant: commands that never came"},
       {"deadline_missed", "integer", "periods without a sample on the main input"},
       {"overruns", "integer", "plant: schedule slips after a stall of the host"},
       {"latency_p50_us", "number", "plant: loop latency, median [us]"},
       {"latency_p99_us", "number", "plant: loop latency, 99th percentile [us]"},
       {"mode", "string", "plant: the actuator's mode; supervisor: the system's"},
       {"latched", "boolean", "plant: the actuator's SAFE is latched"},
       {"age_s", "number", "seconds since the dashboard received it (0: just now)"}});
}

std::string EventSchema() {
  return ObjectSchema(
      "amdtdc/event",
      {{"source", "string", "the service that raised it"},
       {"seq", "integer", "its sequence number at the source"},
       {"k", "integer", "sample number when it happened [periods]"},
       {"t_s", "number", "simulated time when it happened [s]"},
       {"kind", "string", "alarm, transition, fault or info"},
       {"code", "string", "e.g. command_timeout, operator_action"},
       {"from_mode", "string", "transition: the mode left"},
       {"to_mode", "string", "transition: the mode taken"},
       {"value", "number", "the offending value, if any"},
       {"detail", "string", "one line for an operator"}});
}

/// Non-finite numbers have no JSON form: null.
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

const std::vector<std::string>& PlantOutputFields() {
  static const std::vector<std::string> f{"t_s",     "k",          "accel_mps2",
                                          "twin_accel_mps2", "applied_force_n",
                                          "stroke_m", "disp_m",    "vel_mps",
                                          "actuator_mode"};
  return f;
}

const std::vector<std::string>& MeasurementFields() {
  static const std::vector<std::string> f{"k",      "accel_mps2",      "disp_m",
                                          "vel_mps", "applied_force_n", "quality"};
  return f;
}

const std::vector<std::string>& CommandFields() {
  static const std::vector<std::string> f{"k", "force_n", "mode", "source"};
  return f;
}

std::vector<dashboard::Channel> Channels() {
  auto window = [](Channel id, const char* topic, const char* type,
                   const std::vector<std::string>& fields) {
    return dashboard::Channel{id, topic, "json", type,
                              dashboard::WindowJsonSchema(fields, topic), "jsonschema"};
  };
  return {window(kPlantOutput, transport::kPlantOutputTopic, "amdtdc::idl::PlantOutput window",
                 PlantOutputFields()),
          window(kMeasurement, transport::kMeasurementTopic, "amdtdc::idl::Measurement window",
                 MeasurementFields()),
          window(kCommand, transport::kCommandTopic, "amdtdc::idl::Command window",
                 CommandFields()),
          {kStatus, transport::kStatusTopic, "json", "amdtdc::idl::Status", StatusSchema(),
           "jsonschema"},
          {kHeartbeat, transport::kHeartbeatTopic, "json", "amdtdc::idl::Heartbeat",
           HeartbeatSchema(), "jsonschema"},
          {kEvent, transport::kEventTopic, "json", "amdtdc::idl::Event", EventSchema(),
           "jsonschema"}};
}

std::string StatusJson(const transport::StatusMsg& m) {
  json services = json::array();
  for (const auto& h : m.services) {
    services.push_back({{"service", h.service},
                        {"pid", h.pid},
                        {"state", transport::ServiceStateName(h.state)},
                        {"alive", h.alive},
                        {"heartbeat_age_s", Num(h.heartbeat_age_s)},
                        {"k", h.k},
                        {"rejected", h.rejected},
                        {"deadline_missed", h.deadline_missed}});
  }
  return json{{"t_ns", m.t_ns},
              {"seq", m.seq},
              {"mode", ModeName(m.mode)},
              {"k", m.k},
              {"t_s", Num(m.t_s)},
              {"top_accel_mps2", Num(m.top_accel_mps2)},
              {"force_n", Num(m.force_n)},
              {"late_commands", m.late_commands},
              {"lost_commands", m.lost_commands},
              {"deadline_missed", m.deadline_missed},
              {"latency_p50_us", Num(m.latency_p50_us)},
              {"latency_p99_us", Num(m.latency_p99_us)},
              {"latency_max_us", Num(m.latency_max_us)},
              {"services", services},
              {"mode_reason", m.mode_reason},
              {"mode_since_s", Num(m.mode_since_s)},
              {"alarms", m.alarms}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string HeartbeatJson(const transport::HeartbeatMsg& m, double age_s) {
  return json{{"service", m.service},
              {"host", m.host},
              {"pid", m.pid},
              {"seq", m.seq},
              {"state", transport::ServiceStateName(m.state)},
              {"detail", m.detail},
              {"k", m.k},
              {"samples_in", m.samples_in},
              {"samples_out", m.samples_out},
              {"rejected", m.rejected},
              {"late", m.late},
              {"lost", m.lost},
              {"deadline_missed", m.deadline_missed},
              {"overruns", m.overruns},
              {"latency_p50_us", Num(m.latency_p50_us)},
              {"latency_p99_us", Num(m.latency_p99_us)},
              {"mode", ModeName(m.mode)},
              {"latched", m.latched},
              {"age_s", Num(age_s)}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string EventJson(const transport::EventMsg& m) {
  const bool transition = m.kind == transport::EventKind::kTransition;
  return json{{"source", m.source},
              {"seq", m.seq},
              {"k", m.k},
              {"t_s", Num(m.t_s)},
              {"kind", transport::EventKindName(m.kind)},
              {"code", m.code},
              {"from_mode", transition ? json(ModeName(m.from_mode)) : json(nullptr)},
              {"to_mode", transition ? json(ModeName(m.to_mode)) : json(nullptr)},
              {"value", Num(m.value)},
              {"detail", m.detail}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

Bridge::Bridge(Sink& sink, std::int64_t interval_ns)
    : sink_(sink),
      loops_{Loop{kPlantOutput, dashboard::Decimator(PlantOutputFields(), interval_ns)},
             Loop{kMeasurement, dashboard::Decimator(MeasurementFields(), interval_ns)},
             Loop{kCommand, dashboard::Decimator(CommandFields(), interval_ns)}} {}

void Bridge::Heard(const char* topic, std::int64_t mono_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  heard_ns_[topic] = mono_ns;
}

void Bridge::Emit(Loop& loop, Arrival at) {
  ++loop.sent;
  if (!sink_.Subscribed(loop.channel)) return;
  // Stamped with the wall-clock time of the window's last sample, not of the one that closed it.
  const dashboard::Window& w = loop.decimator.window();
  sink_.Publish(loop.channel, dashboard::FrameClass::kStream, 0,
                static_cast<std::uint64_t>(at.wall_ns - (at.mono_ns - w.t_last_ns)),
                dashboard::EncodeWindowPayload(loop.decimator.field_names(),
                                               loop.decimator.window()));
}

void Bridge::Feed(Loop& loop, std::span<const double> values, Arrival at) {
  if (loop.decimator.Add(at.mono_ns, values)) Emit(loop, at);
}

void Bridge::OnPlantOutput(const transport::PlantOutputMsg& m, Arrival at) {
  // A k that goes back is a new run (or a replay), not a gap.
  if (plant_last_k_ && m.k > *plant_last_k_ + 1) plant_missed_ += m.k - *plant_last_k_ - 1;
  plant_last_k_ = m.k;
  const double v[] = {m.t_s,         static_cast<double>(m.k), m.accel_mps2,
                      m.twin_accel_mps2, m.applied_force_n,   m.stroke_m,
                      m.disp_m,      m.vel_mps,                static_cast<double>(m.actuator_mode)};
  Feed(loops_[0], v, at);
  Heard(transport::kPlantOutputTopic, at.mono_ns);
}

void Bridge::OnMeasurement(const transport::MeasurementMsg& m, Arrival at) {
  const double v[] = {static_cast<double>(m.k), m.accel_mps2,       m.disp_m,
                      m.vel_mps,                m.applied_force_n, static_cast<double>(m.quality)};
  Feed(loops_[1], v, at);
  Heard(transport::kMeasurementTopic, at.mono_ns);
}

void Bridge::OnCommand(const transport::CommandMsg& m, Arrival at) {
  const double v[] = {static_cast<double>(m.k), m.force_n, static_cast<double>(m.mode),
                      static_cast<double>(m.source)};
  Feed(loops_[2], v, at);
  Heard(transport::kCommandTopic, at.mono_ns);
}

void Bridge::OnStatus(const transport::StatusMsg& m, Arrival at) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    status_ = std::make_pair(m, at.mono_ns);
    heard_ns_[transport::kStatusTopic] = at.mono_ns;
  }
  if (sink_.Subscribed(kStatus)) {
    sink_.Publish(kStatus, dashboard::FrameClass::kState, 0,
                  static_cast<std::uint64_t>(at.wall_ns), StatusJson(m));
  }
}

void Bridge::OnHeartbeat(const transport::HeartbeatMsg& m, Arrival at) {
  Heard(transport::kHeartbeatTopic, at.mono_ns);
  if (!sink_.Subscribed(kHeartbeat)) return;
  sink_.Publish(kHeartbeat, dashboard::FrameClass::kState, std::hash<std::string>{}(m.service),
                static_cast<std::uint64_t>(at.wall_ns), HeartbeatJson(m, 0.0));
}

void Bridge::OnEvent(const transport::EventMsg& m, Arrival at) {
  Heard(transport::kEventTopic, at.mono_ns);
  if (!sink_.Subscribed(kEvent)) return;
  sink_.Publish(kEvent, dashboard::FrameClass::kStream, 0, static_cast<std::uint64_t>(at.wall_ns),
                EventJson(m));
}

void Bridge::Poll(Arrival now) {
  for (Loop& loop : loops_) {
    if (loop.decimator.Poll(now.mono_ns)) Emit(loop, now);
  }
}

std::optional<std::pair<transport::StatusMsg, std::int64_t>> Bridge::LastStatus() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

std::map<std::string, double> Bridge::Ages(std::int64_t now_mono_ns) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, double> ages;
  for (const auto& [topic, t] : heard_ns_) ages[topic] = static_cast<double>(now_mono_ns - t) * 1e-9;
  return ages;
}

std::uint64_t Bridge::windows_sent(Channel c) const {
  for (const Loop& loop : loops_) {
    if (loop.channel == c) return loop.sent;
  }
  return 0;
}

}  // namespace amdtdc::dashboard_service
