// amdtdc site check | run | install (docs/deploy.md).
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/config/scenario.hpp"
#include "amdtdc/security/keystore.hpp"
#include "amdtdc/security/policy.hpp"
#include "amdtdc/service/service.hpp"
#include "amdtdc/service/site_participant.hpp"
#include "amdtdc/sim/setup.hpp"
#include "amdtdc/site/coordinator.hpp"
#include "amdtdc/site/install.hpp"
#include "amdtdc/site/site.hpp"
#include "amdtdc/transport/participant.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_stop_signal{0};
void OnStopSignal(int s) { g_stop_signal.store(s); }

site::Coordinator::Phase PhaseOf(transport::ServiceState s) {
  using P = site::Coordinator::Phase;
  switch (s) {
    case transport::ServiceState::kStarting: return P::kStarting;
    case transport::ServiceState::kReady: return P::kWaiting;
    case transport::ServiceState::kRunning: return P::kRunning;
    case transport::ServiceState::kFinished: return P::kFinished;
    case transport::ServiceState::kFailed: return P::kFailed;
  }
  return P::kFailed;
}

/// The services the coordinator waits for: every one with a heartbeat (the dashboard has
/// none: it only watches).
std::vector<std::string> CoordinatedServices(const site::Site& s) {
  std::vector<std::string> out;
  for (const std::string& x : s.Services()) {
    if (x != "dashboard") out.push_back(x);
  }
  return out;
}

fs::path ThisExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::trunc);
  out << text;
  if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write it");
}

void CopyInto(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  std::error_code ec;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error("copying " + from.string() + " to " + to.string() + ": " +
                                   ec.message());
}

/// A file the scenario names, copied to the same place relative to the installed scenario.
void CopyScenarioFile(const config::Scenario& sc, const fs::path& file, const char* key,
                      const fs::path& etc) {
  if (file.empty()) return;
  const fs::path rel = fs::relative(file, sc.file.parent_path());
  if (rel.empty() || *rel.begin() == "..") {
    throw InputError(std::string(key) + " " + file.string() + " of " + sc.file.string() +
                     ": outside the scenario's folder; put it beside the scenario so that the "
                     "install can copy both");
  }
  CopyInto(file, etc / rel);
}

}  // namespace

int SiteCheck(const SiteOptions& o) {
  const site::Site s = site::LoadSite(o.file);
  if (!o.host.empty()) site::RequireLocalAddress(s, site::RequireHost(s, o.host));
  if (o.json) {
    nlohmann::json j = {{"file", s.file.string()},
                        {"domain", s.domain},
                        {"keystore", s.keystore.string()},
                        {"coordinator", s.Coordinator().name},
                        {"hosts", nlohmann::json::array()}};
    for (const site::Host& h : s.hosts) {
      j["hosts"].push_back({{"name", h.name}, {"address", h.address}, {"services", h.services}});
    }
    std::printf("%s\n", j.dump(1).c_str());
    return 0;
  }
  std::printf("%s: domain %d, %zu hosts, %s\n", s.file.string().c_str(), s.domain, s.hosts.size(),
              s.keystore.empty() ? "unsecured" : ("secured by " + s.keystore.string()).c_str());
  for (const site::Host& h : s.hosts) {
    std::string services;
    for (const std::string& x : h.services) services += (services.empty() ? "" : ", ") + x;
    std::printf("  %-12s %-15s %s%s\n", h.name.c_str(), h.address.c_str(), services.c_str(),
                &h == &s.Coordinator() ? "  (coordinates)" : "");
  }
  if (!o.host.empty()) std::printf("this machine has %s's address\n", o.host.c_str());
  return 0;
}


int SiteRun(const SiteOptions& o) {
  const site::Site s = site::LoadSite(o.file);
  const site::Host& host = site::RequireHost(s, o.host);
  if (host.name != s.Coordinator().name) {
    throw InputError("site run --host " + host.name + ": the coordinator runs on the host with "
                     "the supervisor, " + s.Coordinator().name + " (" +
                     s.Coordinator().address + ")");
  }
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  transport::Participant participant(service::SiteParticipantOptions(
      s, host, "amdtdc-coordinator", security::LauncherIdentity(host.name)));
  auto heartbeats = participant.MakeReader<transport::HeartbeatMsg>(
      transport::kHeartbeatTopic, transport::profile::kStatusReader);
  auto directives = participant.MakeWriter<transport::DirectiveMsg>(
      transport::kDirectiveTopic, transport::profile::kDirectiveWriter);
  site::Coordinator::Options co;
  co.services = CoordinatedServices(s);
  co.arm = !o.no_arm;
  site::Coordinator coordinator(co);
  service::SystemdNotice systemd;
  std::printf("coordinating %s (domain %d): %s\n", s.file.c_str(), s.domain,
              s.DescribeHosts().c_str());
  std::fflush(stdout);
  transport::HeartbeatMsg hb;
  transport::DirectiveMsg d;
  std::uint64_t seq = 0;
  while (g_stop_signal.load() == 0) {
    heartbeats->Wait(std::chrono::milliseconds(100));
    const std::int64_t now = rt::MonotonicNs();
    while (heartbeats->Take(hb)) coordinator.OnHeartbeat(hb.service, hb.pid, PhaseOf(hb.state), now);
    for (const site::Coordinator::Action& a : coordinator.Tick(now)) {
      if (a.kind == site::Coordinator::Action::Kind::kReport) {
        std::printf("%s\n", a.text.c_str());
        std::fflush(stdout);
        continue;
      }
      d.seq = ++seq;
      d.t_ns = now;
      d.kind = a.kind == site::Coordinator::Action::Kind::kStart ? transport::DirectiveKind::kStart
                                                                  : transport::DirectiveKind::kArm;
      d.target = a.target;
      d.reason = "amdtdc site run: " + a.text;
      directives->Write(d);
      std::printf("%s %s: %s\n", d.kind == transport::DirectiveKind::kStart ? "START" : "ARM",
                  a.target.c_str(), a.text.c_str());
      std::fflush(stdout);
    }
    systemd.Tick(now, coordinator.started(), now,
                 coordinator.started()
                     ? "running; START sent to " + std::to_string(coordinator.restarts_started()) +
                           " restarted service(s)"
                     : "waiting for " + coordinator.Missing(now));
  }
  systemd.Stopping();
  std::printf("stopped by signal %d (the services keep running: stop them with systemctl)\n",
              g_stop_signal.load());
  return 0;
}

