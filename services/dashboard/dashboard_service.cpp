#include "dashboard_service.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/safety/modes.hpp"
#include "amdtdc/service/service.hpp"

namespace amdtdc::dashboard_service {
namespace {

std::int64_t WallNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Arrival Now() { return {rt::MonotonicNs(), WallNs()}; }

std::string SessionId() { return std::to_string(WallNs()); }

}  // namespace

std::pair<std::string, std::uint16_t> ParseListen(const std::string& listen) {
  const auto colon = listen.rfind(':');
  const auto bad = [&](const std::string& why) {
    return InputError("--listen " + listen + ": " + why +
                      " (expected HOST:PORT, e.g. 127.0.0.1:8080, 0.0.0.0:8080 or [::1]:8080)");
  };
  if (colon == std::string::npos || colon == 0) throw bad("no port");
  std::string host = listen.substr(0, colon);
  if (host.front() == '[') {
    if (host.back() != ']') throw bad("an IPv6 address must be in brackets");
    host = host.substr(1, host.size() - 2);
  }
  const std::string port = listen.substr(colon + 1);
  if (port.empty() || port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(port) > 65535) {
    throw bad("port '" + port + "' is not a number in 0..65535");
  }
  return {host, static_cast<std::uint16_t>(std::stoi(port))};
}

std::filesystem::path DefaultWebRoot() {
  std::error_code ec;
  std::vector<std::filesystem::path> candidates;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path() / ".." / ".." / "web");
  candidates.emplace_back(AMDTDC_WEB_SOURCE_DIR);
  for (const auto& c : candidates) {
    if (std::filesystem::is_regular_file(c / "index.html", ec)) {
      return std::filesystem::weakly_canonical(c, ec);
    }
  }
  throw InputError("the dashboard's page (web/index.html) was not found next to this executable "
                   "or in the source tree: pass --web-root DIR");
}

/// The server as the bridge's sink; used only by the thread that runs the service.
class DashboardService::ServerSink : public Sink {
 public:
  void Publish(dashboard::ChannelId channel, dashboard::FrameClass kind, std::uint64_t key,
               std::uint64_t timestamp_ns, const std::string& payload) override {
    if (server != nullptr) server->Publish(channel, kind, key, timestamp_ns, payload);
  }
  bool Subscribed(dashboard::ChannelId channel) const override {
    return server != nullptr && server->Subscribed(channel);
  }
  dashboard::Server* server = nullptr;  ///< while serving
};

namespace {
transport::ParticipantOptions ParticipantOptionsOf(const Options& o) {
  transport::ParticipantOptions p(o.domain, "amdtdc-dashboard", o.qos_file);
  p.network = o.network;
  p.security = o.security;
  return p;
}
}  // namespace

DashboardService::DashboardService(Options options)
    : options_(std::move(options)),
      participant_(ParticipantOptionsOf(options_)),
      outputs_(participant_.MakeReader<transport::PlantOutputMsg>(
          transport::kPlantOutputTopic, transport::profile::kRecorderLoopReader)),
      measurements_(participant_.MakeReader<transport::MeasurementMsg>(
          transport::kMeasurementTopic, transport::profile::kRecorderLoopReader)),
      commands_(participant_.MakeReader<transport::CommandMsg>(
          transport::kCommandTopic, transport::profile::kRecorderLoopReader)),
      statuses_(participant_.MakeReader<transport::StatusMsg>(transport::kStatusTopic,
                                                              transport::profile::kStatusReader)),
      heartbeats_(participant_.MakeReader<transport::HeartbeatMsg>(
          transport::kHeartbeatTopic, transport::profile::kStatusReader)),
      events_(participant_.MakeReader<transport::EventMsg>(transport::kEventTopic,
                                                           transport::profile::kEventReader)),
      directives_(participant_.MakeWriter<transport::DirectiveMsg>(
          transport::kDirectiveTopic, transport::profile::kDirectiveWriter)),
      event_writer_(participant_.MakeWriter<transport::EventMsg>(
          transport::kEventTopic, transport::profile::kEventWriter)),
      started_ns_(rt::MonotonicNs()) {
  if (options_.exit_on_stop) {
    run_directives_ = participant_.MakeReader<transport::DirectiveMsg>(
        transport::kDirectiveTopic, transport::profile::kDirectiveReader);
  }
}

