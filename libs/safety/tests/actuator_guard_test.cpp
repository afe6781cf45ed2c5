#include "amdtdc/safety/actuator_guard.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "amdtdc/common/alloc_counter.hpp"

namespace amdtdc::safety {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr double kLimit = 1000.0;
constexpr double kTol = 1e-9;  // N: round-off of the ramp/blend/slew arithmetic
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

GuardParams Params() {
  GuardParams p;
  p.force_limit_n = kLimit;
  return p;
}

// The defaults, spelled out: the tests below are written against them.
constexpr std::int64_t kGap = 5 * kMs;
constexpr std::int64_t kHold = 50 * kMs;
constexpr std::int64_t kRelease = 300 * kMs;
constexpr std::int64_t kBlend = 50 * kMs;

/// The documented release: f_s (1 + cos(π τ / release)) / 2, then 0 (computed independently
/// of the guard's own arithmetic).
double Release(double f_s, std::int64_t tau_ns) {
  if (tau_ns >= kRelease) return 0.0;
  return f_s * 0.5 * (1.0 + std::cos(M_PI * static_cast<double>(tau_ns) / kRelease));
}

/// The documented blend from `from` to `to`, τ after engaging.
double Blend(double from, double to, std::int64_t tau_ns) {
  const double x = std::min(1.0, static_cast<double>(tau_ns) / kBlend);
  return from + 0.5 * (1.0 - std::cos(M_PI * x)) * (to - from);
}

GuardCommand Cmd(std::uint64_t k, double force_n, std::uint8_t source = 0) {
  return {.k = k, .force_n = force_n, .source = source};
}

/// Drives a guard like the plant loop: each Step is one 1 ms period in which the command for
/// the new sample (if any) arrives, then Force, EndPeriod and Check are called.
struct Plant {
  explicit Plant(Mode initial, const GuardParams& p = Params()) : guard(p, initial, 0) {}

  double Step(std::optional<double> cmd = std::nullopt, std::uint8_t source = 0) {
    t += kMs;
    ++k;
    if (cmd) last = guard.OnCommand(Cmd(k, *cmd, source), k, t);
    const double f = guard.Force(t);
    guard.EndPeriod();
    if (guard.GapBegan(t)) ++gaps;
    if (guard.Check(t)) ++trips;
    return f;
  }

  /// Runs n periods commanding `cmd`; returns the last force.
  double Run(int n, double cmd) {
    double f = 0.0;
    for (int i = 0; i < n; ++i) f = Step(cmd);
    return f;
  }

