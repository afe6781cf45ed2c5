#include "amdtdc/site/install.hpp"

#include "amdtdc/common/error.hpp"

namespace amdtdc::site {
namespace {

namespace fs = std::filesystem;

/// The loop services run SCHED_FIFO (as they ask for themselves) at this priority; the others
/// at normal priority.
int FifoPriority(const std::string& service) {
  if (service == "plant" || service == "sensor" || service == "controller" ||
      service == "controller-standby") {
    return 60;
  }
  return 0;
}

/// systemd treats % as a specifier and a backslash as an escape in ExecStart=.
std::string Escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '%') out += '%';
    if (c == '\\') out += '\\';
    out += c;
  }
  return out;
}

std::string Quote(const fs::path& p) {
  const std::string s = Escape(p.string());
  return s.find(' ') == std::string::npos ? s : "\"" + s + "\"";
}

std::string ServiceArgs(const Site& site, const Host& host, const std::string& service,
                        const InstallLayout& l, const InstallOptions& o) {
  if (service == "dashboard") {
    std::string a = " --site " + Quote(l.site_file()) + " --host " + host.name + " --listen " +
                    host.address + ":" + std::to_string(site.dashboard_port);
    if (o.dashboard_users) a += " --users " + Quote(l.users_file());
    return a;
  }
  std::string a = " --config " + Quote(l.scenario_file()) + " --site " + Quote(l.site_file()) +
                  " --host " + host.name + " --forever";
  if (service == "plant") a += " --armed";
  if (service == "controller-standby") a += " --role standby";
  if (service == "recorder") a += " --out " + Quote(l.state / "recording");
  return a;
}

std::string ServiceUnit(const Site& site, const Host& host, const std::string& service,
                        const InstallLayout& l, const InstallOptions& o) {
  std::string u;
  u += "# amdtdc site install: " + service + " on host " + host.name + " (" + host.address +
       ") of " + site.file.filename().string() + "\n";
  u += "[Unit]\n";
  u += "Description=amdtdc " + service + " (host " + host.name + ")\n";
  u += "After=network-online.target\n";
  u += "Wants=network-online.target\n";
  u += "PartOf=" + std::string(kTargetUnit) + "\n";
  u += "\n[Service]\n";
  // READY=1 once matched with its peers; the watchdog is fed only while its loop goes round.
  u += "Type=notify\n";
  u += "NotifyAccess=main\n";
  u += "EnvironmentFile=" + Quote(l.env_file()) + "\n";
  if (service == "recorder") {
    // A restarted recorder records afresh: the last recording is kept under its start time.
    const std::string r = Quote(l.state / "recording");
    u += "ExecStartPre=/bin/mkdir -p " + Quote(l.state) + "\n";
    u += "ExecStartPre=/bin/sh -c 'if [ -d " + r + " ]; then mv " + r + " " + r +
         ".$(date +%%Y%%m%%dT%%H%%M%%S); fi'\n";
  }
  u += "ExecStart=" + Quote(o.bin_dir / ExecutableOf(service)) +
       ServiceArgs(site, host, service, l, o) + "\n";
  u += "WatchdogSec=" + std::to_string(o.watchdog_s) + "\n";
  u += "Restart=on-failure\n";
  u += "RestartSec=1\n";
  u += "TimeoutStartSec=120\n";
  u += "TimeoutStopSec=15\n";
  if (const int prio = FifoPriority(service); prio > 0) {
    u += "CPUSchedulingPolicy=fifo\n";
    u += "CPUSchedulingPriority=" + std::to_string(prio) + "\n";
  }
  u += "LimitRTPRIO=99\n";
  u += "LimitMEMLOCK=infinity\n";
  u += "\n[Install]\n";
  u += "WantedBy=" + std::string(kTargetUnit) + "\n";
  return u;
}