DashboardService::~DashboardService() {
  if (server_) server_->Stop();
}

void DashboardService::Pump() {
  // One pass over every reader; the plant output drives the pace (1 kHz), the rest is taken as
  // it comes. Nothing here waits on a client: the server queues per client.
  Arrival at = Now();
  transport::PlantOutputMsg out;
  while (outputs_->Take(out)) bridge_->OnPlantOutput(out, at = Now());
  transport::MeasurementMsg meas;
  while (measurements_->Take(meas)) bridge_->OnMeasurement(meas, at = Now());
  transport::CommandMsg cmd;
  while (commands_->Take(cmd)) bridge_->OnCommand(cmd, at = Now());
  transport::HeartbeatMsg hb;
  while (heartbeats_->Take(hb)) bridge_->OnHeartbeat(hb, at = Now());
  transport::StatusMsg st;
  bool status = false;
  while (statuses_->Take(st)) {
    bridge_->OnStatus(st, at = Now());
    status = true;
  }
  transport::EventMsg ev;
  bool refused = false;
  std::string refusal;
  while (events_->Take(ev)) {
    bridge_->OnEvent(ev, at = Now());
    if (ev.source == "supervisor" && ev.code == "request_refused") {
      refused = true;
      refusal = ev.detail;
    }
  }
  if (status || refused) {
    std::lock_guard<std::mutex> lock(ctl_mutex_);
    if (status) {
      ++statuses_seen_;
      last_mode_ = st.mode;
      last_reason_ = st.mode_reason;
    }
    if (refused) {
      ++refusals_seen_;
      last_refusal_ = refusal;
    }
    ctl_wake_.notify_all();
  }
  bridge_->Poll(Now());
}

dashboard::CtlReply DashboardService::Request(const std::string& action, const std::string& user) {
  using Outcome = dashboard::CtlReply::Outcome;
  transport::DirectiveMsg d;
  d.kind = action == "arm"    ? transport::DirectiveKind::kArm
           : action == "safe" ? transport::DirectiveKind::kSafe
                              : transport::DirectiveKind::kResume;
  const safety::Mode want = action == "safe" ? safety::Mode::kSafe : safety::Mode::kActive;
  const auto status = bridge_->LastStatus();
  if (!status || rt::MonotonicNs() - status->second > 2'000'000'000) {
    return {Outcome::kNoSupervisor, "",
            "no supervisor status on domain " + std::to_string(options_.domain) +
                " for 2 s: is amdtdc-supervisor running?"};
  }
  std::unique_lock<std::mutex> lock(ctl_mutex_);
  d.seq = ++directive_seq_;
  d.t_ns = rt::MonotonicNs();
  d.target = "supervisor";
  d.reason = "dashboard: " + user + ": " + action;
  const std::uint64_t statuses_before = statuses_seen_, refusals_before = refusals_seen_;
  lock.unlock();
  if (!directives_->Write(d)) {
    return {Outcome::kNoSupervisor, "", "the directive could not be written"};
  }
  transport::EventMsg e;
  e.source = "dashboard";
  e.t_ns = d.t_ns;
  e.k = status->first.k;
  e.t_s = status->first.t_s;
  e.kind = transport::EventKind::kInfo;
  e.code = "operator_action";
  e.detail = user + " asked for " + action + " from the dashboard";
  lock.lock();
  e.seq = ++event_seq_;
  lock.unlock();
  event_writer_->Write(e);
  spdlog::info("{}: {}", user, action);

  lock.lock();
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(options_.ctl_timeout_s);
  const bool done = ctl_wake_.wait_until(lock, deadline, [&] {
    return refusals_seen_ > refusals_before ||
           (statuses_seen_ > statuses_before && last_mode_ == static_cast<std::uint8_t>(want));
  });
  if (!done) {
    return {Outcome::kTimeout, safety::ModeName(static_cast<safety::Mode>(last_mode_)),
            "the supervisor did not reach " + std::string(safety::ModeName(want)) + " within " +
                std::to_string(options_.ctl_timeout_s) + " s (mode " +
                safety::ModeName(static_cast<safety::Mode>(last_mode_)) + ": " + last_reason_ + ")"};
  }
  if (refusals_seen_ > refusals_before) {
    return {Outcome::kRefused, safety::ModeName(static_cast<safety::Mode>(last_mode_)),
            last_refusal_};
  }
  return {Outcome::kDone, safety::ModeName(want), last_reason_};
}

