#include "amdtdc/site/site.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>

#include "amdtdc/common/error.hpp"

namespace amdtdc::site {
namespace {

namespace fs = std::filesystem;

int LineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

struct Reader {
  std::string file;
  [[noreturn]] void Fail(const YAML::Node& at, const std::string& message) const {
    throw InputError(Where(file, at ? LineOf(at) : 0) + message);
  }
  void OnlyKeys(const YAML::Node& map, const std::string& what,
                std::initializer_list<const char*> keys) const {
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (std::none_of(keys.begin(), keys.end(), [&](const char* x) { return k == x; })) {
        std::string known;
        for (const char* x : keys) known += (known.empty() ? "" : ", ") + std::string(x);
        Fail(kv.first, "unknown key '" + k + "' in " + what + " (known: " + known + ")");
      }
    }
  }
};

bool IsKnownService(const std::string& s) {
  auto in = [&](const auto& list) {
    return std::any_of(std::begin(list), std::end(list), [&](const char* x) { return s == x; });
  };
  return in(kRequiredServices) || in(kOptionalServices);
}

std::string KnownServices() {
  std::string out;
  for (const char* s : kRequiredServices) out += (out.empty() ? "" : ", ") + std::string(s);
  for (const char* s : kOptionalServices) out += ", " + std::string(s);
  return out;
}

bool IsIpv4(const std::string& a) {
  in_addr addr{};
  return inet_pton(AF_INET, a.c_str(), &addr) == 1;
}

bool IsHostName(const std::string& n) {
  if (n.empty() || n.size() > 32) return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
  });
}

Host ReadHost(const Reader& r, const YAML::Node& key, const YAML::Node& value) {
  Host h;
  h.name = key.as<std::string>();
  h.line = LineOf(key);
  if (!IsHostName(h.name)) {
    r.Fail(key, "host name '" + h.name + "': use lower-case letters, digits, '-' or '_' " +
                    "(at most 32), e.g. roof");
  }
  const std::string where = "hosts." + h.name;
  if (!value.IsMap()) r.Fail(key, where + ": expected {address: A.B.C.D, services: [...]}");
  r.OnlyKeys(value, where, {"address", "services"});
  const YAML::Node address = value["address"];
  if (!address || !address.IsScalar()) {
    r.Fail(key, where + ".address is missing: the host's IPv4 address on the site network");
  }
  h.address = address.Scalar();
  if (!IsIpv4(h.address)) {
    r.Fail(address,
           where + ".address = '" + h.address + "' is not an IPv4 address (e.g. " + "10.77.0.1)");
  }
  const YAML::Node services = value["services"];
  if (!services || !services.IsSequence() || services.size() == 0) {
    r.Fail(services ? services : key, where + ".services: expected a non-empty list of " +
                                          "services (" + KnownServices() + ")");
  }
  for (const auto& s : services) {
    const std::string name = s.IsScalar() ? s.Scalar() : std::string();
    if (!IsKnownService(name)) {
      r.Fail(s,
             where + ".services: unknown service '" + name + "' (known: " + KnownServices() + ")");
    }
    if (h.Runs(name)) r.Fail(s, where + ".services: '" + name + "' is listed twice");
    h.services.push_back(name);
  }
  return h;
}

}  // namespace

bool Host::Runs(const std::string& service) const {
  return std::find(services.begin(), services.end(), service) != services.end();
}

const Host* Site::FindHost(const std::string& name) const {
  for (const Host& h : hosts) {
    if (h.name == name) return &h;
  }
  return nullptr;
}

const Host* Site::HostOf(const std::string& service) const {
  for (const Host& h : hosts) {
    if (h.Runs(service)) return &h;
  }
  return nullptr;
}

const Host& Site::Coordinator() const { return *HostOf("supervisor"); }

std::vector<std::string> Site::Services() const {
  std::vector<std::string> out;
  for (const Host& h : hosts) out.insert(out.end(), h.services.begin(), h.services.end());
  return out;
}

std::vector<std::string> Site::Addresses() const {
  std::vector<std::string> out;
  for (const Host& h : hosts) out.push_back(h.address);
  return out;
}

std::string Site::DescribeHosts() const {
  std::string out;
  for (const Host& h : hosts) out += (out.empty() ? "" : ", ") + h.name + " (" + h.address + ")";
  return out;
}