  ActuatorGuard guard;
  std::int64_t t = 0;
  std::uint64_t k = 0;
  Verdict last;
  int trips = 0;
  int gaps = 0;
};

/// A plant in ACTIVE with the engagement blend finished, applying `force_n`.
Plant SteadyActive(double force_n) {
  Plant p(Mode::kActive);
  p.Run(60, force_n);
  return p;
}

std::string InvalidMessage(const GuardParams& p) {
  try {
    Validate(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// ---------------------------------------------------------------- parameters, names

TEST(GuardParams, DefaultsWithALimitAreValid) {
  EXPECT_NO_THROW(Validate(Params()));
  GuardParams p = Params();
  p.degraded_fraction = 1.0;
  p.reject_factor = 1.0;
  p.max_age_samples = 0;
  EXPECT_NO_THROW(Validate(p));
}

TEST(GuardParams, ErrorsNameTheFieldValueAndRange) {
  GuardParams p = Params();
  p.force_limit_n = -3;
  EXPECT_EQ(InvalidMessage(p), "GuardParams.force_limit_n = -3 must be a finite number > 0");
  p.force_limit_n = 0;
  EXPECT_NE(InvalidMessage(p).find("force_limit_n = 0"), std::string::npos);
  for (const double bad : {kNaN, kInf}) {
    p.force_limit_n = bad;
    EXPECT_NE(InvalidMessage(p).find("force_limit_n"), std::string::npos);
  }

  struct Case {
    void (*mutate)(GuardParams&);
    const char* needle;
  };
  const Case cases[] = {
      {[](GuardParams& q) { q.degraded_fraction = 0.0; },
       "degraded_fraction = 0 must be in (0, 1]"},
      {[](GuardParams& q) { q.degraded_fraction = 1.5; }, "degraded_fraction = 1.5"},
      {[](GuardParams& q) { q.degraded_fraction = kNaN; }, "degraded_fraction"},
      {[](GuardParams& q) { q.reject_factor = 0.5; },
       "reject_factor = 0.5 must be a finite number >= 1"},
      {[](GuardParams& q) { q.reject_factor = kInf; }, "reject_factor"},
      {[](GuardParams& q) { q.gap_ns = 0; }, "gap_ns = 0 must be > 0"},
      {[](GuardParams& q) { q.hold_ns = q.gap_ns - 1; }, "hold_ns = 4999999 must be >= gap_ns"},
      {[](GuardParams& q) { q.release_ns = -1; }, "release_ns = -1 must be > 0"},
      {[](GuardParams& q) { q.blend_ns = 0; }, "blend_ns = 0 must be > 0"},
      {[](GuardParams& q) { q.takeover_ns = 0; }, "takeover_ns = 0 must be > 0"},
      {[](GuardParams& q) { q.takeover_ns = q.gap_ns; },
       "takeover_ns = 5000000 must be < gap_ns"},
  };
  for (const Case& c : cases) {
    GuardParams q = Params();
    c.mutate(q);
    EXPECT_NE(InvalidMessage(q).find(c.needle), std::string::npos)
        << "expected '" << c.needle << "' in '" << InvalidMessage(q) << "'";
  }
}

TEST(ActuatorGuard, ConstructorValidatesParamsAndMode) {
  EXPECT_THROW(ActuatorGuard(GuardParams{}, Mode::kStandby, 0), std::invalid_argument);
  try {
    ActuatorGuard g(Params(), static_cast<Mode>(7), 0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("initial mode 7"), std::string::npos) << e.what();
  }
}

TEST(RejectName, NamesEveryReason) {
  EXPECT_STREQ(RejectName(Reject::kNone), "none");
  EXPECT_STREQ(RejectName(Reject::kNonFinite), "non_finite");
  EXPECT_STREQ(RejectName(Reject::kImplausible), "implausible");
  EXPECT_STREQ(RejectName(Reject::kFuture), "future");
  EXPECT_STREQ(RejectName(Reject::kStale), "stale");
  EXPECT_STREQ(RejectName(Reject::kDuplicate), "duplicate");
  EXPECT_STREQ(RejectName(Reject::kCount), "unknown");
}

// ---------------------------------------------------------------- watchdog tiers

TEST(ActuatorGuard, GapHoldsTheLastForceAndTripsOnlyAtTheHoldTime) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  ASSERT_TRUE(g.OnCommand(Cmd(0, 100.0), 0, 0).applied);
  EXPECT_FALSE(g.GapBegan(kGap - 1));
  EXPECT_FALSE(g.holding());
  EXPECT_TRUE(g.GapBegan(kGap));
  EXPECT_TRUE(g.holding());
  EXPECT_FALSE(g.GapBegan(kGap + kMs));  // reported once
  EXPECT_EQ(g.gaps(), 1u);
  EXPECT_EQ(g.Force(kGap), 100.0);
  EXPECT_EQ(g.Force(kHold - 1), 100.0);  // the hold tier: the force stays
  EXPECT_FALSE(g.Check(kHold - 1));
  EXPECT_EQ(g.mode(), Mode::kActive);
  EXPECT_EQ(g.tripped_at_ns(), -1);
  EXPECT_TRUE(g.Check(kHold));
  EXPECT_EQ(g.mode(), Mode::kSafe);
  EXPECT_EQ(g.tripped_at_ns(), kHold);
  EXPECT_FALSE(g.holding());
  EXPECT_FALSE(g.Check(kHold));
  EXPECT_FALSE(g.Check(1000 * kMs));
  EXPECT_EQ(g.gaps(), 1u);
}

TEST(ActuatorGuard, WatchdogCountsFromTheLastAppliedCommandInTheLoop) {
  Plant p(Mode::kActive);
  p.Run(20, 100.0);  // last command at 20 ms
  for (int i = 1; i <= 49; ++i) EXPECT_EQ(p.Step(), 100.0) << "i = " << i;
  EXPECT_EQ(p.trips, 0);
  EXPECT_EQ(p.gaps, 1);
  EXPECT_EQ(p.guard.mode(), Mode::kActive);
  p.Step();  // 70 ms
  EXPECT_EQ(p.trips, 1);
  EXPECT_EQ(p.guard.tripped_at_ns(), 70 * kMs);
  for (int i = 0; i < 1000; ++i) p.Step();
  EXPECT_EQ(p.trips, 1);
  EXPECT_EQ(p.gaps, 1);
}

TEST(ActuatorGuard, WatchdogCountsFromEngagement) {
  ActuatorGuard g(Params(), Mode::kStandby, 0);
  EXPECT_FALSE(g.Check(1000 * kMs));  // no watchdog in STANDBY
  EXPECT_FALSE(g.GapBegan(1000 * kMs));
  g.Direct(Mode::kActive, 100 * kMs);
  EXPECT_FALSE(g.GapBegan(100 * kMs + kGap - 1));
  EXPECT_TRUE(g.GapBegan(100 * kMs + kGap));
  EXPECT_FALSE(g.Check(100 * kMs + kHold - 1));
  EXPECT_TRUE(g.Check(100 * kMs + kHold));
  EXPECT_EQ(g.tripped_at_ns(), 100 * kMs + kHold);
}

TEST(ActuatorGuard, WatchdogAppliesInDegraded) {
  ActuatorGuard g(Params(), Mode::kDegraded, 0);
  EXPECT_TRUE(g.GapBegan(kGap));
  EXPECT_EQ(g.mode(), Mode::kDegraded);
  EXPECT_FALSE(g.Check(kHold - 1));
  EXPECT_TRUE(g.Check(kHold));
  EXPECT_EQ(g.mode(), Mode::kSafe);
}

TEST(ActuatorGuard, ACommandInTheHoldEndsTheGapAndRestartsTheWatchdog) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  ASSERT_TRUE(g.OnCommand(Cmd(0, 100.0), 0, 0).applied);
  ASSERT_TRUE(g.GapBegan(kGap));
  ASSERT_TRUE(g.OnCommand(Cmd(30, -200.0), 30, 30 * kMs).applied);
  EXPECT_FALSE(g.holding());
  EXPECT_EQ(g.Force(30 * kMs), -200.0);
  EXPECT_FALSE(g.Check(30 * kMs + kHold - 1));
  EXPECT_TRUE(g.GapBegan(30 * kMs + kGap));  // a new gap, counted again
  EXPECT_EQ(g.gaps(), 2u);
  EXPECT_TRUE(g.Check(30 * kMs + kHold));
}

TEST(ActuatorGuard, RepeatedGapsShorterThanTheHoldNeverTrip) {
  // A host that stalls the loop for 40 ms again and again: every gap is held, none trips.
  Plant p = SteadyActive(300.0);
  for (int episode = 0; episode < 100; ++episode) {
    for (int i = 0; i < 39; ++i) EXPECT_EQ(p.Step(), 300.0);
    EXPECT_EQ(p.Step(300.0), 300.0);
  }
  EXPECT_EQ(p.trips, 0);
  EXPECT_EQ(p.gaps, 100);
  EXPECT_EQ(p.guard.mode(), Mode::kActive);
}

TEST(ActuatorGuard, HoldEqualToGapTripsAtOnce) {
  GuardParams q = Params();
  q.hold_ns = q.gap_ns;  // no hold tier
  ActuatorGuard g(q, Mode::kActive, 0);
  EXPECT_TRUE(g.Check(kGap));
  EXPECT_TRUE(g.GapBegan(kGap));
  EXPECT_EQ(g.mode(), Mode::kSafe);
}

TEST(ActuatorGuard, LateCommandDoesNotReviveAGuardWhoseReleaseHasEnded) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  ASSERT_TRUE(g.OnCommand(Cmd(0, 100.0), 0, 0).applied);
  g.Force(kHold);  // the trip, detected here
  const std::int64_t t = kHold + kRelease;
  const Verdict v = g.OnCommand(Cmd(t / kMs, 100.0), t / kMs, t);
  EXPECT_FALSE(v.applied);
  EXPECT_EQ(v.reject, Reject::kNone);
  EXPECT_EQ(g.mode(), Mode::kSafe);
  EXPECT_EQ(g.last_valid_ns(), t);
  EXPECT_FALSE(g.RodeThrough());
  EXPECT_TRUE(g.Check(t));  // the trip detected by Force is still reported once
  EXPECT_FALSE(g.Check(t + kMs));
}

TEST(ActuatorGuard, ATripDetectedLateStartsItsReleaseWhenDetected) {
  // The host stalled the loop for 600 ms: the silence is judged at the wake-up, and the held
  // force is released from then on, never dropped at once.
  ActuatorGuard g(Params(), Mode::kActive, 0);
  ASSERT_TRUE(g.OnCommand(Cmd(0, 100.0), 0, 0).applied);
  const std::int64_t wake = 600 * kMs;
  EXPECT_EQ(g.Force(wake), 100.0);
  EXPECT_EQ(g.mode(), Mode::kSafe);
  EXPECT_EQ(g.tripped_at_ns(), wake);
  EXPECT_NEAR(g.Force(wake + kRelease / 2), 50.0, kTol);
}

TEST(ActuatorGuard, CommandJustBeforeTheHoldTimeKeepsItAlive) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  ASSERT_TRUE(g.OnCommand(Cmd(0, 100.0), 0, 0).applied);
  ASSERT_TRUE(g.OnCommand(Cmd(49, 100.0), 49, kHold - 1).applied);
  EXPECT_FALSE(g.Check(2 * kHold - 2));
  EXPECT_TRUE(g.Check(2 * kHold - 1));
}

TEST(ActuatorGuard, TripIsReportedOnceEvenIfForceDetectedIt) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  g.Force(kHold + 2 * kMs);
  EXPECT_EQ(g.mode(), Mode::kSafe);
  EXPECT_EQ(g.tripped_at_ns(), kHold + 2 * kMs);
  EXPECT_TRUE(g.Check(kHold + 3 * kMs));
  EXPECT_FALSE(g.Check(kHold + 4 * kMs));
}

TEST(ActuatorGuard, DirectedSafeIsNotALocalTrip) {
  Plant p = SteadyActive(100.0);
  p.guard.Direct(Mode::kSafe, p.t);
  EXPECT_EQ(p.guard.mode(), Mode::kSafe);
  EXPECT_FALSE(p.guard.Check(p.t + kMs));
  EXPECT_EQ(p.guard.tripped_at_ns(), -1);
  EXPECT_FALSE(p.guard.can_ride_through(p.t + kMs));
}

TEST(ActuatorGuard, DirectiveReengagesAfterALocalTrip) {
  Plant p = SteadyActive(100.0);
  for (int i = 0; i < 50; ++i) p.Step();
  ASSERT_EQ(p.trips, 1);
  p.guard.Direct(Mode::kActive, p.t + kMs);
  EXPECT_EQ(p.guard.mode(), Mode::kActive);
  EXPECT_EQ(p.guard.tripped_at_ns(), p.t);  // unchanged: the time of the last trip
}

