#pragma once

// What `amdtdc site install SITE --host NAME --prefix DIR` writes for one host of a site
// (docs/deploy.md): a systemd unit per service (Type=notify, watchdog, restart on failure,
// SCHED_FIFO and memory locking for the loop services), amdtdc-coordinator.service on the
// supervisor's host, amdtdc.target that wants them all, and the environment file. Pure text;
// the CLI copies the site, scenario, QoS and keystore files beside them.

#include <filesystem>
#include <string>
#include <vector>

#include "amdtdc/site/site.hpp"

namespace amdtdc::site {

struct InstallOptions {
  /// The root everything is written under: "/" on the machine itself; a folder to stage an
  /// install (or to test one). Paths in the units are under it.
  std::filesystem::path prefix = "/";
  /// The folder of the amdtdc executables (absolute).
  std::filesystem::path bin_dir;
  /// The coordinator ARMs the supervisor with the first START (else it waits in STANDBY for an
  /// operator: `amdtdc ctl arm`).
  bool arm = true;
  /// A dashboard operators file is installed (etc/amdtdc/dashboard-users).
  bool dashboard_users = false;
  /// systemd's watchdog interval for every unit (WatchdogSec=).
  int watchdog_s = 2;
};

/// Where an install puts things, under the prefix.
struct InstallLayout {
  explicit InstallLayout(const std::filesystem::path& prefix);
  std::filesystem::path units;  ///< PREFIX/etc/systemd/system
  std::filesystem::path etc;    ///< PREFIX/etc/amdtdc: site.yaml, scenario.yaml, QoS, keys/
  std::filesystem::path state;  ///< PREFIX/var/lib/amdtdc: the recorder's recordings
  std::filesystem::path site_file() const { return etc / "site.yaml"; }
  std::filesystem::path scenario_file() const { return etc / "scenario.yaml"; }
  std::filesystem::path qos_file() const { return etc / "amdtdc_qos.xml"; }
  std::filesystem::path env_file() const { return etc / "amdtdc.env"; }
  std::filesystem::path keystore() const { return etc / "keys"; }
  std::filesystem::path users_file() const { return etc / "dashboard-users"; }
};

struct InstallFile {
  std::filesystem::path path;  ///< absolute, under the prefix
  std::string text;
};

/// The executable that runs `service`: "amdtdc-plant"; the standby runs "amdtdc-controller".
std::string ExecutableOf(const std::string& service);

/// The unit name of `service`: "amdtdc-plant.service".
std::string UnitName(const std::string& service);
inline constexpr const char* kTargetUnit = "amdtdc.target";
inline constexpr const char* kCoordinatorUnit = "amdtdc-coordinator.service";

/// The units and environment file of `host` (RequireHost'd by the caller). Throws InputError
/// if options.bin_dir is not absolute or the watchdog is under 1 s.
std::vector<InstallFile> InstallFiles(const Site& site, const Host& host,
                                      const InstallOptions& options);

/// The site file as installed (etc/amdtdc/site.yaml): the same domain, hosts, addresses,
/// services and dashboard port, and, if secured, `security: {keystore: keys}` (the keystore
/// installed beside it).
std::string InstalledSiteYaml(const Site& site);

/// The identities whose enclaves `host` needs: its services, its launcher, and on the
/// coordinating host also ctl (operators' console there).
std::vector<std::string> HostIdentities(const Site& site, const Host& host);

}  // namespace amdtdc::site
