// PlantLoop driven in simulated time: every timing rule of the plant without a wall clock.
#include "amdtdc/loop/plant_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "amdtdc/common/alloc_counter.hpp"
#include "amdtdc/control/tdc.hpp"

namespace amdtdc::loop {
namespace {

constexpr std::int64_t kMs = 1'000'000;
using Kind = PlantEvent::Kind;
using Cause = PlantEvent::Cause;

const sim::SimSetup& Preset() {
  static const sim::SimSetup setup = sim::BuildSetup(
      config::LoadScenario(std::filesystem::path(AMDTDC_SOURCE_DIR) /
                               "deploy/scenarios/paper-5dof.yaml",
                           {{"sim.duration_s", "30"}}),
      false);
  return setup;
}

PlantLoopConfig Config(bool realtime, double force_limit_n = INFINITY) {
  PlantLoopConfig c;
  c.guard = GuardParamsOf(config::SafetyConfig{}, force_limit_n);
  c.realtime = realtime;
  return c;
}

/// Drives a loop period by period with the TDC law answering each output at a chosen offset
/// into its period (or not at all).
struct Driver {
  explicit Driver(bool realtime, PlantLoopConfig c = {})
      : loop(Preset(), c.guard.force_limit_n > 0 ? c : Config(realtime), safety::Mode::kActive, 0),
        law(Preset().tdc),
        wind(static_cast<std::size_t>(Preset().wind.columns())) {}

  /// Begins the next period on time and publishes its output; returns the output and its tick.
  std::pair<sim::PlantOutput, std::int64_t> Open() {
    const std::uint64_t k = loop.k();
    const std::int64_t tick = loop.TickOf(k);
    const sim::PlantOutput out =
        loop.Begin(tick, Preset().wind.RampedRow(static_cast<std::int64_t>(k), wind.data()));
    loop.Published(tick);
    return {out, tick};
  }
  PeriodReport Close() {
    const PeriodReport r = loop.End(loop.period_end_ns());
    PlantEvent e;
    while (loop.TakeEvent(e)) events.push_back(e);
    return r;
  }

  /// One period. answer_after_ns < 0: no command this period.
  PeriodReport Period(std::int64_t answer_after_ns, std::int64_t late_by_ns = 0) {
    const std::uint64_t k = loop.k();
    const std::int64_t tick = loop.TickOf(k) + late_by_ns;
    const sim::PlantOutput& out = loop.Begin(tick, Preset().wind.RampedRow(static_cast<std::int64_t>(k), wind.data()));
    loop.Published(tick);
    if (answer_after_ns >= 0) {
      const double f = law.Update(state, sim::Sample(out));
      last = loop.OnCommand({k, f, 0}, tick + answer_after_ns);
    }
    const PeriodReport r = loop.End(loop.period_end_ns());
    PlantEvent e;
    while (loop.TakeEvent(e)) events.push_back(e);
    return r;
  }

  int Count(Kind kind, safety::Alarm a = safety::Alarm::kCount, Cause c = Cause::kNone) const {
    int n = 0;
    for (const PlantEvent& e : events) {
      if (e.kind == kind && (kind != Kind::kAlarm || e.alarm == a) &&
          (kind == Kind::kAlarm || e.cause == c)) {
        ++n;
      }
    }
    return n;
  }