// ---------------------------------------------------------------- ride-through

/// SteadyActive(force) left silent until it trips; returns the plant at the trip.
Plant Tripped(double force_n, Mode m = Mode::kActive) {
  Plant p = SteadyActive(force_n);
  if (m != Mode::kActive) {
    p.guard.Direct(m, p.t);
    p.Run(600, force_n);
  }
  while (p.trips == 0) p.Step();
  return p;
}

TEST(ActuatorGuard, CommandsReturningDuringTheReleaseRideThroughBumplessly) {
  Plant p = Tripped(600.0);
  const std::int64_t t_s = p.t;
  for (int i = 1; i <= 100; ++i) EXPECT_NEAR(p.Step(), Release(600.0, i * kMs), kTol);
  ASSERT_TRUE(p.guard.can_ride_through(p.t));
  const double from = Release(600.0, 101 * kMs);  // the force when the command arrives
  const double f = p.Step(200.0);  // commands are back
  EXPECT_TRUE(p.last.applied);
  EXPECT_EQ(p.guard.mode(), Mode::kActive);
  EXPECT_TRUE(p.guard.RodeThrough());
  EXPECT_FALSE(p.guard.RodeThrough());  // reported once
  EXPECT_EQ(p.guard.ride_throughs(), 1u);
  EXPECT_NEAR(f, from, kTol);  // blends from the force being applied: no step
  const std::int64_t t_e = p.t;
  double prev = f;
  for (int i = 1; i <= 100; ++i) {
    const double g = p.Step(200.0);
    EXPECT_NEAR(g, Blend(from, 200.0, i * kMs), kTol) << "i = " << i;
    EXPECT_LE(std::abs(g - prev), 0.05 * kLimit);
    prev = g;
  }
  EXPECT_EQ(p.trips, 1);
  EXPECT_GT(t_e, t_s);
}

TEST(ActuatorGuard, RideThroughReturnsToDegraded) {
  Plant p = Tripped(300.0, Mode::kDegraded);
  p.Run(10, 0.0);
  // Run() commanded 0 N from the first period on: the first one rode through.
  EXPECT_EQ(p.guard.mode(), Mode::kDegraded);
  EXPECT_EQ(p.guard.ride_throughs(), 1u);
}

TEST(ActuatorGuard, NoRideThroughOnceTheReleaseHasEnded) {
  Plant p = Tripped(600.0);
  for (int i = 0; i < kRelease / kMs; ++i) p.Step();
  EXPECT_FALSE(p.guard.can_ride_through(p.t));
  EXPECT_EQ(p.Step(200.0), 0.0);
  EXPECT_FALSE(p.last.applied);
  EXPECT_EQ(p.guard.mode(), Mode::kSafe);
  EXPECT_EQ(p.guard.ride_throughs(), 0u);
}

TEST(ActuatorGuard, ADirectedSafeDuringTheReleaseNeverRidesBack) {
  for (const Mode directed : {Mode::kSafe, Mode::kStandby}) {
    Plant p = Tripped(600.0);
    const std::int64_t t_s = p.t;
    p.Step();
    p.guard.Direct(directed, p.t);
    EXPECT_FALSE(p.guard.can_ride_through(p.t));
    for (int i = 2; i <= 100; ++i) {
      const double f = p.Step(200.0);
      EXPECT_NEAR(f, Release(600.0, p.t - t_s), kTol);  // the release goes on
      EXPECT_FALSE(p.last.applied);
    }
    EXPECT_EQ(p.guard.mode(), directed);
    EXPECT_EQ(p.guard.ride_throughs(), 0u);
  }
}

TEST(ActuatorGuard, OnlyTheOwnerOrAHigherPriorityRidesThrough) {
  Plant p = Tripped(600.0);
  p.Step(100.0, 1);  // the standby (lower priority) while the primary owned
  EXPECT_FALSE(p.last.applied);
  EXPECT_EQ(p.guard.mode(), Mode::kSafe);
  p.Step(100.0, 0);
  EXPECT_TRUE(p.last.applied);
  EXPECT_EQ(p.guard.mode(), Mode::kActive);
}

TEST(ActuatorGuard, InvalidCommandsDoNotRideThrough) {
  Plant p = Tripped(600.0);
  p.Step(kNaN);
  p.Step(10.0 * kLimit);
  EXPECT_EQ(p.guard.mode(), Mode::kSafe);
  const Verdict v = p.guard.OnCommand(Cmd(p.k + 1, 1.0), p.k, p.t);  // from the future
  EXPECT_EQ(v.reject, Reject::kFuture);
  EXPECT_EQ(p.guard.mode(), Mode::kSafe);
  EXPECT_EQ(p.guard.ride_throughs(), 0u);
}

// ---------------------------------------------------------------- release and blend

