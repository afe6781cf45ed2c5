#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace amdtdc::site {

/// The services a site places on its hosts (docs/deploy.md). The five loop services must each
/// run on exactly one host; the others at most once.
inline constexpr const char* kRequiredServices[] = {"wind", "plant", "sensor", "controller",
                                                    "supervisor"};
inline constexpr const char* kOptionalServices[] = {"controller-standby", "dashboard", "recorder"};

/// One machine of the site.
struct Host {
  std::string name;                   ///< "roof"
  std::string address;                ///< its IPv4 address on the site network, dotted quad
  std::vector<std::string> services;  ///< in the file's order
  int line = 0;                       ///< where it is defined in the site file
  bool Runs(const std::string& service) const;
};

/// A deployment over several hosts: which service runs where, and how they find each other.
///
///   domain: 12
///   hosts:
///     roof:    {address: 10.77.0.1, services: [plant, wind]}
///     control: {address: 10.77.0.2, services: [sensor, controller]}
///     office:  {address: 10.77.0.3, services: [supervisor, dashboard, recorder]}
///   security: {keystore: keys}          # optional; relative to the site file
struct Site {
  std::filesystem::path file;  ///< the site file, absolute
  int domain = 0;
  std::vector<Host> hosts;  ///< in the file's order
  /// The keystore (`amdtdc keys init`), absolute; empty: the site runs unsecured.
  std::filesystem::path keystore;
  /// Dashboard listen port on its host (dashboard_port:, default 8080).
  int dashboard_port = 8080;

  const Host* FindHost(const std::string& name) const;
  /// The host that runs `service`, or nullptr.
  const Host* HostOf(const std::string& service) const;
  /// The coordinating host: the one with the supervisor.
  const Host& Coordinator() const;
  /// Every service of the site, in host order.
  std::vector<std::string> Services() const;
  /// Every host's address (initial peers of every participant).
  std::vector<std::string> Addresses() const;
  /// "roof (10.77.0.1), control (10.77.0.2), ..."
  std::string DescribeHosts() const;
};

/// Reads and validates a site file. Throws InputError naming the file and line: an unknown
/// key or service (with a suggestion), a loop service missing or on two hosts, a bad or
/// repeated address, a bad domain, a host with no services.
Site LoadSite(const std::filesystem::path& file);

/// The host `name` of the site, or InputError listing the hosts there are.
const Host& RequireHost(const Site& site, const std::string& name);

/// The IPv4 addresses of this machine's (or network namespace's) interfaces.
std::vector<std::string> LocalAddresses();

/// Checks that this machine has the host's address on one of its interfaces (so that DDS can
/// bind to it); InputError saying which addresses it has instead.
void RequireLocalAddress(const Site& site, const Host& host);

}  // namespace amdtdc::site
