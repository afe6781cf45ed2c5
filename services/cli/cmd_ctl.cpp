// amdtdc ctl status|arm|safe|resume: an operator's console to the supervisor of a running
// system, over the status, event and directive topics; with --site, from one host of a site.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/safety/modes.hpp"
#include "amdtdc/service/site_participant.hpp"
#include "amdtdc/site/site.hpp"
#include "amdtdc/transport/participant.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

void PrintStatusJson(const transport::StatusMsg& s) {
  nlohmann::json j = {{"mode", safety::ModeName(static_cast<safety::Mode>(s.mode))},
                      {"mode_reason", s.mode_reason},
                      {"mode_since_s", s.mode_since_s},
                      {"alarms", s.alarms},
                      {"k", s.k},
                      {"t_s", s.t_s},
                      {"top_accel_mps2", s.top_accel_mps2},
                      {"force_n", s.force_n},
                      {"late_commands", s.late_commands},
                      {"lost_commands", s.lost_commands},
                      {"latency_p50_us", s.latency_p50_us},
                      {"latency_p99_us", s.latency_p99_us},
                      {"services", nlohmann::json::array()}};
  for (const auto& h : s.services) {
    j["services"].push_back({{"service", h.service},
                             {"pid", h.pid},
                             {"state", transport::ServiceStateName(h.state)},
                             {"alive", h.alive},
                             {"heartbeat_age_s", h.heartbeat_age_s},
                             {"k", h.k},
                             {"rejected", h.rejected}});
  }
  std::printf("%s\n", j.dump(1).c_str());
}

void PrintStatus(const transport::StatusMsg& s) {
  std::printf("mode %s since t = %.3f s: %s\n", safety::ModeName(static_cast<safety::Mode>(s.mode)),
              s.mode_since_s, s.mode_reason.c_str());
  std::printf("alarms: ");
  if (s.alarms.empty()) std::printf("none");
  for (std::size_t i = 0; i < s.alarms.size(); ++i) {
    std::printf("%s%s", i ? ", " : "", s.alarms[i].c_str());
  }
  std::printf("\nloop: sample %llu (t = %.3f s), top accel %+.4f m/s², force %+.1f N, late %llu, "
              "lost %llu\n",
              static_cast<unsigned long long>(s.k), s.t_s, s.top_accel_mps2, s.force_n,
              static_cast<unsigned long long>(s.late_commands),
              static_cast<unsigned long long>(s.lost_commands));
  std::printf("%-20s %8s %-9s %-6s %10s %10s\n", "service", "pid", "state", "alive", "hb age s",
              "rejected");
  for (const auto& h : s.services) {
    std::printf("%-20s %8u %-9s %-6s %10.2f %10llu\n", h.service.c_str(), h.pid,
                transport::ServiceStateName(h.state), h.alive ? "yes" : "NO", h.heartbeat_age_s,
                static_cast<unsigned long long>(h.rejected));
  }
}

}  // namespace

int Ctl(const CtlOptions& o) {
  std::optional<site::Site> s;
  if (!o.site.empty()) s = site::LoadSite(o.site);
  const int domain = s ? s->domain : o.domain;
  transport::Participant participant(
      s ? service::SiteParticipantOptions(*s, site::RequireHost(*s, o.host), "amdtdc-ctl", "ctl")
        : transport::ParticipantOptions{o.domain, "amdtdc-ctl", {}});
  auto statuses = participant.MakeReader<transport::StatusMsg>(transport::kStatusTopic,
                                                               transport::profile::kStatusReader);
  auto events = participant.MakeReader<transport::EventMsg>(transport::kEventTopic,
                                                            transport::profile::kEventReader);
  // Joining a secured site means a handshake with each of its participants: seconds.
  const double timeout_s = o.timeout_s > 0 ? o.timeout_s : (s ? 10.0 : 3.0);
  const auto timeout = std::chrono::duration<double>(timeout_s);
  const auto t0 = std::chrono::steady_clock::now();
  auto expired = [&] { return std::chrono::steady_clock::now() - t0 > timeout; };

  transport::StatusMsg status;
  bool have = false;
  while (!have && !expired()) {
    statuses->Wait(std::chrono::milliseconds(50));
    while (statuses->Take(status)) have = true;
  }
  if (!have) {
    if (s) {
      const site::Host& sup = s->Coordinator();
      std::fprintf(stderr,
                   "amdtdc ctl: no supervisor status from site %s within %.1f s: is "
                   "amdtdc-supervisor running on host %s (%s)?\n",
                   s->file.c_str(), timeout_s, sup.name.c_str(), sup.address.c_str());
    } else {
      std::fprintf(stderr,
                   "amdtdc ctl: no supervisor status on domain %d within %.1f s: is "
                   "amdtdc-supervisor running there? (--domain N picks the domain)\n",
                   domain, timeout_s);
    }
    return 3;
  }
  if (o.action == "status") {
    if (o.json) {
      PrintStatusJson(status);
    } else {
      PrintStatus(status);
    }
    return 0;
  }

  auto directives = participant.MakeWriter<transport::DirectiveMsg>(
      transport::kDirectiveTopic, transport::profile::kDirectiveWriter);
  while (directives->MatchedReaders() < 1 && !expired()) {
    rt::SleepUntilNs(rt::MonotonicNs() + 10'000'000);
  }
  transport::DirectiveMsg d;
  d.seq = 1;
  d.t_ns = rt::MonotonicNs();
  d.kind = o.action == "arm"    ? transport::DirectiveKind::kArm
           : o.action == "safe" ? transport::DirectiveKind::kSafe
                                : transport::DirectiveKind::kResume;
  d.target = "supervisor";
  d.reason = "amdtdc ctl " + o.action;
  directives->Write(d);
  const safety::Mode want = o.action == "safe" ? safety::Mode::kSafe : safety::Mode::kActive;
  const auto t_sent = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t_sent < timeout) {
    statuses->Wait(std::chrono::milliseconds(20));
    while (statuses->Take(status)) {
      if (static_cast<safety::Mode>(status.mode) == want && status.t_ns >= d.t_ns) {
        std::printf("%s: now %s (%s)\n", o.action.c_str(), safety::ModeName(want),
                    status.mode_reason.c_str());
        return 0;
      }
    }
    transport::EventMsg e;
    while (events->Take(e)) {
      if (e.source == "supervisor" && e.code == "request_refused") {
        std::fprintf(stderr, "amdtdc ctl %s: refused by the supervisor: %s\n", o.action.c_str(),
                     e.detail.c_str());
        return 1;
      }
    }
  }
  std::fprintf(stderr, "amdtdc ctl %s: the supervisor did not reach %s within %.1f s (mode %s: %s)\n",
               o.action.c_str(), safety::ModeName(want), timeout_s,
               safety::ModeName(static_cast<safety::Mode>(status.mode)), status.mode_reason.c_str());
  return 1;
}

}  // namespace amdtdc::cli
