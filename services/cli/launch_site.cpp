#include "launch_site.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "amdtdc/common/error.hpp"
#include "amdtdc/service/site_participant.hpp"

namespace amdtdc::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
const char* const kCoreServices[] = {"wind", "plant", "sensor", "controller", "supervisor"};

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

std::string Placement::HostOf(const std::string& service) const {
  if (!site) return "";
  const site::Host* h = site->HostOf(service);
  return h ? h->name : "";
}

std::vector<std::string> Placement::ServiceArgs() const {
  if (!site) return {};
  return {"--site", site->file.string(), "--host", host};
}

transport::ParticipantOptions Placement::LauncherParticipant(int domain) const {
  if (!site) return {domain, "amdtdc-launch", {}};
  return service::SiteParticipantOptions(*site, site::RequireHost(*site, host), "amdtdc-launch",
                                         "launcher-" + host);
}

std::vector<std::string> Placement::OtherHosts() const {
  std::vector<std::string> out;
  if (!site) return out;
  for (const site::Host& h : site->hosts) {
    if (h.name != host) out.push_back(h.name);
  }
  return out;
}

Placement PlaceServices(const LaunchOptions& o) {
  Placement p;
  if (o.site.empty()) {
    p.services.assign(std::begin(kCoreServices), std::end(kCoreServices));
    if (o.standby) p.services.push_back("controller-standby");
    if (o.record) p.services.push_back("recorder");
    for (const std::string& s : p.services) {
      if (!Contains(o.external, s)) p.here.push_back(s);
    }
    p.dashboard_listen = o.dashboard;
    return p;
  }
  p.site = site::LoadSite(o.site);
  const site::Host& host = site::RequireHost(*p.site, o.host);
  site::RequireLocalAddress(*p.site, host);
  p.host = host.name;
  p.coordinator = host.Runs("supervisor");
  for (const std::string& s : p.site->Services()) {
    if (s == "dashboard") {
      if (host.Runs(s)) {
        p.dashboard_listen = host.address + ":" + std::to_string(p.site->dashboard_port);
      }
      continue;  // an observer: nothing waits for it
    }
    p.services.push_back(s);
    if (host.Runs(s)) p.here.push_back(s);
  }
  return p;
}

std::string ProcessesJson(const Placement& p, const ProcessGroup& group, const RunFacts& facts) {
  json out = json::array();
  for (const auto& ch : group.children()) {
    auto value = [&](const std::map<std::string, double>& m) {
      auto it = m.find(ch.name);
      return it == m.end() ? json(nullptr) : json(it->second);
    };
    json j = {{"name", ch.name},
              {"host", p.host},
              {"pid", ch.pid},
              {"peak_resident_mb", value(facts.peak_rss_mb)},
              {"cpu_s", value(facts.cpu_s)}};
    if (auto it = facts.last.find(ch.name); it != facts.last.end()) {
      j["loop_heap_allocations"] = it->second.loop_allocations;
      j["deadline_missed"] = it->second.deadline_missed;
      j["rejected"] = it->second.rejected;
      j["samples_in"] = it->second.samples_in;
      j["samples_out"] = it->second.samples_out;
    }
    out.push_back(std::move(j));
  }
  return out.dump();
}

std::string HostReportJson(const Placement& p, const ProcessGroup& group, const RunFacts& facts,
                           const fs::path& summary) {
  json r = {{"host", p.host}, {"processes", json::parse(ProcessesJson(p, group, facts))}};
  if (!summary.empty()) {
    std::ifstream in(summary);
    r["summary"] = json::parse(in, nullptr, false);
  }
  return r.dump();
}

void WriteSiteSummary(const fs::path& out, const Placement& p,
                      const std::string& local_processes_json,
                      const std::map<std::string, std::string>& reports, double startup_s,
                      const std::string& events_json) {
  const fs::path file = out / "summary.json";
  json summary = json::object();
  if (std::ifstream in(file); in) summary = json::parse(in, nullptr, false);
  json processes = json::parse(local_processes_json);
  json hosts = json::array();
  const std::string plant_host = p.HostOf("plant");
  for (const site::Host& h : p.site->hosts) {
    json entry = {{"name", h.name}, {"address", h.address}, {"services", h.services}};
    if (h.name == p.host) {
      entry["reported"] = true;
    } else if (auto it = reports.find(h.name); it != reports.end()) {
      const json r = json::parse(it->second, nullptr, false);
      entry["reported"] = !r.is_discarded();
      if (!r.is_discarded()) {
        for (const json& proc : r.value("processes", json::array())) processes.push_back(proc);
        if (h.name == plant_host && r.contains("summary") && r["summary"].is_object()) {
          summary = r["summary"];
        }
      }
    } else {
      entry["reported"] = false;
    }
    hosts.push_back(std::move(entry));
  }
  if (summary.is_discarded() || !summary.is_object()) summary = json::object();
  summary["processes"] = processes;
  summary["site"] = {{"file", p.site->file.string()}, {"coordinator", p.host}, {"hosts", hosts}};
  summary["startup_s"] = startup_s;
  // The plant's host heard no events (its launcher only waits); the coordinator heard them all.
  const json events = json::parse(events_json);
  for (const auto& [key, value] : events.items()) summary[key] = value;
  summary["domain"] = p.site->domain;
  if (!summary.contains("loop")) {
    summary["results_missing"] = "the plant's host (" + plant_host + ") sent no results";
  }
  std::ofstream(file) << summary.dump(1) << "\n";
}

}  // namespace amdtdc::cli
