#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "amdtdc/safety/modes.hpp"

namespace amdtdc::safety {

/// Parameters of the actuator's local fail-safe. Times are nanoseconds of the caller's
/// monotonic clock; forces are newtons.
struct GuardParams {
  /// Finite, > 0: |applied force| never exceeds this (ACTIVE limit).
  double force_limit_n = 0;
  /// In (0, 1]: the DEGRADED limit is degraded_fraction × force_limit_n.
  double degraded_fraction = 0.5;
  /// Finite, >= 1: |command| > reject_factor × force_limit_n is implausible and rejected
  /// (commands between the limit and this are applied, clamped to the limit).
  double reject_factor = 2.0;
  /// > 0: ACTIVE/DEGRADED with no command applied for this long is a gap: the guard holds the
  /// last commanded force (the hold tier) and reports the gap once (GapBegan).
  std::int64_t gap_ns = 5'000'000;
  /// >= gap_ns: ACTIVE/DEGRADED with no command applied for this long → SAFE by itself (a
  /// local trip); the held force is then released.
  std::int64_t hold_ns = 50'000'000;
  /// > 0: duration of the release to 0 on entering SAFE/STANDBY, a raised cosine
  /// f_s (1 + cos(π τ / release_ns)) / 2 (continuous force and rate).
  std::int64_t release_ns = 300'000'000;
  /// > 0: duration of the blend from the force being applied to the commands on engaging
  /// (SAFE/STANDBY → ACTIVE/DEGRADED, and a ride-through): weight (1 − cos(π τ / blend_ns)) / 2.
  /// The force limit also slews at force_limit_n per blend_ns when it changes (ACTIVE ↔
  /// DEGRADED).
  std::int64_t blend_ns = 50'000'000;
  /// > 0 and < gap_ns: a lower-priority source (standby controller) takes over once the
  /// owner has sent no valid command for this long.
  std::int64_t takeover_ns = 3'000'000;
  /// A command for sample j < current_k − max_age_samples is stale.
  std::uint64_t max_age_samples = 20;
};

/// Throws std::invalid_argument naming the field, its value and the expected range, e.g.
/// `GuardParams.force_limit_n = -3 must be a finite number > 0`.
void Validate(const GuardParams& p);

/// Why a command was rejected. Rejections are errors and are counted per reason.
enum class Reject : std::uint8_t {
  kNone = 0,
  kNonFinite,    ///< force is NaN or infinite
  kImplausible,  ///< |force| > reject_factor × force_limit_n
  kFuture,       ///< k > current_k
  kStale,        ///< k + max_age_samples < current_k, or k < the last applied k
  kDuplicate,    ///< k == the last applied k
  kCount,
};

/// "non_finite", "implausible", "future", "stale", "duplicate"; "none" for kNone and
/// "unknown" outside the enum.
const char* RejectName(Reject r);

/// A force command for sample k. source: 0 = primary controller, 1 = standby; in general a
/// lower number has priority over a higher one.
struct GuardCommand {
  std::uint64_t k = 0;
  double force_n = 0;
  std::uint8_t source = 0;
};

/// Outcome of ActuatorGuard::OnCommand.
struct Verdict {
  bool applied = false;           ///< became the commanded force
  Reject reject = Reject::kNone;  ///< why not, if it was an error (counted)
  bool took_over = false;  ///< made its source the owner (standby takeover or primary regaining)
};

/// The actuator side's local fail-safe, run inside the plant/actuator process at 1 kHz.
/// It decides which commands become the commanded force and shapes the force actually
/// applied so that it is always finite, within the current limit and free of steps on mode
/// changes. It never reads a clock: every method takes the caller's monotonic time `now_ns`,
/// which must not decrease between calls. Real-time safe: after construction no method
/// allocates or throws.
///
/// Command validation (OnCommand), in this order; the first failing rule rejects:
///   1. force not finite → kNonFinite;
///   2. |force| > reject_factor × force_limit_n → kImplausible;
///   3. k > current_k → kFuture;
///   4. k + max_age_samples < current_k → kStale;
///   5. once something has been applied: k == last applied k → kDuplicate, k < it → kStale.
///      Exception: a command from a lower-priority source while the owner is alive (see
///      ownership) skips rule 5 — it is not applied anyway and is counted in
///      standby_ignored(), because a hot standby computes the same samples as the owner and
///      its commands routinely arrive after the owner's for the same k.
/// A rejected command changes nothing except its counter. Validation runs in every mode. In
/// STANDBY and SAFE a valid command is not applied (applied = false, reject = kNone) but
/// refreshes last_valid_ns(), so the caller can see commands flowing again.
///
/// Ownership (ACTIVE/DEGRADED): the owner starts at 0 and its valid commands are applied. A
/// valid command from a higher-priority source (primary, 0, while the standby, 1, owns) is
/// applied and makes its source the owner (took_over). A valid command from a lower-priority
/// source is applied and takes over only if now − (arrival of the owner's last valid command,
/// or the time the guard was created or last engaged if none since) >= takeover_ns;
/// otherwise it is not applied and is counted in standby_ignored() (not an error).
///
/// Commanded force = the last applied command clamped to the current limit: force_limit_n in
/// ACTIVE, degraded_fraction × force_limit_n in DEGRADED. When the mode changes between
/// ACTIVE and DEGRADED the limit slews linearly (force_limit_n per blend_ns) to the new
/// value, no step. In SAFE/STANDBY the limit stays at its value at the transition.
///
/// Applied force (Force):
///   - SAFE (local trip or Direct(SAFE)) and STANDBY, entered from ACTIVE/DEGRADED at t_s
///     with force f_s being applied: f = f_s (1 + cos(π (now − t_s)/release_ns)) / 2 for
///     now − t_s < release_ns, then 0: a raised cosine, continuous in force and rate.
///     Switching between SAFE and STANDBY does not restart the release (Direct(SAFE) while
///     SAFE changes nothing but the kind of SAFE, see ride-through).
///   - ACTIVE/DEGRADED entered at t_e from SAFE/STANDBY (or at construction) with force f_e
///     being applied: f = f_e + w (cmd − f_e), w = (1 − cos(π min(1, (now − t_e)/blend_ns)))/2,
///     cmd the commanded force, then clamped to the limit. Engaging forgets the previous
///     command (cmd = f_e until a command is applied, so nothing moves before one comes),
///     resets the watchdog (as if a command had been applied at t_e) and the takeover
///     reference.
///
/// Watchdog, in tiers, while ACTIVE/DEGRADED, with s = now − (last applied command's arrival,
/// or t_e):
///   - s >= gap_ns: a gap. The commanded force is held (rate and limit rules unchanged); the
///     mode stays; GapBegan() reports it once; holding() is true until a command is applied.
///   - s >= hold_ns: a local trip to SAFE at `now` (sets tripped_at_ns()); Check() reports it
///     exactly once. Every method taking `now_ns` checks the tiers first, so a late command
///     cannot revive a guard that has timed out except by the ride-through below.
/// Ride-through: while releasing after a local trip (now − t_s < release_ns, the trip not
/// confirmed by a Direct(SAFE)/Direct(STANDBY)), a valid command from the owner re-engages
/// the mode held before the trip, blending from the force being applied (blend_ns), and is
/// applied; RodeThrough() reports it once. An operator's or supervisor's SAFE never rides
/// back: a Direct(SAFE) or Direct(STANDBY) during a local trip's release makes it directed
/// (the release goes on unchanged). After the release has ended, only a
/// Direct(ACTIVE/DEGRADED) engages.
class ActuatorGuard {
 public:
  /// Validates `p` (throws std::invalid_argument, see Validate) and `initial`. An initial
  /// ACTIVE/DEGRADED counts as engaging at now_ns with the blend already complete: commands
  /// act at once (there is no earlier force to blend from).
  ActuatorGuard(const GuardParams& p, Mode initial, std::int64_t now_ns);

