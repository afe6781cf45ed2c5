#include "amdtdc/safety/supervisor_machine.hpp"

#include <algorithm>
#include <optional>

namespace amdtdc::safety {
namespace {



// The actuator's own mode may lag a directive by a few periods; ignore a mismatch this long.
constexpr std::int64_t kDirectiveGraceNs = 100'000'000;

}  // namespace

Severity SeverityOf(const std::string& code) {
  const std::optional<Alarm> a = ParseAlarm(code);
  return a ? safety::SeverityOf(*a) : Severity::kInfo;
}

namespace {

/// Whether DEGRADED for this code directs the actuator (alarms.hpp: not for gaps).
bool Directs(const std::string& code) {
  const std::optional<Alarm> a = ParseAlarm(code);
  return !a || Info(*a).directs;
}

}  // namespace

SupervisorMachine::SupervisorMachine(std::int64_t readmit_ns, Mode initial, std::string reason,
                                     bool latched, std::int64_t now_ns, std::int64_t release_ns)
    : readmit_ns_(readmit_ns),
      release_ns_(release_ns),
      mode_(initial),
      reason_(std::move(reason)),
      latched_(latched),
      last_directive_ns_(now_ns),
      // Taken up in SAFE or DEGRADED (a restart): why is not known, so wait a full
      // readmission interval before calling anything clean.
      quiet_until_ns_(initial == Mode::kSafe || initial == Mode::kDegraded ? now_ns + readmit_ns
                                                                           : now_ns) {}

Decision SupervisorMachine::Go(Mode to, const std::string& code, const std::string& reason,
                               std::int64_t now_ns) {
  Decision d{mode_, to, code, reason, true, latched_};
  mode_ = to;
  reason_ = reason;
  last_directive_ns_ = now_ns;
  return d;
}

bool SupervisorMachine::Clean(std::int64_t now_ns, Severity at_least) const {
  if (now_ns < quiet_until_ns_) return false;
  for (const auto& [code, t] : last_raised_) {
    if (now_ns - t >= readmit_ns_) continue;
    const Severity s = SeverityOf(code);
    if (s != Severity::kInfo && s >= at_least) return false;
  }
  return true;
}

std::vector<std::string> SupervisorMachine::ActiveAlarms(std::int64_t now_ns) const {
  std::vector<std::string> out;
  for (const auto& [code, t] : last_raised_) {
    if (now_ns - t < readmit_ns_ && SeverityOf(code) != Severity::kInfo) out.push_back(code);
  }
  return out;
}

void SupervisorMachine::Raise(const std::string& code, std::int64_t now_ns) {
  last_raised_[code] = now_ns;
  if (SeverityOf(code) == Severity::kLatch) latched_ = latched_ || mode_ != Mode::kStandby;
}

std::optional<Decision> SupervisorMachine::OnAlarm(const std::string& code,
                                                   const std::string& detail,
                                                   std::int64_t now_ns) {
  Raise(code, now_ns);
  const Severity s = SeverityOf(code);
  if (mode_ == Mode::kStandby || s == Severity::kInfo) return std::nullopt;
  if (s == Severity::kDegrade) {
    if (mode_ != Mode::kActive) return std::nullopt;
    Decision d = Go(Mode::kDegraded, code, detail, now_ns);
    d.direct = Directs(code);
    return d;
  }
  if (mode_ == Mode::kSafe) return std::nullopt;
  return Go(Mode::kSafe, code, detail, now_ns);
}

std::optional<Decision> SupervisorMachine::OnOperator(const std::string& request,
                                                      std::int64_t now_ns) {
  auto refused = [&](const std::string& why) {
    return Decision{mode_, mode_, "operator_" + request, why, false, latched_};
  };
  if (request == "safe") {
    latched_ = true;
    last_raised_["operator_safe"] = now_ns;
    if (mode_ == Mode::kSafe) return refused("already SAFE; now latched until resumed");
    return Go(Mode::kSafe, "operator_safe", "an operator asked for SAFE", now_ns);
  }
  if (request == "arm") {
    if (mode_ != Mode::kStandby) return refused("arm: already armed (" + std::string(ModeName(mode_)) + ")");
    arm_requested_ = true;
    return std::nullopt;  // armed by the next Tick once every service is alive
  }
  if (request == "resume") {
    if (mode_ != Mode::kSafe && mode_ != Mode::kDegraded) {
      return refused("resume: nothing to resume from (" + std::string(ModeName(mode_)) + ")");
    }
    last_raised_.erase("operator_safe");
    const auto alarms = ActiveAlarms(now_ns);
    if (!alarms.empty()) return refused("resume refused: alarm " + alarms.front() + " is active");
    latched_ = false;
    return Go(Mode::kActive, "operator_resume", "an operator resumed control", now_ns);
  }
  return refused("unknown request '" + request + "'");
}

std::optional<Decision> SupervisorMachine::Tick(const Health& h, std::int64_t now_ns) {
  for (const std::string& s : h.lost) {
    if (s == "plant") {
      Raise("plant_lost", now_ns);
    } else if (s == "sensor") {
      Raise("sensor_lost", now_ns);
    } else if (s == "wind") {
      Raise("wind_lost", now_ns);
    } else if (s == "controller") {
      Raise(h.any_controller_alive ? "primary_controller_lost" : "controller_lost", now_ns);
    }
  }
  if (h.plant_running && !h.plant_stream_ok) Raise("plant_silent", now_ns);

  // Alarms raised by Tick itself decide here, with their reasons.
  auto lost_reason = [&] {
    std::string r;
    for (const std::string& s : h.lost) r += (r.empty() ? "" : ", ") + s;
    return "no heartbeat from " + r;
  };
  if (mode_ == Mode::kActive || mode_ == Mode::kDegraded) {
    if (h.plant_running && !h.plant_stream_ok) {
      return Go(Mode::kSafe, "plant_silent", "no plant output: is amdtdc-plant running?", now_ns);
    }
    // The most severe decides, not the first in name order: primary_controller_lost (degrade)
    // sorts before sensor_lost (safe).
    const std::string* worst = nullptr;
    for (const auto& [code, t] : last_raised_) {
      if (t == now_ns && (worst == nullptr || SeverityOf(code) > SeverityOf(*worst))) {
        worst = &code;
      }
    }
    if (worst != nullptr) {
      const Severity s = SeverityOf(*worst);
      if (s >= Severity::kSafe) return Go(Mode::kSafe, *worst, lost_reason(), now_ns);
      if (s == Severity::kDegrade && mode_ == Mode::kActive) {
        return Go(Mode::kDegraded, *worst, lost_reason(), now_ns);
      }
    }
    // The actuator went SAFE by itself (its own trip): DEGRADED while it may still ride
    // through, SAFE once its release is over.
    if (h.actuator != Mode::kSafe) {
      actuator_safe_since_ns_ = -1;
    } else if (now_ns - last_directive_ns_ > kDirectiveGraceNs) {
      if (actuator_safe_since_ns_ < 0) actuator_safe_since_ns_ = now_ns;
      if (now_ns - actuator_safe_since_ns_ >= release_ns_) {
        last_raised_["actuator_safe"] = now_ns;
        return Go(Mode::kSafe, "actuator_safe",
                  "the actuator went SAFE by itself and stayed SAFE for its whole release",
                  now_ns);
      }
      if (mode_ == Mode::kActive) {
        Decision d = Go(Mode::kDegraded, "actuator_releasing",
                        "the actuator went SAFE by itself: releasing, it may still ride through",
                        now_ns);
        d.direct = false;
        return d;
      }
    }
  } else {
    actuator_safe_since_ns_ = -1;
  }
  switch (mode_) {
    case Mode::kStandby:
      if (!h.plant_running || !h.lost.empty()) return std::nullopt;
      if (arm_requested_) {
        arm_requested_ = false;
        return Go(Mode::kActive, "operator_arm", "armed by an operator", now_ns);
      }
      if (h.actuator == Mode::kActive) {
        Decision d = Go(Mode::kActive, "armed_at_start", "the actuator was armed at start", now_ns);
        d.direct = false;
        return d;
      }
      return std::nullopt;
    case Mode::kDegraded:
      // Not while the actuator's own release goes on: it either rides through or ends SAFE.
      if (actuator_safe_since_ns_ < 0 && Clean(now_ns, Severity::kDegrade)) {
        return Go(Mode::kActive, "recovered",
                  "no alarm for the readmission interval: full control again", now_ns);
      }
      return std::nullopt;
    case Mode::kSafe:
      if (!latched_ && h.plant_running && h.plant_stream_ok && h.any_controller_alive &&
          Clean(now_ns, Severity::kDegrade)) {
        return Go(Mode::kActive, "recovered",
                  "every signal clean for the readmission interval: control resumed", now_ns);
      }
      return std::nullopt;
    case Mode::kActive:
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace amdtdc::safety