TEST(ActuatorGuard, LocalTripReleasesAlongARaisedCosine) {
  Plant p = SteadyActive(600.0);
  ASSERT_NEAR(p.guard.Force(p.t), 600.0, kTol);
  for (int i = 0; i < 49; ++i) EXPECT_NEAR(p.Step(), 600.0, kTol);  // held
  EXPECT_NEAR(p.Step(), 600.0, kTol);                               // trips now: release starts
  ASSERT_EQ(p.trips, 1);
  for (int i = 1; i <= 700; ++i) {
    EXPECT_NEAR(p.Step(), Release(600.0, i * kMs), kTol) << "i = " << i;
  }
  EXPECT_EQ(p.guard.Force(p.t), 0.0);
  EXPECT_EQ(p.guard.Force(p.t + 10'000 * kMs), 0.0);
}

TEST(ActuatorGuard, ReleaseReachesZeroExactlyAtReleaseTime) {
  Plant p = SteadyActive(-750.0);
  const std::int64_t t_s = p.t + kMs / 3;
  p.guard.Direct(Mode::kSafe, t_s);
  EXPECT_NEAR(p.guard.Force(t_s), -750.0, kTol);
  EXPECT_NEAR(p.guard.Force(t_s + kRelease / 2), -375.0, kTol);
  EXPECT_LT(p.guard.Force(t_s + kRelease - kMs), 0.0);
  EXPECT_EQ(p.guard.Force(t_s + kRelease), 0.0);
  EXPECT_EQ(p.guard.Force(t_s + kRelease + kMs), 0.0);
}

TEST(ActuatorGuard, ReleaseIsContinuousInForceAndRate) {
  // Rate: the first and the last steps of the release are nearly flat; the largest step is
  // the raised cosine's peak slope, π f_s / (2 release) per period; the rate itself changes
  // by at most its derivative's bound, π² f_s / (2 release²) per period squared.
  constexpr double kF = 900.0;
  Plant p = SteadyActive(kF);
  const std::int64_t t_s = p.t;
  p.guard.Direct(Mode::kSafe, t_s);
  const double rel = static_cast<double>(kRelease / kMs);
  double prev = kF, prev_rate = 0.0, max_step = 0.0, max_accel = 0.0;
  for (int i = 1; i <= kRelease / kMs; ++i) {
    const double f = p.Step();
    const double rate = f - prev;
    max_step = std::max(max_step, std::abs(rate));
    max_accel = std::max(max_accel, std::abs(rate - prev_rate));
    if (i == 1) {
      EXPECT_LT(std::abs(rate), 1e-4 * kF);
    }
    prev = f;
    prev_rate = rate;
  }
  EXPECT_EQ(prev, 0.0);
  EXPECT_LT(std::abs(prev_rate), 1e-4 * kF);
  EXPECT_LE(max_step, M_PI * kF / (2.0 * rel) + kTol);
  EXPECT_LE(max_accel, M_PI * M_PI * kF / (2.0 * rel * rel) * 1.01);
}

TEST(ActuatorGuard, RepeatedSafeAndStandbyDoNotRestartTheRelease) {
  Plant p = SteadyActive(600.0);
  const std::int64_t t_s = p.t;
  p.guard.Direct(Mode::kSafe, t_s);
  EXPECT_NEAR(p.guard.Force(t_s + kRelease / 2), 300.0, kTol);
  p.guard.Direct(Mode::kSafe, t_s + kRelease / 2);
  EXPECT_NEAR(p.guard.Force(t_s + 180 * kMs), Release(600.0, 180 * kMs), kTol);
  p.guard.Direct(Mode::kStandby, t_s + 180 * kMs);
  EXPECT_EQ(p.guard.mode(), Mode::kStandby);
  EXPECT_NEAR(p.guard.Force(t_s + 240 * kMs), Release(600.0, 240 * kMs), kTol);
  p.guard.Direct(Mode::kSafe, t_s + 240 * kMs);
  EXPECT_NEAR(p.guard.Force(t_s + 270 * kMs), Release(600.0, 270 * kMs), kTol);
  EXPECT_EQ(p.guard.Force(t_s + kRelease), 0.0);
}

TEST(ActuatorGuard, StandbyReleasesLikeSafe) {
  Plant p = SteadyActive(400.0);
  const std::int64_t t_s = p.t;
  p.guard.Direct(Mode::kStandby, t_s);
  for (int i = 0; i <= 600; i += 7) {
    EXPECT_NEAR(p.guard.Force(t_s + i * kMs), Release(400.0, i * kMs), kTol);
  }
}

TEST(ActuatorGuard, EngagingBlendsSmoothlyFromZeroToTheCommands) {
  Plant p(Mode::kStandby);
  p.Run(10, 400.0);  // valid, counted as flowing, not applied
  EXPECT_EQ(p.guard.Force(p.t), 0.0);
  EXPECT_EQ(p.guard.last_valid_ns(), p.t);
  const std::int64_t t_e = p.t;
  p.guard.Direct(Mode::kActive, t_e);
  EXPECT_EQ(p.guard.Force(t_e), 0.0);  // the previous commands are forgotten
  for (int i = 1; i <= 70; ++i) {
    EXPECT_NEAR(p.Step(400.0), Blend(0.0, 400.0, i * kMs), kTol) << "i = " << i;
  }
  EXPECT_EQ(p.trips, 0);
}

TEST(ActuatorGuard, InitialActiveAppliesCommandsAtOnce) {
  Plant p(Mode::kActive);
  for (int i = 1; i <= 60; ++i) EXPECT_EQ(p.Step(500.0), 500.0) << "i = " << i;
}

TEST(ActuatorGuard, EngagingMidReleaseBlendsFromTheHeldForce) {
  Plant p = SteadyActive(800.0);
  p.guard.Direct(Mode::kSafe, p.t);
  for (int i = 1; i <= 200; ++i) EXPECT_NEAR(p.Step(), Release(800.0, i * kMs), kTol);
  const double held = Release(800.0, 200 * kMs);
  p.guard.Direct(Mode::kActive, p.t);
  EXPECT_NEAR(p.guard.Force(p.t), held, kTol);
  for (int i = 1; i <= 60; ++i) {
    EXPECT_NEAR(p.Step(-300.0), Blend(held, -300.0, i * kMs), kTol) << "i = " << i;
  }
  EXPECT_EQ(p.trips, 0);
}

TEST(ActuatorGuard, EngagingHoldsTheForceUntilACommandComes) {
  Plant p = SteadyActive(800.0);
  p.guard.Direct(Mode::kSafe, p.t);
  for (int i = 0; i < 100; ++i) p.Step();
  const double held = p.guard.Force(p.t);
  p.guard.Direct(Mode::kActive, p.t);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(p.Step(), held, kTol);  // nothing moves, no jump to 0
  p.guard.Direct(Mode::kSafe, p.t);
  for (int i = 0; i < 600; ++i) p.Step();
  p.guard.Direct(Mode::kActive, p.t);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(p.Step(), 0.0);  // the command from before is forgotten
}

TEST(ActuatorGuard, StepPerPeriodDuringBlendAndReleaseIsBelowFivePercentOfLimit) {
  constexpr double kCmd = 0.9 * kLimit;
  constexpr double kMaxStep = 0.05 * kLimit;
  Plant p(Mode::kStandby);
  p.guard.Direct(Mode::kActive, p.t);
  double prev = p.guard.Force(p.t);
  double max_step = 0.0;
  for (int i = 0; i < 100; ++i) {
    const double f = p.Step(kCmd);
    max_step = std::max(max_step, std::abs(f - prev));
    prev = f;
  }
  EXPECT_NEAR(prev, kCmd, kTol);
  EXPECT_LE(max_step, kMaxStep);
  EXPECT_NEAR(max_step, M_PI * kCmd / 100.0, 1e-3 * kCmd);  // the blend's peak slope × 1 ms

  p.guard.Direct(Mode::kSafe, p.t);
  max_step = 0.0;
  for (int i = 0; i < 600; ++i) {
    const double f = p.Step();
    max_step = std::max(max_step, std::abs(f - prev));
    prev = f;
  }
  EXPECT_EQ(prev, 0.0);
  EXPECT_LE(max_step, kMaxStep);
  EXPECT_NEAR(max_step, M_PI * kCmd / (2.0 * (kRelease / kMs)), 1e-3 * kCmd);
}

TEST(ActuatorGuard, StepDuringReversalFromReleaseToOppositeCommandIsBounded) {
  Plant p = SteadyActive(-0.9 * kLimit);
  p.guard.Direct(Mode::kSafe, p.t);
  double prev = p.guard.Force(p.t);
  double max_step = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double f = p.Step();
    max_step = std::max(max_step, std::abs(f - prev));
    prev = f;
  }
  p.guard.Direct(Mode::kActive, p.t);
  for (int i = 0; i < 100; ++i) {
    const double f = p.Step(0.9 * kLimit);
    max_step = std::max(max_step, std::abs(f - prev));
    prev = f;
  }
  EXPECT_NEAR(prev, 0.9 * kLimit, kTol);
  // The blend's peak slope over the whole reversal (1.8 × the limit) in one period.
  EXPECT_LE(max_step, M_PI / 2.0 * 1.8 * kLimit / (kBlend / kMs) + kTol);
}

// ---------------------------------------------------------------- limits and saturation

TEST(ActuatorGuard, CommandsBeyondTheLimitAreClampedAndCountedAsSaturated) {
  Plant p = SteadyActive(100.0);
  const std::uint64_t before = p.guard.saturated_periods();
  EXPECT_EQ(before, 0u);
  EXPECT_EQ(p.Step(1500.0), kLimit);
  EXPECT_TRUE(p.last.applied);
  EXPECT_EQ(p.Step(-2000.0), -kLimit);  // exactly reject_factor × limit is still plausible
  EXPECT_TRUE(p.last.applied);
  EXPECT_EQ(p.Step(kLimit), kLimit);  // at the limit: not clamped
  EXPECT_EQ(p.guard.saturated_periods(), 2u);
  p.guard.Force(p.t);  // extra Force calls do not count; EndPeriod does
  EXPECT_EQ(p.guard.saturated_periods(), 2u);
}

TEST(ActuatorGuard, EndPeriodCountsOnlyClampedPeriods) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  g.EndPeriod();
  EXPECT_EQ(g.saturated_periods(), 0u);
  ASSERT_TRUE(g.OnCommand(Cmd(1, 1200.0), 1, kMs).applied);
  g.Force(kMs);
  g.EndPeriod();
  g.EndPeriod();  // the last commanded value is still the clamped one
  EXPECT_EQ(g.saturated_periods(), 2u);
  ASSERT_TRUE(g.OnCommand(Cmd(2, 900.0), 2, 2 * kMs).applied);
  g.Force(2 * kMs);
  g.EndPeriod();
  EXPECT_EQ(g.saturated_periods(), 2u);
}