int SiteInstall(const SiteOptions& o) {
  const site::Site s = site::LoadSite(o.file);
  const site::Host& host = site::RequireHost(s, o.host);
  site::InstallOptions io;
  std::error_code ec;
  io.prefix = fs::absolute(o.prefix, ec);
  io.bin_dir = o.bin.empty() ? ThisExecutableDir() : fs::absolute(o.bin, ec);
  io.arm = !o.no_arm;
  io.dashboard_users = !o.users.empty();
  io.watchdog_s = o.watchdog_s;
  // Everything is checked before anything is written.
  std::vector<std::string> executables = {"amdtdc"};
  for (const std::string& x : host.services) executables.push_back(site::ExecutableOf(x));
  for (const std::string& exe : executables) {
    if (access((io.bin_dir / exe).c_str(), X_OK) != 0) {
      throw InputError("--bin " + io.bin_dir.string() + ": no executable " + exe +
                       " there (build amdtdc first, or give the folder of its executables)");
    }
  }
  const config::Scenario scenario = config::LoadScenario(o.config, {});
  const sim::SimSetup setup = sim::BuildSetup(scenario, false);
  if (!setup.wind.periodic()) {
    throw InputError(o.config + ": wind.source csv ends after " +
                     std::to_string(setup.wind.rows() * setup.dt_s) +
                     " s, but an installed site runs until stopped: use a generated wind "
                     "(wind.source kaimal or across)");
  }
  const fs::path qos = o.qos.empty() ? transport::DefaultQosFile() : fs::path(o.qos);
  if (!fs::is_regular_file(qos)) {
    throw InputError("--qos " + qos.string() + ": no such file (the services' QoS profiles)");
  }
  if (!o.users.empty() && !fs::is_regular_file(o.users)) {
    throw InputError("--users " + o.users + ": no such file (amdtdc dashboard-user add makes it)");
  }
  const std::vector<std::string> identities = site::HostIdentities(s, host);
  if (!s.keystore.empty()) {
    for (const std::string& id : identities) {
      const fs::path enclave = security::EnclaveDir(s.keystore, id);
      for (const char* f : security::kEnclaveFiles) {
        if (!fs::is_regular_file(enclave / f)) {
          throw InputError(s.file.string() + ": the keystore " + s.keystore.string() +
                           " has no " + (enclave / f).string() + ": run amdtdc keys issue " +
                           s.keystore.string() + " --site " + s.file.string() + " first");
        }
      }
    }
  }
  const std::vector<site::InstallFile> files = site::InstallFiles(s, host, io);
  const site::InstallLayout layout(io.prefix);

  for (const site::InstallFile& f : files) WriteText(f.path, f.text);
  WriteText(layout.site_file(), site::InstalledSiteYaml(s));
  CopyInto(scenario.file, layout.scenario_file());
  CopyScenarioFile(scenario, scenario.building.mass_matrix_csv, "building.mass_matrix_csv",
                   layout.etc);
  CopyScenarioFile(scenario, scenario.building.stiffness_matrix_csv,
                   "building.stiffness_matrix_csv", layout.etc);
  CopyInto(qos, layout.qos_file());
  if (!o.users.empty()) {
    CopyInto(o.users, layout.users_file());
    fs::permissions(layout.users_file(), fs::perms::owner_read | fs::perms::owner_write);
  }
  fs::create_directories(layout.state);
  if (!s.keystore.empty()) {
    // Only this host's identities: never the CA's key, nor another host's keys.
    for (const char* f : {security::kCaCertFile, security::kGovernanceFile}) {
      CopyInto(s.keystore / f, layout.keystore() / f);
    }
    for (const std::string& id : identities) {
      const fs::path from = security::EnclaveDir(s.keystore, id);
      const fs::path to = security::EnclaveDir(layout.keystore(), id);
      for (const char* f : security::kEnclaveFiles) CopyInto(from / f, to / f);
      fs::permissions(to / "key.pem", fs::perms::owner_read | fs::perms::owner_write);
    }
  }
  std::printf("installed host %s of %s under %s:\n", host.name.c_str(), s.file.c_str(),
              io.prefix.c_str());
  for (const site::InstallFile& f : files) std::printf("  %s\n", f.path.c_str());
  std::printf("  %s (site, scenario, QoS%s%s)\n", layout.etc.c_str(),
              s.keystore.empty() ? "" : ", keys of this host's identities",
              o.users.empty() ? "" : ", dashboard users");
  std::printf("start it now and at every boot:\n  systemctl daemon-reload && systemctl enable "
              "--now %s\n", site::kTargetUnit);
  return 0;
}

}  // namespace amdtdc::cli
