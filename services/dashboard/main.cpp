// amdtdc-dashboard: the supervisory dashboard of a running system (docs/dashboard.md). One DDS
// participant reads the loop, status and event topics (one reader each, shared by every client)
// and serves the page and the Foxglove WebSocket protocol on one port.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/service/service.hpp"
#include "dashboard_service.hpp"

int main(int argc, char** argv) {
  using namespace amdtdc;
  dashboard_service::Options o;
  CLI::App app{"amdtdc-dashboard: the supervisory dashboard of a running amdtdc system"};
  app.add_option("--domain", o.domain, "DDS domain of the system")->check(CLI::Range(0, 232));
  app.add_option("--listen", o.listen, "HOST:PORT to serve on")->capture_default_str();
  app.add_option("--users", o.users, "operators file (amdtdc dashboard-user add)");
  app.add_option("--tls-cert", o.tls_cert, "TLS certificate (PEM): serve HTTPS/WSS");
  app.add_option("--tls-key", o.tls_key, "TLS private key (PEM)");
  app.add_option("--view", o.view, "who may watch without logging in")
      ->check(CLI::IsMember({"open", "localhost", "login"}))
      ->capture_default_str();
  app.add_option("--allow-origin", o.allowed_origins,
                 "another origin allowed to post and connect, e.g. https://scada.example");
  app.add_option("--web-root", o.web_root, "the page's directory (default: web/ of this build)");
  app.add_option("--qos", o.qos_file, "Fast DDS QoS profiles file");
  app.add_option("--ctl-timeout", o.ctl_timeout_s, "seconds an action waits for the supervisor")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  std::string site_file, host;
  auto* site = app.add_option("--site", site_file, "site file: run as one host of a deployment");
  app.add_option("--host", host, "this host's name in the site file")->needs(site);
  site->needs("--host");
  app.add_flag("--exit-on-stop", o.exit_on_stop,
               "exit with the run when a launcher sends STOP (amdtdc launch --dashboard)");
  CLI11_PARSE(app, argc, argv);
  if (o.tls_cert.empty() != o.tls_key.empty()) {
    std::fprintf(stderr, "amdtdc-dashboard: error: --tls-cert and --tls-key go together\n");
    return 2;
  }

  service::ServiceOptions as_service;
  as_service.name = "dashboard";
  as_service.site = site_file;
  as_service.host = host;
  return service::RunService(as_service, [&] {
    if (!site_file.empty()) {
      const transport::ParticipantOptions p =
          service::ParticipantFor(as_service, "amdtdc-dashboard");
      o.domain = p.domain;
      o.network = p.network;
      o.security = p.security;
    }
    // The DDS side (the readers' receive threads and the intake loop) at SCHED_FIFO below the
    // loop services (60): at normal priority the FIFO loop starved it in lockstep until its
    // socket buffers overflowed and three samples in four never arrived. Its readers are best
    // effort, so it can never slow a loop writer down; the web server's threads run at normal
    // priority (DashboardService::Run).
    if (const auto r = rt::EnableRealtime(dashboard_service::kIntakePriority);
        !r.warnings.empty()) {
      spdlog::warn("{}", r.warnings);
    }
    dashboard_service::DashboardService service(o);
    return service.Run();
  });
}