TEST(ActuatorGuard, SafeAndStandbyAreNeverSaturated) {
  Plant p = SteadyActive(1500.0);
  const std::uint64_t before = p.guard.saturated_periods();
  p.guard.Direct(Mode::kSafe, p.t);
  for (int i = 0; i < 10; ++i) p.Step(1500.0);
  EXPECT_EQ(p.guard.saturated_periods(), before);
}

TEST(ActuatorGuard, DegradedLimitIsAFractionOfTheLimit) {
  Plant p(Mode::kDegraded);
  EXPECT_EQ(p.guard.limit_n(0), 500.0);
  EXPECT_NEAR(p.Run(60, 700.0), 500.0, kTol);
  EXPECT_NEAR(p.Run(1, -700.0), -500.0, kTol);
  EXPECT_NEAR(p.Run(1, 300.0), 300.0, kTol);
  EXPECT_NEAR(p.Run(1, -499.0), -499.0, kTol);
}

TEST(ActuatorGuard, DegradingSlewsTheLimitDownAndActiveSlewsItBackUp) {
  Plant p = SteadyActive(900.0);
  const std::uint64_t sat0 = p.guard.saturated_periods();
  const std::int64_t t_d = p.t;
  p.guard.Direct(Mode::kDegraded, t_d);
  EXPECT_EQ(p.guard.limit_n(t_d), kLimit);
  double prev = 900.0;
  for (int i = 1; i <= 40; ++i) {
    const double lim = std::max(500.0, kLimit - 20.0 * i);  // force_limit_n per 50 ms
    EXPECT_NEAR(p.guard.limit_n(p.t + kMs), lim, kTol);
    const double f = p.Step(900.0);
    EXPECT_NEAR(f, std::min(900.0, lim), kTol) << "i = " << i;
    EXPECT_LE(std::abs(f - prev), 20.0 + kTol);
    prev = f;
  }
  EXPECT_EQ(p.guard.saturated_periods() - sat0, 35u);  // limit below 900 from i = 6 on

  const std::int64_t t_a = p.t;
  p.guard.Direct(Mode::kActive, t_a);
  for (int i = 1; i <= 40; ++i) {
    const double lim = std::min(kLimit, 500.0 + 20.0 * i);
    EXPECT_NEAR(p.guard.limit_n(p.t + kMs), lim, kTol);
    EXPECT_NEAR(p.Step(900.0), std::min(900.0, lim), kTol) << "i = " << i;
  }
  EXPECT_EQ(p.trips, 0);
}

TEST(ActuatorGuard, DegradingDuringTheSlewReversesFromTheCurrentLimit) {
  Plant p = SteadyActive(100.0);
  p.guard.Direct(Mode::kDegraded, p.t);
  p.Run(10, 100.0);
  EXPECT_NEAR(p.guard.limit_n(p.t), 800.0, kTol);
  p.guard.Direct(Mode::kActive, p.t);
  EXPECT_NEAR(p.guard.limit_n(p.t), 800.0, kTol);
  EXPECT_NEAR(p.guard.limit_n(p.t + 5 * kMs), 900.0, kTol);
  EXPECT_NEAR(p.guard.limit_n(p.t + 10 * kMs), kLimit, kTol);
}

TEST(ActuatorGuard, SafeDuringTheSlewNeverExceedsTheLimit) {
  // Degrade with a large force, then trip: the limit stays where it was at the transition.
  Plant p = SteadyActive(kLimit);
  p.guard.Direct(Mode::kDegraded, p.t);
  p.Run(5, kLimit);
  p.guard.Direct(Mode::kSafe, p.t);
  const double lim = p.guard.limit_n(p.t);
  EXPECT_NEAR(lim, 900.0, kTol);
  for (int i = 0; i < 60; ++i) {
    const double f = p.Step();
    EXPECT_LE(std::abs(f), p.guard.limit_n(p.t));
    EXPECT_EQ(p.guard.limit_n(p.t), lim);
  }
}

TEST(ActuatorGuard, EngagingDegradedFromStandbyStaysWithinTheLimit) {
  Plant p(Mode::kStandby);
  p.guard.Direct(Mode::kDegraded, p.t);
  double prev = 0.0;
  for (int i = 0; i < 100; ++i) {
    const double f = p.Step(0.9 * kLimit);
    EXPECT_LE(std::abs(f), p.guard.limit_n(p.t));
    EXPECT_LE(std::abs(f - prev), 0.05 * kLimit);
    prev = f;
  }
  EXPECT_NEAR(prev, 500.0, kTol);
}

// ---------------------------------------------------------------- rejections

TEST(ActuatorGuard, NonFiniteCommandsAreRejectedAndNeverApplied) {
  Plant p = SteadyActive(500.0);
  const std::int64_t last_valid = p.guard.last_valid_ns();
  for (const double bad : {kNaN, kInf, -kInf}) {
    const Verdict v = p.guard.OnCommand(Cmd(p.k + 1, bad), p.k + 1, p.t + 1);
    EXPECT_FALSE(v.applied);
    EXPECT_EQ(v.reject, Reject::kNonFinite);
  }
  EXPECT_EQ(p.guard.rejected(Reject::kNonFinite), 3u);
  EXPECT_EQ(p.guard.rejected_total(), 3u);
  EXPECT_EQ(p.guard.last_valid_ns(), last_valid);
  EXPECT_EQ(p.guard.last_applied_k(), p.k);
  EXPECT_NEAR(p.guard.Force(p.t + 1), 500.0, kTol);
}

TEST(ActuatorGuard, ImplausibleCommandsAreRejected) {
  Plant p = SteadyActive(500.0);
  for (const double bad : {2000.001, -2000.001, 1e12, -1e300}) {
    const Verdict v = p.guard.OnCommand(Cmd(p.k + 1, bad), p.k + 1, p.t + 1);
    EXPECT_FALSE(v.applied);
    EXPECT_EQ(v.reject, Reject::kImplausible);
  }
  EXPECT_EQ(p.guard.rejected(Reject::kImplausible), 4u);
  EXPECT_NEAR(p.guard.Force(p.t + 1), 500.0, kTol);
}

TEST(ActuatorGuard, FutureCommandsAreRejected) {
  Plant p = SteadyActive(500.0);
  const Verdict v = p.guard.OnCommand(Cmd(p.k + 1, 100.0), p.k, p.t + 1);
  EXPECT_FALSE(v.applied);
  EXPECT_EQ(v.reject, Reject::kFuture);
  EXPECT_EQ(p.guard.rejected(Reject::kFuture), 1u);
  EXPECT_EQ(p.guard.last_applied_k(), p.k);
  EXPECT_NEAR(p.guard.Force(p.t + 1), 500.0, kTol);
}

TEST(ActuatorGuard, CommandsOlderThanMaxAgeAreStale) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  const Verdict old = g.OnCommand(Cmd(79, 100.0), 100, kMs);  // 79 + 20 < 100
  EXPECT_FALSE(old.applied);
  EXPECT_EQ(old.reject, Reject::kStale);
  EXPECT_EQ(g.rejected(Reject::kStale), 1u);
  EXPECT_FALSE(g.has_applied());
  EXPECT_EQ(g.last_valid_ns(), -1);
  EXPECT_TRUE(g.OnCommand(Cmd(80, 100.0), 100, kMs).applied);  // exactly max_age old
  EXPECT_EQ(g.last_applied_k(), 80u);
}

