#include "amdtdc/site/coordinator.hpp"

#include <stdexcept>
#include <utility>

namespace amdtdc::site {
namespace {

const char* PhaseName(Coordinator::Phase p) {
  switch (p) {
    case Coordinator::Phase::kStarting: return "starting: not matched with its peers yet";
    case Coordinator::Phase::kWaiting: return "waiting for START";
    case Coordinator::Phase::kRunning: return "running";
    case Coordinator::Phase::kFinished: return "finished";
    case Coordinator::Phase::kFailed: return "failed";
  }
  return "unknown";
}

}  // namespace

Coordinator::Coordinator(Options options) : options_(std::move(options)) {
  if (options_.services.empty()) throw std::invalid_argument("Coordinator: no services");
  for (const std::string& s : options_.services) seen_[s];
}

void Coordinator::OnHeartbeat(const std::string& service, std::uint32_t pid, Phase phase,
                              std::int64_t now_ns) {
  auto it = seen_.find(service);
  if (it == seen_.end()) return;
  Seen& s = it->second;
  if (s.heard && pid != s.pid) {
    ++s.restarts;
    s.start_sent_ns = -1;  // a new process: it has had no START of its own yet
  }
  s.heard = true;
  s.pid = pid;
  s.phase = phase;
  s.last_ns = now_ns;
}

std::string Coordinator::Missing(std::int64_t now_ns) const {
  std::string out;
  for (const std::string& name : options_.services) {
    const Seen& s = seen_.at(name);
    std::string why;
    if (!s.heard) {
      why = "no heartbeat";
    } else if (now_ns - s.last_ns > options_.silent_ns) {
      why = "silent for " + std::to_string((now_ns - s.last_ns) / 1'000'000'000) + " s";
    } else if (s.phase != Phase::kWaiting && s.phase != Phase::kRunning) {
      why = PhaseName(s.phase);
    }
    if (!why.empty()) out += (out.empty() ? "" : ", ") + name + " (" + why + ")";
  }
  return out;
}

std::vector<Coordinator::Action> Coordinator::Tick(std::int64_t now_ns) {
  std::vector<Action> actions;
  if (!started_) {
    const std::string missing = Missing(now_ns);
    if (missing.empty()) {
      started_ = true;
      actions.push_back({Action::Kind::kStart, "*", "every service is ready: START"});
      if (options_.arm) {
        actions.push_back({Action::Kind::kArm, "supervisor", "armed at start"});
      }
      for (auto& [name, s] : seen_) s.start_sent_ns = now_ns;
    } else if (now_ns >= next_report_ns_) {
      next_report_ns_ = now_ns + options_.report_ns;
      actions.push_back({Action::Kind::kReport, "", "waiting for " + missing});
    }
    return actions;
  }
  for (const std::string& name : options_.services) {
    Seen& s = seen_.at(name);
    const bool silent = now_ns - s.last_ns > options_.silent_ns;
    if (silent != s.silent) {
      s.silent = silent;
      actions.push_back({Action::Kind::kReport, name,
                         silent ? name + " fell silent (no heartbeat for " +
                                      std::to_string(options_.silent_ns / 1'000'000'000) +
                                      " s): its unit restarts it if it failed"
                                : name + " is heard again (pid " + std::to_string(s.pid) + ")"});
    }
    if (silent || s.phase != Phase::kWaiting) continue;
    if (s.start_sent_ns >= 0 && now_ns - s.start_sent_ns < options_.resend_ns) continue;
    s.start_sent_ns = now_ns;
    ++restarts_started_;
    actions.push_back({Action::Kind::kStart, name,
                       name + " (pid " + std::to_string(s.pid) +
                           ") is waiting for START: it restarted; START to it"});
  }
  return actions;
}

}  // namespace amdtdc::site
