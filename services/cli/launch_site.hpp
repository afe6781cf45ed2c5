#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "amdtdc/site/site.hpp"
#include "amdtdc/transport/participant.hpp"
#include "commands.hpp"
#include "launch.hpp"
#include "launch_results.hpp"

namespace amdtdc::cli {

/// Where the services of a launch run: all here (one host), or one host's share of a site.
struct Placement {
  std::vector<std::string> services;  ///< every service of the run: discovery waits for each
  std::vector<std::string> here;      ///< the ones this launcher starts
  std::string dashboard_listen;       ///< HOST:PORT if this launcher starts the dashboard
  std::optional<site::Site> site;
  std::string host;         ///< this host's name in the site
  bool coordinator = true;  ///< sends START and STOP, writes summary.json

  /// The site host a service runs on; "" on one host.
  std::string HostOf(const std::string& service) const;
  /// What every service started here is given besides the run's options (--site, --host).
  std::vector<std::string> ServiceArgs() const;
  /// The launcher's own participant (in a site: identity launcher-HOST).
  transport::ParticipantOptions LauncherParticipant(int domain) const;
  /// The other hosts of the site that run services (their launchers report at the end).
  std::vector<std::string> OtherHosts() const;
};

/// The run's services and this launcher's share of them (InputError for a bad site, host or
/// address). Single host: the five, the standby, the recorder, minus --external.
Placement PlaceServices(const LaunchOptions& o);

/// This host's processes as JSON objects (name, host, pid, peak memory, CPU, counters).
std::string ProcessesJson(const Placement& p, const ProcessGroup& group, const RunFacts& facts);

/// A member host's report to the coordinator: {"host", "processes", "summary"?}; summary: the
/// results this host wrote (the plant's host), "" if none.
std::string HostReportJson(const Placement& p, const ProcessGroup& group, const RunFacts& facts,
                           const std::filesystem::path& summary);

/// The coordinator's summary.json in a site: the plant host's results (`base`, this host's own
/// summary.json if the plant ran here, else the one in the plant host's report), every host's
/// processes with their host, the site's hosts and whether each reported, and the events the
/// coordinator heard (`events_json`: an object with supervisor, alarms, events).
void WriteSiteSummary(const std::filesystem::path& out, const Placement& p,
                      const std::string& local_processes_json,
                      const std::map<std::string, std::string>& reports, double startup_s,
                      const std::string& events_json);

}  // namespace amdtdc::cli