TEST(ActuatorGuard, AgeCheckDoesNotUnderflowNearSampleZero) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  EXPECT_TRUE(g.OnCommand(Cmd(0, 1.0), 5, kMs).applied);
  GuardParams p = Params();
  p.max_age_samples = 0;
  ActuatorGuard strict(p, Mode::kActive, 0);
  EXPECT_EQ(strict.OnCommand(Cmd(4, 1.0), 5, kMs).reject, Reject::kStale);
  EXPECT_TRUE(strict.OnCommand(Cmd(5, 1.0), 5, kMs).applied);
}

TEST(ActuatorGuard, RepeatedOrOutOfOrderCommandsAreDuplicateOrStale) {
  Plant p = SteadyActive(500.0);
  const std::uint64_t k = p.k;
  const Verdict dup = p.guard.OnCommand(Cmd(k, 100.0), k, p.t + 1);
  EXPECT_FALSE(dup.applied);
  EXPECT_EQ(dup.reject, Reject::kDuplicate);
  const Verdict back = p.guard.OnCommand(Cmd(k - 3, 100.0), k, p.t + 1);
  EXPECT_FALSE(back.applied);
  EXPECT_EQ(back.reject, Reject::kStale);
  EXPECT_EQ(p.guard.rejected(Reject::kDuplicate), 1u);
  EXPECT_EQ(p.guard.rejected(Reject::kStale), 1u);
  EXPECT_EQ(p.guard.rejected_total(), 2u);
  EXPECT_NEAR(p.guard.Force(p.t + 1), 500.0, kTol);
}

TEST(ActuatorGuard, ValidationFollowsTheDocumentedOrder) {
  Plant p = SteadyActive(500.0);
  const std::uint64_t k = p.k;
  // Non-finite beats future; implausible beats future; age beats duplicate.
  EXPECT_EQ(p.guard.OnCommand(Cmd(k + 5, kNaN), k, p.t).reject, Reject::kNonFinite);
  EXPECT_EQ(p.guard.OnCommand(Cmd(k + 5, 1e9), k, p.t).reject, Reject::kImplausible);
  EXPECT_EQ(p.guard.OnCommand(Cmd(k + 5, 1.0), k, p.t).reject, Reject::kFuture);
  EXPECT_EQ(p.guard.OnCommand(Cmd(k, 1.0), k + 21, p.t).reject, Reject::kStale);
  EXPECT_EQ(p.guard.OnCommand(Cmd(k, 1.0), k + 20, p.t).reject, Reject::kDuplicate);
}

TEST(ActuatorGuard, RejectedCommandsDoNotFeedTheWatchdog) {
  Plant p = SteadyActive(500.0);
  const std::int64_t t_last = p.t;
  for (int i = 1; i <= 4; ++i) {
    const std::int64_t t = t_last + i * kMs;
    p.guard.OnCommand(Cmd(p.k + i, kNaN), p.k + i, t);
    p.guard.OnCommand(Cmd(p.k + i, 1e9), p.k + i, t);
    p.guard.OnCommand(Cmd(p.k + i + 1, 1.0), p.k + i, t);
    p.guard.OnCommand(Cmd(p.k, 1.0), p.k + i, t);
    EXPECT_FALSE(p.guard.Check(t));
  }
  EXPECT_EQ(p.guard.last_valid_ns(), t_last);
  EXPECT_EQ(p.guard.owner(), 0);
  EXPECT_TRUE(p.guard.GapBegan(t_last + kGap));
  EXPECT_TRUE(p.guard.Check(t_last + kHold));
  EXPECT_EQ(p.guard.rejected_total(), 16u);
}

TEST(ActuatorGuard, CommandsAreValidatedAndCountedInStandbyAndSafe) {
  for (const Mode m : {Mode::kStandby, Mode::kSafe}) {
    ActuatorGuard g(Params(), m, 0);
    EXPECT_EQ(g.OnCommand(Cmd(1, kNaN), 1, kMs).reject, Reject::kNonFinite);
    EXPECT_EQ(g.OnCommand(Cmd(1, 5000.0), 1, kMs).reject, Reject::kImplausible);
    EXPECT_EQ(g.OnCommand(Cmd(2, 1.0), 1, kMs).reject, Reject::kFuture);
    EXPECT_EQ(g.OnCommand(Cmd(1, 1.0), 30, kMs).reject, Reject::kStale);
    EXPECT_EQ(g.rejected_total(), 4u);
    EXPECT_EQ(g.last_valid_ns(), -1);
    const Verdict ok = g.OnCommand(Cmd(30, 1.0), 30, 2 * kMs);
    EXPECT_FALSE(ok.applied);
    EXPECT_EQ(ok.reject, Reject::kNone);
    EXPECT_FALSE(ok.took_over);
    EXPECT_EQ(g.last_valid_ns(), 2 * kMs);
    EXPECT_FALSE(g.has_applied());
    EXPECT_EQ(g.Force(2 * kMs), 0.0);
    EXPECT_EQ(g.mode(), m);
  }
}

TEST(ActuatorGuard, DuplicatesOfTheLastAppliedAreRejectedInSafe) {
  Plant p = SteadyActive(500.0);
  p.guard.Direct(Mode::kSafe, p.t);
  EXPECT_EQ(p.guard.OnCommand(Cmd(p.k, 1.0), p.k, p.t).reject, Reject::kDuplicate);
  EXPECT_EQ(p.guard.OnCommand(Cmd(p.k + 1, 1.0), p.k + 1, p.t).reject, Reject::kNone);
}

// ---------------------------------------------------------------- ownership

TEST(ActuatorGuard, HotStandbyIsIgnoredWhilePrimaryIsAliveWithoutErrors) {
  Plant p(Mode::kActive);
  for (int i = 0; i < 100; ++i) {
    p.t += kMs;
    ++p.k;
    // Both controllers command the same sample; arrival order varies.
    Verdict primary, standby;
    if (i % 2 == 0) {
      standby = p.guard.OnCommand(Cmd(p.k, 200.0, 1), p.k, p.t);
      primary = p.guard.OnCommand(Cmd(p.k, 100.0, 0), p.k, p.t);
    } else {
      primary = p.guard.OnCommand(Cmd(p.k, 100.0, 0), p.k, p.t);
      standby = p.guard.OnCommand(Cmd(p.k, 200.0, 1), p.k, p.t);
    }
    EXPECT_TRUE(primary.applied);
    EXPECT_FALSE(primary.took_over);
    EXPECT_FALSE(standby.applied);
    EXPECT_EQ(standby.reject, Reject::kNone);
    EXPECT_FALSE(standby.took_over);
    p.guard.Force(p.t);
    p.guard.EndPeriod();
    EXPECT_FALSE(p.guard.Check(p.t));
  }
  EXPECT_EQ(p.guard.owner(), 0);
  EXPECT_EQ(p.guard.standby_ignored(), 100u);
  EXPECT_EQ(p.guard.rejected_total(), 0u);
  EXPECT_NEAR(p.guard.Force(p.t), 100.0, kTol);
}

