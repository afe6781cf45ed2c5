#include "amdtdc/safety/actuator_guard.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace amdtdc::safety {

namespace {

bool Engaged(Mode m) { return m == Mode::kActive || m == Mode::kDegraded; }

constexpr double kPi = 3.14159265358979323846;

/// Raised-cosine weight rising from 0 at x <= 0 to 1 at x >= 1, with zero slope at both ends.
double Smooth(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return 0.5 * (1.0 - std::cos(kPi * x));
}

bool IsMode(Mode m) {
  return m == Mode::kStandby || m == Mode::kActive || m == Mode::kDegraded || m == Mode::kSafe;
}

template <typename T>
[[noreturn]] void Fail(const char* field, T value, const char* expected) {
  std::ostringstream os;
  os << "GuardParams." << field << " = " << value << " must be " << expected;
  throw std::invalid_argument(os.str());
}

}  // namespace

void Validate(const GuardParams& p) {
  if (!std::isfinite(p.force_limit_n) || !(p.force_limit_n > 0.0)) {
    Fail("force_limit_n", p.force_limit_n, "a finite number > 0");
  }
  if (!(p.degraded_fraction > 0.0 && p.degraded_fraction <= 1.0)) {
    Fail("degraded_fraction", p.degraded_fraction, "in (0, 1]");
  }
  if (!std::isfinite(p.reject_factor) || !(p.reject_factor >= 1.0)) {
    Fail("reject_factor", p.reject_factor, "a finite number >= 1");
  }
  if (p.gap_ns <= 0) Fail("gap_ns", p.gap_ns, "> 0");
  if (p.hold_ns < p.gap_ns) Fail("hold_ns", p.hold_ns, ">= gap_ns (the hold tier follows the gap)");
  if (p.release_ns <= 0) Fail("release_ns", p.release_ns, "> 0");
  if (p.blend_ns <= 0) Fail("blend_ns", p.blend_ns, "> 0");
  if (p.takeover_ns <= 0) Fail("takeover_ns", p.takeover_ns, "> 0");
  if (p.takeover_ns >= p.gap_ns) {
    Fail("takeover_ns", p.takeover_ns,
         "< gap_ns (a standby must take over before the watchdog reports a gap)");
  }
}

const char* RejectName(Reject r) {
  switch (r) {
    case Reject::kNone:
      return "none";
    case Reject::kNonFinite:
      return "non_finite";
    case Reject::kImplausible:
      return "implausible";
    case Reject::kFuture:
      return "future";
    case Reject::kStale:
      return "stale";
    case Reject::kDuplicate:
      return "duplicate";
    case Reject::kCount:
      break;
  }
  return "unknown";
}

ActuatorGuard::ActuatorGuard(const GuardParams& p, Mode initial, std::int64_t now_ns)
    : p_(p),
      mode_(Mode::kStandby),
      watchdog_ref_ns_(now_ns),
      owner_ref_ns_(now_ns),
      transition_ns_(now_ns),
      limit_t0_ns_(now_ns) {
  Validate(p);
  if (!IsMode(initial)) {
    throw std::invalid_argument("ActuatorGuard: initial mode " +
                                std::to_string(static_cast<int>(initial)) +
                                " must be STANDBY, ACTIVE, DEGRADED or SAFE");
  }
  slew_n_per_ns_ = p.force_limit_n / static_cast<double>(p.blend_ns);
  limit_from_n_ = limit_target_n_ = Engaged(initial) ? ModeLimit(initial) : p.force_limit_n;
  mode_ = initial == Mode::kSafe ? Mode::kSafe : Mode::kStandby;
  if (Engaged(initial)) {
    Engage(initial, now_ns);
    // Armed from the start: commands act at once (no blend from a force never applied), so
    // that a lockstep run equals the offline simulation exactly.
    transition_ns_ = now_ns - p.blend_ns;
  }
}

double ActuatorGuard::ModeLimit(Mode m) const {
  return m == Mode::kDegraded ? p_.degraded_fraction * p_.force_limit_n : p_.force_limit_n;
}

double ActuatorGuard::limit_n(std::int64_t now_ns) const {
  if (limit_from_n_ == limit_target_n_) return limit_target_n_;
  const double moved =
      slew_n_per_ns_ * static_cast<double>(std::max<std::int64_t>(0, now_ns - limit_t0_ns_));
  return limit_from_n_ > limit_target_n_ ? std::max(limit_target_n_, limit_from_n_ - moved)
                                         : std::min(limit_target_n_, limit_from_n_ + moved);
}

ActuatorGuard::Output ActuatorGuard::Evaluate(std::int64_t now_ns) const {
  const double lim = limit_n(now_ns);
  const double elapsed = static_cast<double>(now_ns - transition_ns_);
  double f = 0.0;
  bool clamped = false;
  if (Engaged(mode_)) {
    const double cmd = std::clamp(command_n_, -lim, lim);
    clamped = std::abs(command_n_) > lim;
    const double w = Smooth(elapsed / static_cast<double>(p_.blend_ns));
    f = held_n_ + w * (cmd - held_n_);
  } else {
    f = held_n_ * (1.0 - Smooth(elapsed / static_cast<double>(p_.release_ns)));
  }
  // Belt and braces: the inputs are validated, but the output contract is unconditional.
  if (!std::isfinite(f)) f = 0.0;
  return {std::clamp(f, -lim, lim), clamped};
}

void ActuatorGuard::SetLimitTarget(double target_n, std::int64_t now_ns) {
  limit_from_n_ = limit_n(now_ns);
  limit_target_n_ = target_n;
  limit_t0_ns_ = now_ns;
}

