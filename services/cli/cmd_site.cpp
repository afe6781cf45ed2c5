#include <cstdio>
#include <nlohmann/json.hpp>

#include "amdtdc/site/site.hpp"
#include "commands.hpp"

namespace amdtdc::cli {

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

}  // namespace amdtdc::cli