TEST(ActuatorGuard, StandbyTakesOverAfterTakeoverTimeOfPrimarySilence) {
  Plant p = SteadyActive(100.0);
  const std::int64_t t_last = p.t;
  const std::uint64_t k = p.k;
  EXPECT_FALSE(p.guard.OnCommand(Cmd(k + 1, 200.0, 1), k + 1, t_last + kMs).applied);
  EXPECT_FALSE(p.guard.OnCommand(Cmd(k + 2, 200.0, 1), k + 2, t_last + 2 * kMs).applied);
  EXPECT_FALSE(p.guard.OnCommand(Cmd(k + 3, 200.0, 1), k + 3, t_last + 3 * kMs - 1).applied);
  EXPECT_EQ(p.guard.standby_ignored(), 3u);
  EXPECT_EQ(p.guard.owner(), 0);
  const Verdict v = p.guard.OnCommand(Cmd(k + 3, 200.0, 1), k + 3, t_last + 3 * kMs);
  EXPECT_TRUE(v.applied);
  EXPECT_TRUE(v.took_over);
  EXPECT_EQ(p.guard.owner(), 1);
  EXPECT_EQ(p.guard.last_applied_k(), k + 3);
  EXPECT_NEAR(p.guard.Force(t_last + 3 * kMs), 200.0, kTol);
  EXPECT_EQ(p.guard.rejected_total(), 0u);

  // The standby now owns: its commands are applied and feed the watchdog.
  p.t = t_last + 3 * kMs;
  p.k = k + 3;
  for (int i = 0; i < 100; ++i) {
    EXPECT_NEAR(p.Step(250.0, 1), 250.0, kTol);
    EXPECT_TRUE(p.last.applied);
    EXPECT_FALSE(p.last.took_over);
  }
  EXPECT_EQ(p.trips, 0);
}

TEST(ActuatorGuard, PrimaryRegainsOwnershipImmediately) {
  Plant p = SteadyActive(100.0);
  p.t += 3 * kMs;
  p.k += 3;
  ASSERT_TRUE(p.guard.OnCommand(Cmd(p.k, 200.0, 1), p.k, p.t).took_over);
  p.Step(210.0, 1);
  ASSERT_EQ(p.guard.owner(), 1);
  const std::uint64_t ignored = p.guard.standby_ignored();

  p.Step(120.0, 0);
  EXPECT_TRUE(p.last.applied);
  EXPECT_TRUE(p.last.took_over);
  EXPECT_EQ(p.guard.owner(), 0);
  EXPECT_NEAR(p.guard.Force(p.t), 120.0, kTol);

  const Verdict standby = p.guard.OnCommand(Cmd(p.k + 1, 300.0, 1), p.k + 1, p.t + kMs);
  EXPECT_FALSE(standby.applied);
  EXPECT_EQ(p.guard.standby_ignored(), ignored + 1);
  EXPECT_EQ(p.guard.owner(), 0);
}

TEST(ActuatorGuard, TakeoverIsMeasuredFromCreationOrEngagementWithoutOwnerCommands) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  EXPECT_FALSE(g.OnCommand(Cmd(2, 10.0, 1), 2, 3 * kMs - 1).applied);
  EXPECT_TRUE(g.OnCommand(Cmd(3, 10.0, 1), 3, 3 * kMs).took_over);

  ActuatorGuard s(Params(), Mode::kStandby, 0);
  s.Direct(Mode::kActive, 100 * kMs);
  EXPECT_FALSE(s.OnCommand(Cmd(102, 10.0, 1), 102, 103 * kMs - 1).applied);
  EXPECT_EQ(s.standby_ignored(), 1u);
  const Verdict v = s.OnCommand(Cmd(103, 10.0, 1), 103, 103 * kMs);
  EXPECT_TRUE(v.applied);
  EXPECT_TRUE(v.took_over);
}

TEST(ActuatorGuard, EngagementResetsTheTakeoverReference) {
  Plant p(Mode::kStandby);
  // Long before engagement the primary was silent; that must not let the standby take over.
  p.t = 1000 * kMs;
  p.k = 1000;
  p.guard.Direct(Mode::kActive, p.t);
  EXPECT_FALSE(p.guard.OnCommand(Cmd(p.k + 1, 10.0, 1), p.k + 1, p.t + kMs).applied);
}

TEST(ActuatorGuard, InvalidPrimaryCommandsDoNotKeepItAlive) {
  Plant p = SteadyActive(100.0);
  const std::int64_t t_last = p.t;
  Verdict v;
  for (int i = 1; i <= 3; ++i) {
    const std::int64_t t = t_last + i * kMs;
    EXPECT_EQ(p.guard.OnCommand(Cmd(p.k + i, kNaN, 0), p.k + i, t).reject, Reject::kNonFinite);
    v = p.guard.OnCommand(Cmd(p.k + i, 50.0, 1), p.k + i, t);
    EXPECT_EQ(v.applied, i == 3) << "i = " << i;
  }
  EXPECT_TRUE(v.took_over);
  EXPECT_EQ(p.guard.owner(), 1);
}

TEST(ActuatorGuard, TakeoverStillRequiresANewerSample) {
  Plant p = SteadyActive(100.0);
  const std::uint64_t k = p.k;
  const std::int64_t t = p.t + 3 * kMs;
  EXPECT_EQ(p.guard.OnCommand(Cmd(k, 10.0, 1), k + 3, t).reject, Reject::kDuplicate);
  EXPECT_EQ(p.guard.OnCommand(Cmd(k - 1, 10.0, 1), k + 3, t).reject, Reject::kStale);
  EXPECT_EQ(p.guard.owner(), 0);
  EXPECT_TRUE(p.guard.OnCommand(Cmd(k + 1, 10.0, 1), k + 3, t).took_over);
  // The primary regaining is held to the same ordering.
  EXPECT_EQ(p.guard.OnCommand(Cmd(k + 1, 10.0, 0), k + 3, t).reject, Reject::kDuplicate);
  EXPECT_EQ(p.guard.owner(), 1);
  EXPECT_TRUE(p.guard.OnCommand(Cmd(k + 2, 10.0, 0), k + 3, t).took_over);
  EXPECT_EQ(p.guard.owner(), 0);
}

TEST(ActuatorGuard, OwnershipDoesNotChangeInSafeOrStandby) {
  for (const Mode m : {Mode::kSafe, Mode::kStandby}) {
    ActuatorGuard g(Params(), m, 0);
    const Verdict v = g.OnCommand(Cmd(10, 10.0, 1), 10, 10 * kMs);
    EXPECT_FALSE(v.applied);
    EXPECT_FALSE(v.took_over);
    EXPECT_EQ(v.reject, Reject::kNone);
    EXPECT_EQ(g.owner(), 0);
    EXPECT_EQ(g.standby_ignored(), 0u);
  }
}

TEST(ActuatorGuard, LowerNumberedSourcesHavePriority) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  ASSERT_TRUE(g.OnCommand(Cmd(3, 10.0, 1), 3, 3 * kMs).took_over);
  EXPECT_FALSE(g.OnCommand(Cmd(4, 10.0, 2), 4, 4 * kMs).applied);  // 1 is alive
  EXPECT_TRUE(g.OnCommand(Cmd(4, 10.0, 2), 4, 6 * kMs).took_over);
  EXPECT_EQ(g.owner(), 2);
  EXPECT_TRUE(g.OnCommand(Cmd(5, 10.0, 1), 5, 6 * kMs).took_over);
  EXPECT_EQ(g.owner(), 1);
}

TEST(ActuatorGuard, UnknownDirectiveMeansSafe) {
  Plant p = SteadyActive(100.0);
  p.guard.Direct(static_cast<Mode>(200), p.t);
  EXPECT_EQ(p.guard.mode(), Mode::kSafe);
  EXPECT_NEAR(p.guard.Force(p.t + kRelease / 2), 50.0, kTol);
}

TEST(ActuatorGuard, InitialSafeHoldsZeroUntilEngaged) {
  Plant p(Mode::kSafe);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(p.Step(500.0), 0.0);
  p.guard.Direct(Mode::kActive, p.t);
  EXPECT_NEAR(p.Step(500.0), Blend(0.0, 500.0, kMs), kTol);
}

// ---------------------------------------------------------------- properties