void ActuatorGuard::Engage(Mode m, std::int64_t now_ns) {
  if (Engaged(mode_)) {
    if (m != mode_) SetLimitTarget(ModeLimit(m), now_ns);
    mode_ = m;
    return;
  }
  held_n_ = Evaluate(now_ns).force_n;
  transition_ns_ = now_ns;
  command_n_ = held_n_;
  local_trip_ = false;
  holding_ = false;
  watchdog_ref_ns_ = now_ns;
  owner_ref_ns_ = now_ns;
  SetLimitTarget(ModeLimit(m), now_ns);
  mode_ = m;
}

void ActuatorGuard::Disengage(Mode m, std::int64_t now_ns) {
  local_trip_ = false;
  holding_ = false;
  if (Engaged(mode_)) {
    held_n_ = Evaluate(now_ns).force_n;
    transition_ns_ = now_ns;
    const double lim = limit_n(now_ns);
    SetLimitTarget(lim, now_ns);
    clamped_ = false;
  }
  mode_ = m;
}

void ActuatorGuard::Tick(std::int64_t now_ns) {
  if (!Engaged(mode_)) return;
  const std::int64_t silent = now_ns - watchdog_ref_ns_;
  if (silent >= p_.gap_ns && !holding_) {
    holding_ = true;
    gap_pending_ = true;
    ++gaps_;
  }
  if (silent >= p_.hold_ns) {
    const Mode before = mode_;
    Disengage(Mode::kSafe, now_ns);
    local_trip_ = true;
    mode_before_trip_ = before;
    tripped_at_ns_ = now_ns;
    trip_pending_ = true;
  }
}

bool ActuatorGuard::can_ride_through(std::int64_t now_ns) const {
  return mode_ == Mode::kSafe && local_trip_ && now_ns - transition_ns_ < p_.release_ns;
}

Verdict ActuatorGuard::Rejected(Reject r) {
  ++rejected_[static_cast<std::size_t>(r)];
  return {.applied = false, .reject = r, .took_over = false};
}

Verdict ActuatorGuard::OnCommand(const GuardCommand& c, std::uint64_t current_k,
                                 std::int64_t now_ns) noexcept {
  Tick(now_ns);
  if (!std::isfinite(c.force_n)) return Rejected(Reject::kNonFinite);
  if (std::abs(c.force_n) > p_.reject_factor * p_.force_limit_n) {
    return Rejected(Reject::kImplausible);
  }
  if (c.k > current_k) return Rejected(Reject::kFuture);
  if (current_k > p_.max_age_samples && c.k < current_k - p_.max_age_samples) {
    return Rejected(Reject::kStale);
  }

  // A command back from the owner while a local trip's force is still being released: blend
  // back to it rather than finish the release (the ride-through).
  if (c.source == owner_ && can_ride_through(now_ns) &&
      (!has_applied_ || c.k > last_applied_k_)) {
    Engage(mode_before_trip_, now_ns);
    ride_pending_ = true;
    ++ride_throughs_;
  }
  const bool engaged = Engaged(mode_);
  bool take_over = false;
  bool ignore = false;
  if (engaged && c.source != owner_) {
    const bool owner_silent = now_ns - owner_ref_ns_ >= p_.takeover_ns;
    take_over = c.source < owner_ || owner_silent;
    ignore = !take_over;
  }
  if (!ignore && has_applied_ && c.k <= last_applied_k_) {
    return Rejected(c.k == last_applied_k_ ? Reject::kDuplicate : Reject::kStale);
  }

  last_valid_ns_ = now_ns;
  if (!engaged) return {};
  if (ignore) {
    ++standby_ignored_;
    return {};
  }
  owner_ = c.source;
  owner_ref_ns_ = now_ns;
  watchdog_ref_ns_ = now_ns;
  holding_ = false;
  command_n_ = c.force_n;
  last_applied_k_ = c.k;
  has_applied_ = true;
  return {.applied = true, .reject = Reject::kNone, .took_over = take_over};
}

double ActuatorGuard::Force(std::int64_t now_ns) noexcept {
  Tick(now_ns);
  const Output out = Evaluate(now_ns);
  clamped_ = out.clamped;
  return out.force_n;
}

void ActuatorGuard::EndPeriod() noexcept {
  if (clamped_) ++saturated_periods_;
}

bool ActuatorGuard::Check(std::int64_t now_ns) noexcept {
  Tick(now_ns);
  const bool tripped = trip_pending_;
  trip_pending_ = false;
  return tripped;
}

bool ActuatorGuard::GapBegan(std::int64_t now_ns) noexcept {
  Tick(now_ns);
  const bool began = gap_pending_;
  gap_pending_ = false;
  return began;
}

bool ActuatorGuard::RodeThrough() noexcept {
  const bool rode = ride_pending_;
  ride_pending_ = false;
  return rode;
}

void ActuatorGuard::Direct(Mode m, std::int64_t now_ns) noexcept {
  Tick(now_ns);
  switch (m) {
    case Mode::kActive:
    case Mode::kDegraded:
      Engage(m, now_ns);
      return;
    case Mode::kStandby:
      Disengage(Mode::kStandby, now_ns);
      return;
    case Mode::kSafe:
      break;
  }
  Disengage(Mode::kSafe, now_ns);
}

std::uint64_t ActuatorGuard::rejected(Reject r) const {
  if (r == Reject::kNone || static_cast<std::size_t>(r) >= rejected_.size()) return 0;
  return rejected_[static_cast<std::size_t>(r)];
}

std::uint64_t ActuatorGuard::rejected_total() const {
  std::uint64_t total = 0;
  for (const std::uint64_t n : rejected_) total += n;
  return total;
}

}  // namespace amdtdc::safety