Site LoadSite(const fs::path& file) {
  Reader r{file.string()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw InputError(file.string() + ": cannot read the site file (does it exist?)");
  } catch (const YAML::ParserException& e) {
    throw InputError(Where(file.string(), e.mark.line + 1) + "not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) r.Fail(root, "a site file is a mapping with domain: and hosts:");
  r.OnlyKeys(root, "the site file", {"domain", "hosts", "security", "dashboard_port"});
  Site site;
  site.file = fs::absolute(file).lexically_normal();

  const YAML::Node domain = root["domain"];
  if (!domain) r.Fail(root, "domain: is missing (the DDS domain of the site, 0..232)");
  try {
    site.domain = domain.as<int>();
  } catch (const YAML::Exception&) {
    r.Fail(domain, "domain = '" + domain.Scalar() + "' is not a whole number (0..232)");
  }
  if (site.domain < 0 || site.domain > 232) {
    r.Fail(domain, "domain = " + std::to_string(site.domain) + " must be 0..232");
  }
  if (const YAML::Node port = root["dashboard_port"]) {
    try {
      site.dashboard_port = port.as<int>();
    } catch (const YAML::Exception&) {
      site.dashboard_port = -1;
    }
    if (site.dashboard_port < 1 || site.dashboard_port > 65535) {
      r.Fail(port, "dashboard_port = '" + port.Scalar() + "' must be a TCP port, 1..65535");
    }
  }

  const YAML::Node hosts = root["hosts"];
  if (!hosts || !hosts.IsMap() || hosts.size() == 0) {
    r.Fail(hosts ? hosts : root, "hosts: expected a mapping of host names to {address, services}");
  }
  for (const auto& kv : hosts) {
    site.hosts.push_back(ReadHost(r, kv.first, kv.second));
  }
  std::map<std::string, std::string> placed;  // service → host
  for (const Host& h : site.hosts) {
    for (const Host& other : site.hosts) {
      if (&other == &h) break;
      if (other.address == h.address) {
        throw InputError(Where(r.file, h.line) + "hosts." + h.name + ".address " + h.address +
                         " is also " + other.name + "'s (line " + std::to_string(other.line) +
                         "): every host needs its own address");
      }
    }
    for (const std::string& s : h.services) {
      if (auto it = placed.find(s); it != placed.end()) {
        throw InputError(Where(r.file, h.line) + "service '" + s + "' is on two hosts, " +
                         it->second + " and " + h.name + ": put it on one");
      }
      placed[s] = h.name;
    }
  }
  for (const char* s : kRequiredServices) {
    if (!placed.count(s)) {
      r.Fail(hosts, std::string("service '") + s + "' is on no host: every site runs wind, " +
                        "plant, sensor, controller and supervisor");
    }
  }

  if (const YAML::Node sec = root["security"]) {
    if (!sec.IsMap()) r.Fail(sec, "security: expected {keystore: DIR}");
    r.OnlyKeys(sec, "security", {"keystore"});
    const YAML::Node ks = sec["keystore"];
    if (!ks || !ks.IsScalar() || ks.Scalar().empty()) {
      r.Fail(sec, "security.keystore is missing: the keystore folder (amdtdc keys init DIR)");
    }
    const fs::path p = ks.Scalar();
    site.keystore = (p.is_absolute() ? p : site.file.parent_path() / p).lexically_normal();
  }
  return site;
}

const Host& RequireHost(const Site& site, const std::string& name) {
  if (const Host* h = site.FindHost(name)) return *h;
  throw InputError("--host " + name + ": " + site.file.string() + " has no such host (it has " +
                   site.DescribeHosts() + ")");
}

std::vector<std::string> LocalAddresses() {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    const auto* a = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    if (inet_ntop(AF_INET, &a->sin_addr, text, sizeof text) != nullptr) out.push_back(text);
  }
  freeifaddrs(list);
  return out;
}

void RequireLocalAddress(const Site& site, const Host& host) {
  const std::vector<std::string> mine = LocalAddresses();
  if (std::find(mine.begin(), mine.end(), host.address) != mine.end()) return;
  std::string have;
  for (const std::string& a : mine) have += (have.empty() ? "" : ", ") + a;
  throw InputError(Where(site.file.string(), host.line) + "host " + host.name + " has address " +
                   host.address + ", but this machine has only " +
                   (have.empty() ? std::string("no IPv4 address") : have) + ": run this on " +
                   host.name + ", or correct its address in the site file");
}

}  // namespace amdtdc::site