std::string DashboardService::HealthJson() const {
  const std::int64_t now = rt::MonotonicNs();
  nlohmann::json j;
  j["service"] = "amdtdc-dashboard";
  j["state"] = "serving";
  j["domain"] = options_.domain;
  j["uptime_s"] = static_cast<double>(now - started_ns_) * 1e-9;
  const auto status = bridge_ ? bridge_->LastStatus() : std::nullopt;
  if (status && now - status->second < 2'000'000'000) {
    j["supervisor_mode"] = safety::ModeName(static_cast<safety::Mode>(status->first.mode));
  } else {
    j["supervisor_mode"] = nullptr;
  }
  nlohmann::json ages = nlohmann::json::object();
  if (bridge_) {
    for (const auto& [topic, age] : bridge_->Ages(now)) ages[topic] = age;
  }
  j["topic_age_s"] = ages;
  const dashboard::ServerStats s = server_ ? server_->stats() : dashboard::ServerStats{};
  j["clients"] = s.clients;
  j["connections"] = s.connections;
  j["frames_sent"] = s.frames_sent;
  j["frames_dropped"] = s.frames_dropped;
  j["client_errors"] = s.client_errors;
  j["windows_sent"] = bridge_ ? bridge_->windows_sent(kPlantOutput) : 0;
  j["plant_samples_missed"] = bridge_ ? bridge_->plant_samples_missed() : 0;
  return j.dump();
}

int DashboardService::Run() {
  sink_ = std::make_unique<ServerSink>();
  bridge_ = std::make_unique<Bridge>(*sink_);

  dashboard::HttpApiConfig api;
  const auto view = dashboard::ParseViewPolicy(options_.view);
  if (!view) throw InputError("--view " + options_.view + ": expected open, localhost or login");
  api.view = *view;
  api.web_root = options_.web_root.empty() ? DefaultWebRoot() : options_.web_root;
  api.vendor_root = api.web_root / "node_modules" / "uplot" / "dist";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(api.vendor_root / "uPlot.esm.js", ec)) {
    throw InputError(api.vendor_root.string() +
                     "/uPlot.esm.js not found: run deploy/setup.sh (it installs the page's "
                     "packages with npm ci in web/)");
  }
  api.allowed_origins = options_.allowed_origins;
  if (!options_.users.empty()) api.users = dashboard::UsersFile::Load(options_.users);
  api_ = std::make_unique<dashboard::HttpApi>(std::move(api), *this, *this,
                                              [] { return rt::MonotonicNs(); });

  dashboard::ServerConfig sc;
  std::tie(sc.host, sc.port) = ParseListen(options_.listen);
  sc.tls_cert = options_.tls_cert;
  sc.tls_key = options_.tls_key;
  dashboard::ServerInfo info;
  info.name = "amdtdc-dashboard (domain " + std::to_string(options_.domain) + ")";
  info.session_id = SessionId();
  server_ = std::make_unique<dashboard::Server>(sc, *api_, info, Channels());
  // The server's threads (clients, password hashing) at normal priority, the intake back at
  // kIntakePriority.
  rt::UseNormalScheduling();
  server_->Start();
  rt::EnableRealtime(kIntakePriority);
  sink_->server = server_.get();
  spdlog::info("serving {}://{}:{} (domain {}, view {})", sc.tls_cert.empty() ? "http" : "https",
               sc.host, server_->port(), options_.domain, options_.view);

  // Every 5 ms, not on every sample: the readers hold 4 s of the loop, and a wake-up per
  // sample (3 kHz) cost this process a third more CPU on a 2-core host the loop shares.
  // Under systemd: READY once serving, the watchdog fed from this loop.
  service::SystemdNotice systemd;
  const std::string serving = "serving on port " + std::to_string(server_->port());
  for (std::int64_t next = rt::MonotonicNs(); !service::StopRequested();) {
    rt::SleepUntilNs(next += kPumpPeriodNs);
    Pump();
    systemd.Tick(rt::MonotonicNs(), true, rt::MonotonicNs(), serving);
    if (run_directives_ && service::StopDirected(*run_directives_, "dashboard")) break;
  }
  systemd.Stopping();
  sink_->server = nullptr;
  server_->Stop();
  spdlog::info("stopped");
  return 0;
}

}  // namespace amdtdc::dashboard_service