std::string CoordinatorUnit(const Site& site, const Host& host, const InstallLayout& l,
                            const InstallOptions& o) {
  std::string u;
  u += "# amdtdc site install: the coordinator of " + site.file.filename().string() +
       " on host " + host.name + "\n";
  u += "[Unit]\n";
  u += "Description=amdtdc coordinator: starts the loop once every host's services are ready\n";
  u += "After=network-online.target\n";
  u += "Wants=network-online.target\n";
  u += "PartOf=" + std::string(kTargetUnit) + "\n";
  u += "\n[Service]\n";
  u += "Type=notify\n";
  u += "NotifyAccess=main\n";
  u += "EnvironmentFile=" + Quote(l.env_file()) + "\n";
  u += "ExecStart=" + Quote(o.bin_dir / "amdtdc") + " site run " + Quote(l.site_file()) +
       " --host " + host.name + (o.arm ? "" : " --no-arm") + "\n";
  u += "WatchdogSec=" + std::to_string(o.watchdog_s) + "\n";
  u += "Restart=on-failure\n";
  u += "RestartSec=1\n";
  // READY comes when the whole site started, which waits for the other hosts to boot.
  u += "TimeoutStartSec=infinity\n";
  u += "\n[Install]\n";
  u += "WantedBy=" + std::string(kTargetUnit) + "\n";
  return u;
}

std::string TargetUnit(const Site& site, const Host& host, const std::vector<std::string>& units) {
  std::string wants;
  for (const std::string& u : units) wants += (wants.empty() ? "" : " ") + u;
  return "# amdtdc site install: every amdtdc unit of host " + host.name + " of " +
         site.file.filename().string() +
         "\n[Unit]\n"
         "Description=amdtdc on host " + host.name + "\n"
         "Wants=" + wants + "\n"
         "\n[Install]\n"
         "WantedBy=multi-user.target\n";
}

}  // namespace

InstallLayout::InstallLayout(const fs::path& prefix)
    : units(prefix / "etc/systemd/system"), etc(prefix / "etc/amdtdc"),
      state(prefix / "var/lib/amdtdc") {}

std::string ExecutableOf(const std::string& service) {
  return service == "controller-standby" ? "amdtdc-controller" : "amdtdc-" + service;
}

std::string UnitName(const std::string& service) { return "amdtdc-" + service + ".service"; }

std::vector<InstallFile> InstallFiles(const Site& site, const Host& host,
                                      const InstallOptions& options) {
  if (!options.bin_dir.is_absolute()) {
    throw InputError("--bin " + options.bin_dir.string() +
                     ": give the absolute folder of the amdtdc executables");
  }
  if (!options.prefix.is_absolute()) {
    throw InputError("--prefix " + options.prefix.string() + ": give an absolute folder (/ "
                     "installs on this machine)");
  }
  if (options.watchdog_s < 1) {
    throw InputError("--watchdog " + std::to_string(options.watchdog_s) +
                     ": at least 1 s (the services tell systemd every 100 ms at best)");
  }
  const InstallLayout l(options.prefix);
  std::vector<InstallFile> files;
  std::vector<std::string> units;
  for (const std::string& s : host.services) {
    files.push_back({l.units / UnitName(s), ServiceUnit(site, host, s, l, options)});
    units.push_back(UnitName(s));
  }
  if (&host == &site.Coordinator() || host.name == site.Coordinator().name) {
    files.push_back({l.units / kCoordinatorUnit, CoordinatorUnit(site, host, l, options)});
    units.push_back(kCoordinatorUnit);
  }
  files.push_back({l.units / kTargetUnit, TargetUnit(site, host, units)});
  files.push_back({l.env_file(),
                   "# amdtdc site install: the environment of every amdtdc unit of host " +
                       host.name + "\nAMDTDC_QOS_FILE=" + l.qos_file().string() + "\n"});
  return files;
}

std::string InstalledSiteYaml(const Site& site) {
  std::string y = "# amdtdc site install: " + site.file.string() + " as installed\n";
  y += "domain: " + std::to_string(site.domain) + "\n";
  y += "dashboard_port: " + std::to_string(site.dashboard_port) + "\n";
  y += "hosts:\n";
  for (const Host& h : site.hosts) {
    std::string services;
    for (const std::string& s : h.services) services += (services.empty() ? "" : ", ") + s;
    y += "  " + h.name + ": {address: " + h.address + ", services: [" + services + "]}\n";
  }
  if (!site.keystore.empty()) y += "security: {keystore: keys}\n";
  return y;
}

std::vector<std::string> HostIdentities(const Site& site, const Host& host) {
  std::vector<std::string> names = host.services;
  names.push_back("launcher-" + host.name);
  if (host.name == site.Coordinator().name) names.push_back("ctl");
  return names;
}

}  // namespace amdtdc::site
