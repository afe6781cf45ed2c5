#pragma once

// amdtdc-dashboard's DDS side: one participant with one reader per topic (shared by every
// client), the Bridge feeding the server, and the operators' path to the supervisor (the
// directive topic, as `amdtdc ctl` takes it).

#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "amdtdc/dashboard/http_api.hpp"
#include "amdtdc/dashboard/server.hpp"
#include "amdtdc/transport/participant.hpp"
#include "bridge.hpp"

namespace amdtdc::dashboard_service {

/// SCHED_FIFO priority of the DDS intake: below the loop services' 60, above normal threads.
inline constexpr int kIntakePriority = 50;
/// How often the intake takes what the readers hold (a 20 ms window gets four looks).
inline constexpr std::int64_t kPumpPeriodNs = 5'000'000;

struct Options {
  int domain = 0;
  std::string listen = "127.0.0.1:8080";  ///< HOST:PORT (IPv6: [ADDR]:PORT)
  std::filesystem::path users;            ///< users file; empty: nobody can log in
  std::filesystem::path tls_cert, tls_key;
  std::string view = "localhost";         ///< open | localhost | login
  std::vector<std::string> allowed_origins;
  std::filesystem::path web_root;         ///< empty: web/ of this installation
  std::string qos_file;
  /// In a site (--site, --host): discovery, binding and identity (service::ParticipantFor).
  transport::NetworkOptions network;
  transport::SecurityOptions security;
  double ctl_timeout_s = 3.0;             ///< how long an action waits for the supervisor
  bool exit_on_stop = false;              ///< leave with the run (a launcher's STOP directive)
};

/// Splits HOST:PORT (or [V6]:PORT). Throws InputError naming `--listen` and the fix.
std::pair<std::string, std::uint16_t> ParseListen(const std::string& listen);
/// web/ next to the executable (build/bin/../../web) or in the source tree. Throws InputError
/// when its uPlot (web/node_modules, installed by deploy/setup.sh's npm ci) is missing.
std::filesystem::path DefaultWebRoot();

class DashboardService : public dashboard::ControlPort, public dashboard::HealthSource {
 public:
  explicit DashboardService(Options options);
  ~DashboardService() override;

  /// Serves until SIGINT/SIGTERM. Returns the exit code.
  int Run();

  dashboard::CtlReply Request(const std::string& action, const std::string& user) override;
  std::string HealthJson() const override;

 private:
  void Pump();

  Options options_;
  transport::Participant participant_;
  std::unique_ptr<transport::Reader<transport::PlantOutputMsg>> outputs_;
  std::unique_ptr<transport::Reader<transport::MeasurementMsg>> measurements_;
  std::unique_ptr<transport::Reader<transport::CommandMsg>> commands_;
  std::unique_ptr<transport::Reader<transport::StatusMsg>> statuses_;
  std::unique_ptr<transport::Reader<transport::HeartbeatMsg>> heartbeats_;
  std::unique_ptr<transport::Reader<transport::EventMsg>> events_;
  std::unique_ptr<transport::Writer<transport::DirectiveMsg>> directives_;
  std::unique_ptr<transport::Reader<transport::DirectiveMsg>> run_directives_;  ///< exit_on_stop
  std::unique_ptr<transport::Writer<transport::EventMsg>> event_writer_;

  class ServerSink;
  std::unique_ptr<ServerSink> sink_;
  std::unique_ptr<Bridge> bridge_;
  std::unique_ptr<dashboard::HttpApi> api_;
  std::unique_ptr<dashboard::Server> server_;
  std::int64_t started_ns_ = 0;

  // The control path: the pump thread reports statuses and refusals, Request() waits on them.
  mutable std::mutex ctl_mutex_;
  std::condition_variable ctl_wake_;
  std::uint64_t statuses_seen_ = 0;
  std::uint8_t last_mode_ = 0;
  std::string last_reason_;
  std::uint64_t refusals_seen_ = 0;
  std::string last_refusal_;
  std::uint64_t directive_seq_ = 0;
  std::uint64_t event_seq_ = 0;
};

}  // namespace amdtdc::dashboard_service