struct RandomRun {
  std::vector<double> forces;
  std::uint64_t sent = 0, applied = 0, rejected = 0, ignored = 0, not_engaged = 0, took_over = 0;
  std::uint64_t trips = 0;
  std::uint64_t ride_throughs = 0;
};

/// Random commands (valid, non-finite, implausible, future, stale, duplicate, from both
/// sources, with silences) and random directives at random times; checks the output contract
/// at every Force call.
RandomRun RunRandom(std::uint64_t seed, int steps) {
  // Short tiers, so that the random silences (up to 8 ms) make gaps, trips and ride-throughs.
  GuardParams params = Params();
  params.gap_ns = 4 * kMs;
  params.hold_ns = 6 * kMs;
  params.release_ns = 30 * kMs;
  const double degraded_limit = params.degraded_fraction * params.force_limit_n;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto chance = [&](double p) { return unit(rng) < p; };
  auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<std::uint64_t>(n)); };

  ActuatorGuard g(params, Mode::kStandby, 0);
  RandomRun run;
  std::int64_t t = 0;
  bool primary_alive = true, standby_alive = true;
  std::int64_t t_mode = 0;  // when the current mode was entered
  Mode observed = g.mode();
  std::int64_t t_disengaged = 0;
  std::int64_t t_check = -1;  // last Check call
  auto observe = [&] {
    const Mode m = g.mode();
    if (m == observed) return;
    const bool was_engaged = observed == Mode::kActive || observed == Mode::kDegraded;
    const bool engaged = m == Mode::kActive || m == Mode::kDegraded;
    if (was_engaged && !engaged) t_disengaged = t;
    observed = m;
    t_mode = t;
  };

  for (int step = 0; step < steps; ++step) {
    const double r = unit(rng);
    t += r < 0.94 ? kMs : r < 0.99 ? 1 + pick(static_cast<int>(kMs)) : (2 + pick(7)) * kMs;
    const std::uint64_t k = static_cast<std::uint64_t>(t / kMs);
    if (chance(0.01)) primary_alive = !primary_alive;
    if (chance(0.01)) standby_alive = !standby_alive;

    for (std::uint8_t source = 0; source < 2; ++source) {
      if (!(source == 0 ? primary_alive : standby_alive) || chance(0.05)) continue;
      GuardCommand c{.k = k, .force_n = (unit(rng) * 3.0 - 1.5) * kLimit, .source = source};
      const double kind = unit(rng);
      if (kind < 0.02)
        c.force_n = kNaN;
      else if (kind < 0.03)
        c.force_n = chance(0.5) ? kInf : -kInf;
      else if (kind < 0.06)
        c.force_n = (chance(0.5) ? 1 : -1) * (2.0 + 8.0 * unit(rng)) * kLimit;
      else if (kind < 0.08)
        c.k = k + 1 + pick(3);
      else if (kind < 0.11)
        c.k = k >= 30 ? k - pick(30) : k;
      const Verdict v = g.OnCommand(c, k, t);
      ++run.sent;
      if (v.applied) ++run.applied;
      if (v.reject != Reject::kNone) ++run.rejected;
      if (v.took_over) ++run.took_over;
      EXPECT_FALSE(v.applied && v.reject != Reject::kNone);
      EXPECT_FALSE(v.took_over && !v.applied);
      if (v.applied) {
        EXPECT_TRUE(std::isfinite(c.force_n));
        EXPECT_LE(std::abs(c.force_n), params.reject_factor * kLimit);
        EXPECT_EQ(g.last_applied_k(), c.k);
        EXPECT_EQ(g.owner(), c.source);
      }
      if (!v.applied && v.reject == Reject::kNone) {
        const bool engaged = g.mode() == Mode::kActive || g.mode() == Mode::kDegraded;
        ++(engaged ? run.ignored : run.not_engaged);
      }
      observe();
    }
    if (chance(0.003)) {
      const int m = pick(9);
      g.Direct(m < 8 ? static_cast<Mode>(m / 2) : static_cast<Mode>(42), t);
      observe();
    } else if (observed != Mode::kActive && observed != Mode::kDegraded && chance(0.01)) {
      g.Direct(chance(0.5) ? Mode::kActive : Mode::kDegraded, t);  // the supervisor re-engages
      observe();
    }

    const double f = g.Force(t);
    observe();
    run.forces.push_back(f);
    EXPECT_TRUE(std::isfinite(f)) << "t = " << t;
    EXPECT_LE(std::abs(f), g.limit_n(t)) << "t = " << t;
    EXPECT_LE(std::abs(f), kLimit) << "t = " << t;
    if (g.mode() == Mode::kDegraded && t - t_mode >= params.release_ns) {
      EXPECT_LE(std::abs(f), degraded_limit + kTol) << "t = " << t;
    }
    const bool engaged = g.mode() == Mode::kActive || g.mode() == Mode::kDegraded;
    if (g.RodeThrough()) ++run.ride_throughs;
    if (!engaged && t - t_disengaged >= params.release_ns) {
      EXPECT_EQ(f, 0.0) << "t = " << t;
    }
    g.EndPeriod();
    if (g.Check(t)) {
      // Detected in this step (possibly by OnCommand, before a re-engaging directive).
      ++run.trips;
      EXPECT_GT(g.tripped_at_ns(), t_check);
      EXPECT_LE(g.tripped_at_ns(), t);
    }
    t_check = t;
    observe();
  }
  EXPECT_EQ(run.rejected, g.rejected_total());
  EXPECT_EQ(run.ignored, g.standby_ignored());
  EXPECT_EQ(run.sent, run.applied + run.rejected + run.ignored + run.not_engaged);
  return run;
}

TEST(ActuatorGuardProperty, ForceIsAlwaysFiniteAndWithinTheLimit) {
  const RandomRun run = RunRandom(20240611, 200'000);
  // The run must have exercised every path for the property to mean something.
  EXPECT_GT(run.applied, 10'000u);
  EXPECT_GT(run.rejected, 1'000u);
  EXPECT_GT(run.ignored, 1'000u);
  EXPECT_GT(run.not_engaged, 1'000u);
  EXPECT_GT(run.took_over, 100u);
  EXPECT_GT(run.trips, 100u);
  EXPECT_GT(run.ride_throughs, 100u);
}

TEST(ActuatorGuardProperty, IsDeterministic) {
  const RandomRun a = RunRandom(7, 20'000);
  const RandomRun b = RunRandom(7, 20'000);
  ASSERT_EQ(a.forces.size(), b.forces.size());
  for (std::size_t i = 0; i < a.forces.size(); ++i) {
    ASSERT_EQ(std::bit_cast<std::uint64_t>(a.forces[i]), std::bit_cast<std::uint64_t>(b.forces[i]))
        << "i = " << i;
  }
}

TEST(ActuatorGuard, PerSampleMethodsDoNotAllocate) {
  ActuatorGuard g(Params(), Mode::kActive, 0);
  const std::uint64_t before = ThreadHeapAllocations();
  double sum = 0.0;
  for (std::uint64_t k = 1; k <= 10'000; ++k) {
    const std::int64_t t = static_cast<std::int64_t>(k) * kMs;
    g.OnCommand(Cmd(k, 100.0 * static_cast<double>(k % 7), 0), k, t);
    g.OnCommand(Cmd(k, kNaN, 1), k, t);
    if (k % 1000 == 0) g.Direct(k % 2000 == 0 ? Mode::kActive : Mode::kDegraded, t);
    sum += g.Force(t);
    g.EndPeriod();
    g.Check(t);
    g.GapBegan(t);
    g.RodeThrough();
    sum += static_cast<double>(g.rejected_total() + g.rejected(Reject::kNonFinite));
  }
  EXPECT_EQ(ThreadHeapAllocations(), before);
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace amdtdc::safety