  PlantLoop loop;
  control::TdcController law;
  control::TdcState state;
  std::vector<double> wind;
  PlantLoop::CommandResult last;
  std::vector<PlantEvent> events;
};

TEST(PlantLoop, LockstepEqualsTheOfflineLoopBitForBit) {
  Driver d(false);
  const sim::SimSetup& s = Preset();
  const sim::Plant plant(s.discrete, s.actuator, s.wind.columns());
  sim::PlantState x = plant.InitialState();
  const control::TdcController law(s.tdc);
  control::TdcState ts;
  std::vector<double> wind(static_cast<std::size_t>(s.wind.columns()));
  for (std::int64_t k = 0; k < 15000; ++k) {
    const double* w = s.wind.RampedRow(k, wind.data());
    const sim::PlantOutput ref = plant.Output(x);
    const double f = law.Update(ts, sim::Sample(ref));
    plant.Step(x, f, w);
    const PeriodReport r = d.Period(0);
    ASSERT_EQ(r.output.accel_mps2, ref.accel_mps2) << "k = " << k;
    ASSERT_EQ(r.force_n, f) << "k = " << k;
    ASSERT_TRUE(d.loop.state().z == x.z) << "k = " << k;
  }
  EXPECT_TRUE(d.events.empty());
}

TEST(PlantLoop, RealtimeWithCommandsAtTheTickMatchesLockstep) {
  Driver rt(true), ls(false);
  double peak = 0.0, worst = 0.0;
  for (int k = 0; k < 15000; ++k) {
    const PeriodReport a = rt.Period(0), b = ls.Period(0);
    peak = std::max(peak, std::abs(b.output.accel_mps2));
    worst = std::max(worst, std::abs(a.output.accel_mps2 - b.output.accel_mps2));
  }
  EXPECT_LE(worst, 1e-9 * peak);
  EXPECT_EQ(rt.loop.overruns(), 0u);
  EXPECT_EQ(rt.loop.ledger().on_time(), 15000u);
}

TEST(PlantLoop, ACommandSwitchesTheForceWhenItArrives) {
  // Two loops, one whose commands arrive 0.4 ms into the period, one at its start: the
  // building integrates the old force until the arrival, so they differ, by an amount of the
  // order of the force change times 0.4 ms.
  Driver early(true), mid(true);
  double diff = 0.0;
  for (int k = 0; k < 12000; ++k) {
    early.Period(0);
    mid.Period(400'000);
    diff = std::max(diff, std::abs(early.loop.state().z[4] - mid.loop.state().z[4]));
  }
  EXPECT_GT(diff, 0.0);
  const PeriodReport r = mid.Period(400'000);
  EXPECT_TRUE(r.on_time);
  EXPECT_NEAR(r.latency_us, 400.0, 1e-6);
}

TEST(PlantLoop, AStallOfTheHostSlipsTheScheduleInsteadOfCrammingPeriods) {
  Driver d(true);
  for (int k = 0; k < 100; ++k) d.Period(300'000);
  const std::int64_t due = d.loop.TickOf(100);
  d.Period(300'000, 7 * kMs);  // woken 7 ms late
  EXPECT_EQ(d.loop.overruns(), 1u);
  EXPECT_EQ(d.loop.TickOf(101), due + 7 * kMs + kMs);
  d.Period(300'000, kMs / 3);  // a third of a period late: jitter, no slip
  EXPECT_EQ(d.loop.overruns(), 1u);
  EXPECT_EQ(d.loop.k(), 102u);
}

TEST(PlantLoop, AGapShorterThanTheHoldHoldsTheForceWithoutATrip) {
  Driver d(true);
  for (int k = 0; k < 1000; ++k) d.Period(300'000);
  const double held = d.Period(300'000).force_n;
  for (int k = 0; k < 30; ++k) EXPECT_EQ(d.Period(-1).force_n, held);  // 30 ms: held
  EXPECT_EQ(d.Count(Kind::kAlarm, safety::Alarm::kCommandGap), 1);
  EXPECT_EQ(d.Count(Kind::kTransition, safety::Alarm::kCount, Cause::kCommandTimeout), 0);
  for (int k = 0; k < 100; ++k) d.Period(300'000);
  EXPECT_EQ(d.loop.guard().mode(), safety::Mode::kActive);
  EXPECT_EQ(d.Count(Kind::kAlarm, safety::Alarm::kCommandTimeout), 0);
}

TEST(PlantLoop, SilenceTripsAtTheHoldTimeAndReturningCommandsRideThrough) {
  Driver d(true);
  for (int k = 0; k < 1000; ++k) d.Period(300'000);
  std::uint64_t tripped_at = 0;
  for (int k = 0; k < 80; ++k) {
    d.Period(-1);
    if (tripped_at == 0 && d.loop.guard().mode() == safety::Mode::kSafe) tripped_at = d.loop.k();
  }
  // The last command came 0.3 ms into period 999; 50 ms later the guard trips.
  EXPECT_EQ(tripped_at, 1050u);
  EXPECT_EQ(d.Count(Kind::kTransition, safety::Alarm::kCount, Cause::kCommandTimeout), 1);
  EXPECT_GE(d.Count(Kind::kAlarm, safety::Alarm::kCommandTimeout), 1);
  d.Period(300'000);  // 30 ms into the 300 ms release
  EXPECT_EQ(d.loop.guard().mode(), safety::Mode::kActive);
  EXPECT_EQ(d.Count(Kind::kTransition, safety::Alarm::kCount, Cause::kRideThrough), 1);
}

TEST(PlantLoop, LateCommandsAreCountedAndTimedFromTheirOwnSample) {
  Driver d(true);
  for (int k = 0; k < 300; ++k) d.Period(300'000);
  // Period 300 gets no command in time; its command comes 0.2 ms into period 301.
  const std::uint64_t k = d.loop.k();
  const sim::PlantOutput out = d.Open().first;
  EXPECT_FALSE(d.Close().on_time);
  const std::int64_t next_tick = d.Open().second;
  const auto r = d.loop.OnCommand({k, d.law.Update(d.state, sim::Sample(out)), 0},
                                  next_tick + 200'000);
  EXPECT_EQ(r.arrival.arrival, sim::CommandLedger::Arrival::kLate);
  EXPECT_NEAR(r.arrival.latency_us, 1200.0, 1e-6);
  EXPECT_EQ(d.loop.ledger().late(), 1u);
}

TEST(PlantLoop, FiveMissedCommandsInAHundredSamplesRaiseCommandMissing) {
  Driver d(true);
  for (int k = 0; k < 300; ++k) d.Period(300'000);
  for (int i = 0; i < 5; ++i) {
    d.Period(-1);  // no command by the end of its period, with the stream alive
    for (int k = 0; k < 10; ++k) d.Period(300'000);
  }
  EXPECT_EQ(d.Count(Kind::kAlarm, safety::Alarm::kCommandMissing), 1);
}

TEST(PlantLoop, AnIgnoredStandbyCommandDoesNotHideThePrimarysOnTimeCommand) {
  Driver d(true);
  for (int k = 0; k < 100; ++k) d.Period(300'000);
  const std::uint64_t k = d.loop.k();
  const auto [out, tick] = d.Open();
  const double f = d.law.Update(d.state, sim::Sample(out));
  const auto standby = d.loop.OnCommand({k, f, 1}, tick + 200'000);
  EXPECT_FALSE(standby.verdict.applied);
  const auto primary = d.loop.OnCommand({k, f, 0}, tick + 300'000);
  EXPECT_TRUE(primary.verdict.applied);
  EXPECT_EQ(primary.arrival.arrival, sim::CommandLedger::Arrival::kOnTime);
  const PeriodReport r = d.Close();
  EXPECT_TRUE(r.on_time);
  EXPECT_EQ(r.command_source, 0);
  EXPECT_NEAR(r.latency_us, 300.0, 1e-6);
}

TEST(PlantLoop, ForceAtItsLimitForTheAlarmTimeRaisesForceSaturated) {
  PlantLoopConfig c = Config(true, 1000.0);
  Driver d(true, c);
  for (int k = 0; k < 2000; ++k) {
    const std::uint64_t kk = d.loop.k();
    const std::int64_t tick = d.Open().second;
    d.loop.OnCommand({kk, 1500.0, 0}, tick + 300'000);  // beyond the limit, below 2 × it
    d.Close();
  }
  EXPECT_GE(d.Count(Kind::kAlarm, safety::Alarm::kForceSaturated), 1);
  EXPECT_EQ(d.events.front().k, 999u);  // the 1000th saturated period: 1 s
}

TEST(PlantLoop, NoPeriodAllocatesThroughGapsTripsRideThroughsAndRejections) {
  Driver d(true);
  for (int k = 0; k < 200; ++k) d.Period(300'000);
  d.events.reserve(10'000);
  const std::uint64_t before = ThreadHeapAllocations();
  for (int round = 0; round < 20; ++round) {
    for (int k = 0; k < 60; ++k) d.Period(-1);       // gap, hold, trip
    for (int k = 0; k < 200; ++k) d.Period(300'000);  // ride-through, control
    const std::uint64_t kk = d.loop.k();
    const std::int64_t tick = d.Open().second;
    d.loop.OnCommand({kk, std::nan(""), 0}, tick + 100'000);  // rejected
    d.Close();
  }
  EXPECT_EQ(ThreadHeapAllocations(), before);
  EXPECT_EQ(d.Count(Kind::kTransition, safety::Alarm::kCount, Cause::kRideThrough), 20);
  EXPECT_EQ(d.Count(Kind::kAlarm, safety::Alarm::kCommandNonFinite), 20);
}

}  // namespace
}  // namespace amdtdc::loop