  /// Validates a command for sample c.k received at now_ns while the plant is at sample
  /// current_k, and applies it if it is valid, the mode is ACTIVE/DEGRADED and its source may
  /// command (see the class comment).
  Verdict OnCommand(const GuardCommand& c, std::uint64_t current_k, std::int64_t now_ns) noexcept;

  /// Force to apply from now on: always finite, |f| <= limit_n(now_ns). A deterministic
  /// function of the calls so far. Call once per period, at the period's end, before
  /// EndPeriod(); extra calls at force-switch instants are allowed.
  double Force(std::int64_t now_ns) noexcept;

  /// Saturation accounting: increments saturated_periods() if the commanded value at the
  /// last Force() call had to be clamped to the limit. Call once per period.
  void EndPeriod() noexcept;

  /// Local watchdog; call at least once per period. Returns true exactly once per local trip
  /// to SAFE (no command applied for hold_ns while ACTIVE/DEGRADED), even if the trip was
  /// detected by an earlier OnCommand/Force/Direct call.
  bool Check(std::int64_t now_ns) noexcept;

  /// True exactly once per gap (no command applied for gap_ns while ACTIVE/DEGRADED), even if
  /// the gap was detected by an earlier call. Call at least once per period.
  bool GapBegan(std::int64_t now_ns) noexcept;

  /// True exactly once per ride-through (a local trip's release undone by returning commands).
  bool RodeThrough() noexcept;

  /// In a gap: ACTIVE/DEGRADED and no command applied for gap_ns (as of the last call).
  bool holding() const { return holding_; }
  /// Gaps that began (each counted once, whether it ended in a command or a trip).
  std::uint64_t gaps() const { return gaps_; }
  /// Local trips undone by a ride-through.
  std::uint64_t ride_throughs() const { return ride_throughs_; }
  /// SAFE by a local trip that a returning command may still undo (see ride-through).
  bool can_ride_through(std::int64_t now_ns) const;

  /// A directive from the supervisor or operator. ACTIVE/DEGRADED engage (blend) from
  /// SAFE/STANDBY or change the limit (slew) between each other; SAFE/STANDBY release to 0
  /// (and make a local trip's release directed: no ride-through). A value outside the enum is
  /// treated as SAFE.
  void Direct(Mode m, std::int64_t now_ns) noexcept;

  Mode mode() const { return mode_; }
  /// Source whose commands are applied.
  std::uint8_t owner() const { return owner_; }
  /// Arrival of the last valid command (any source, any mode), -1 if none.
  std::int64_t last_valid_ns() const { return last_valid_ns_; }
  /// Sample number of the last applied command, 0 if none (see has_applied()).
  std::uint64_t last_applied_k() const { return last_applied_k_; }
  bool has_applied() const { return has_applied_; }
  /// Rejected commands for reason r (0 for kNone or a value outside the enum).
  std::uint64_t rejected(Reject r) const;
  std::uint64_t rejected_total() const;
  /// Periods (EndPeriod calls) whose commanded value was clamped to the limit.
  std::uint64_t saturated_periods() const { return saturated_periods_; }
  /// Lower-priority commands not applied because the owner is alive (not errors).
  std::uint64_t standby_ignored() const { return standby_ignored_; }
  /// When the last local trip happened, -1 if never.
  std::int64_t tripped_at_ns() const { return tripped_at_ns_; }
  /// The current (slewed) force limit at now_ns (>= the time of the last call), in N.
  double limit_n(std::int64_t now_ns) const;
  const GuardParams& params() const { return p_; }

 private:
  struct Output {
    double force_n;
    bool clamped;
  };

  Output Evaluate(std::int64_t now_ns) const;
  void Tick(std::int64_t now_ns);
  void Engage(Mode m, std::int64_t now_ns);
  void Disengage(Mode m, std::int64_t now_ns);
  void SetLimitTarget(double target_n, std::int64_t now_ns);
  double ModeLimit(Mode m) const;
  Verdict Rejected(Reject r);

  GuardParams p_;
  double slew_n_per_ns_;
  Mode mode_;
  std::uint8_t owner_ = 0;

  double command_n_ = 0.0;  ///< last applied command, unclamped
  bool has_applied_ = false;
  std::uint64_t last_applied_k_ = 0;

  std::int64_t last_valid_ns_ = -1;
  std::int64_t watchdog_ref_ns_;  ///< last applied command or engagement
  std::int64_t owner_ref_ns_;     ///< owner's last valid command or engagement

  std::int64_t transition_ns_;  ///< start of the current blend or release
  double held_n_ = 0.0;         ///< force being applied at transition_ns_

  double limit_from_n_;
  double limit_target_n_;
  std::int64_t limit_t0_ns_;

  bool clamped_ = false;
  bool trip_pending_ = false;
  bool local_trip_ = false;       ///< SAFE by the watchdog, not (yet) confirmed by a directive
  Mode mode_before_trip_ = Mode::kActive;
  bool holding_ = false;
  bool gap_pending_ = false;
  bool ride_pending_ = false;
  std::uint64_t gaps_ = 0;
  std::uint64_t ride_throughs_ = 0;
  std::int64_t tripped_at_ns_ = -1;

  std::array<std::uint64_t, static_cast<std::size_t>(Reject::kCount)> rejected_{};
  std::uint64_t saturated_periods_ = 0;
  std::uint64_t standby_ignored_ = 0;
};

}  // namespace amdtdc::safety
