// The fault evaluation on small recorded runs: the events and the plant rows a run produces.
#include "amdtdc/faults/outcome.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "amdtdc/safety/modes.hpp"

namespace amdtdc::faults {
namespace {

using K = Event::Kind;
using safety::Mode;
constexpr double kDt = 0.001;

Event Ev(const char* source, double t_s, K kind, const char* code, Mode to = Mode::kStandby) {
  return {source, static_cast<std::int64_t>(std::llround(t_s * 1e9)), t_s, kind, code,
          static_cast<std::uint8_t>(to)};
}

/// A recorded run from 14 s to `end_s`: the command valid until `last_valid_s`, the actuator
/// SAFE from `safe_s` (never if < 0), top-floor acceleration `accel(t)`, force `force(t)`.
template <typename A, typename F>
std::vector<PlantRow> Record(double last_valid_s, double safe_s, double end_s, A accel, F force) {
  std::vector<PlantRow> rows;
  for (int k = 0; 14.0 + k * kDt <= end_s + 1e-9; ++k) {
    const double t = 14.0 + k * kDt;
    PlantRow r;
    r.t_s = t;
    r.accel_mps2 = accel(t);
    r.disp_m = 0.1 * accel(t);
    r.force_n = force(t);
    r.command_valid = t <= last_valid_s + 1e-9;
    r.actuator_mode = static_cast<int>(safe_s >= 0 && t >= safe_s - 1e-9 ? Mode::kSafe : Mode::kActive);
    rows.push_back(r);
  }
  return rows;
}

Twin FlatTwin(std::size_t n, double accel) {
  Twin t;
  t.accel_mps2.assign(n, accel);
  t.disp_m.assign(n, 0.1 * accel);
  return t;
}

TEST(FaultOutcome, AKilledControllerIsDetectedByTheGapAndSafeAfterTheHold) {
  const fault::FaultSpec spec = fault::ParseFaultSpec("controller:kill@15");
  const std::vector<Event> events = {
      Ev("supervisor", 0.1, K::kTransition, "operator_arm", Mode::kActive),
      Ev("launcher", 15.0, K::kFault, "controller:kill@15"),
      Ev("plant", 15.005, K::kAlarm, "command_gap"),
      Ev("supervisor", 15.006, K::kTransition, "command_gap", Mode::kDegraded),
      Ev("plant", 15.050, K::kTransition, "command_timeout", Mode::kSafe),
      Ev("supervisor", 15.5, K::kTransition, "controller_lost", Mode::kSafe),
      Ev("plant", 16.0, K::kInfo, "loop_finished"),
  };
  const auto rec = Record(15.0, 15.050, 16.0, [](double t) { return t < 15.0 ? 0.1 : 0.4; },
                          [](double t) { return t < 15.05 ? 1000.0 : 0.0; });
  const Outcome o = Evaluate(spec, 15.0, kDt, events, rec, FlatTwin(rec.size(), 0.5));
  EXPECT_EQ(o.detected_by, "plant:command_gap");
  EXPECT_DOUBLE_EQ(o.detected_at_s, 15.005);
  EXPECT_EQ(o.mode_at_injection, "ACTIVE");
  EXPECT_EQ(o.mode_reached, "SAFE");  // DEGRADED at the gap, SAFE once the controller is lost
  EXPECT_NEAR(o.actuator_safe_at_s, 15.050, 1e-9);
  EXPECT_NEAR(o.last_valid_command_s, 15.0, 1e-9);
  EXPECT_DOUBLE_EQ(o.supervisor_safe_at_s, 15.5);
  EXPECT_EQ(o.safe_transitions, 1);
  EXPECT_LT(o.recovered_at_s, 0.0);
  EXPECT_DOUBLE_EQ(o.peak_accel_after_mps2, 0.4);
  EXPECT_DOUBLE_EQ(o.uncontrolled_envelope_mps2, 0.5);
  EXPECT_DOUBLE_EQ(o.max_force_step_n, 1000.0);
  // Later detecting events are neither the detection nor unrelated; the supervisor's own
  // transition is a consequence, listed apart.
  EXPECT_EQ(o.unrelated, std::vector<std::string>{"supervisor:command_gap"});
}

TEST(FaultOutcome, ANanSampleIsCreditedToItsOwnAlarmNotToAnEarlierUnrelatedOne) {
  // The defect this evaluation fixes: the first event after the injection from any source
  // was the detection, so a host stall's gap got the credit for a NaN sample.
  const fault::FaultSpec spec = fault::ParseFaultSpec("sensor:nan@15");
  const std::vector<Event> events = {
      Ev("controller", 15.001, K::kAlarm, "measurement_gap"),
      Ev("controller", 15.003, K::kAlarm, "measurement_non_finite"),
  };
  const Outcome o = Evaluate(spec, 15.0, kDt, events, {}, {});
  EXPECT_EQ(o.detected_by, "controller:measurement_non_finite");
  EXPECT_DOUBLE_EQ(o.detected_at_s, 15.003);
  EXPECT_EQ(o.unrelated, std::vector<std::string>{"controller:measurement_gap"});
}

TEST(FaultOutcome, ALostWindIsCreditedToTheMissingWindNotToARecovery) {
  const fault::FaultSpec spec = fault::ParseFaultSpec("wind:kill@15");
  const std::vector<Event> events = {
      Ev("supervisor", 15.2, K::kTransition, "recovered", Mode::kActive),
      Ev("plant", 15.4, K::kAlarm, "wind_missing"),
  };
  const Outcome o = Evaluate(spec, 15.0, kDt, events, {}, {});
  EXPECT_EQ(o.detected_by, "plant:wind_missing");
}

TEST(FaultOutcome, DetectionIsTheFirstByTheHostsClock) {
  // A stopped process reports late: its event arrives after one made later by the clock.
  const fault::FaultSpec spec = fault::ParseFaultSpec("controller:stop@15+0.5");
  Event late = Ev("supervisor", 15.5, K::kAlarm, "controller_lost");
  Event early = Ev("plant", 15.005, K::kAlarm, "command_gap");
  const Outcome o = Evaluate(spec, 15.0, kDt, {late, early}, {}, {});
  EXPECT_EQ(o.detected_by, "plant:command_gap");
}

TEST(FaultOutcome, TheResponseIsComparedWithTheTwinOnlyUntilControlResumes) {
  const fault::FaultSpec spec = fault::ParseFaultSpec("sensor:dropout@15+0.5");
  const std::vector<Event> events = {
      Ev("supervisor", 0.1, K::kTransition, "operator_arm", Mode::kActive),
      Ev("controller", 15.005, K::kAlarm, "measurement_gap"),
      Ev("supervisor", 15.05, K::kTransition, "measurement_lost", Mode::kSafe),
      Ev("supervisor", 15.8, K::kTransition, "recovered", Mode::kActive),
  };
  // A large acceleration and twin peak after 16.1 s belong to what happens next.
  const auto rec = Record(15.0, 15.05, 17.0, [](double t) { return t > 16.1 ? 9.0 : 0.3; },
                          [](double) { return 0.0; });
  Twin twin = FlatTwin(rec.size(), 0.6);
  for (std::size_t r = 0; r < rec.size(); ++r) {
    if (rec[r].t_s > 16.1) twin.accel_mps2[r] = 5.0;
  }
  const Outcome o = Evaluate(spec, 15.0, kDt, events, rec, twin);
  EXPECT_EQ(o.mode_reached, "SAFE");
  EXPECT_DOUBLE_EQ(o.recovered_at_s, 15.8);
  EXPECT_DOUBLE_EQ(o.peak_accel_after_mps2, 0.3);
  EXPECT_DOUBLE_EQ(o.uncontrolled_envelope_mps2, 0.6);
}

TEST(FaultOutcome, TheModeReachedIsTheMostSevereOfTheFaultsCourse) {
  // The tiers: a dropout is a gap (DEGRADED) before it is a lost stream (SAFE). A later stall
  // of the host, after control is back, is not the fault's.
  const fault::FaultSpec spec = fault::ParseFaultSpec("sensor:dropout@15+1");
  const std::vector<Event> events = {
      Ev("supervisor", 0.1, K::kTransition, "operator_arm", Mode::kActive),
      Ev("controller", 15.005, K::kAlarm, "measurement_gap"),
      Ev("supervisor", 15.006, K::kTransition, "measurement_gap", Mode::kDegraded),
      Ev("supervisor", 15.051, K::kTransition, "measurement_lost", Mode::kSafe),
      Ev("supervisor", 16.2, K::kTransition, "recovered", Mode::kActive),
      Ev("supervisor", 17.0, K::kTransition, "command_gap", Mode::kDegraded),
  };
  const Outcome o = Evaluate(spec, 15.0, kDt, events, {}, {});
  EXPECT_EQ(o.mode_reached, "SAFE");
  EXPECT_DOUBLE_EQ(o.recovered_at_s, 16.2);
  const Outcome nan = Evaluate(fault::ParseFaultSpec("sensor:nan@15"), 15.0, kDt,
                               {events[0], events[2], events[4], events[5]}, {}, {});
  EXPECT_EQ(nan.mode_reached, "DEGRADED");
}

TEST(FaultOutcome, ASystemAlreadySafeStaysSafeAsTheModeReached) {
  const fault::FaultSpec spec = fault::ParseFaultSpec("sensor:spike@15");
  const std::vector<Event> events = {
      Ev("supervisor", 14.9, K::kTransition, "plant_silent", Mode::kSafe),
      Ev("controller", 15.0, K::kAlarm, "measurement_spike"),
      Ev("supervisor", 15.3, K::kTransition, "recovered", Mode::kActive),
  };
  const Outcome o = Evaluate(spec, 15.0, kDt, events, {}, {});
  EXPECT_EQ(o.mode_at_injection, "SAFE");
  EXPECT_EQ(o.mode_reached, "SAFE");
  EXPECT_DOUBLE_EQ(o.supervisor_safe_at_s, 15.0);
  EXPECT_DOUBLE_EQ(o.recovered_at_s, 15.3);
}

TEST(FaultOutcome, NothingAfterTheLoopFinishedCountsAndAFaultNeverInjectedHasNoOutcome) {
  const fault::FaultSpec spec = fault::ParseFaultSpec("controller:kill@15");
  const std::vector<Event> events = {
      Ev("plant", 15.5, K::kInfo, "loop_finished"),
      Ev("supervisor", 15.6, K::kAlarm, "controller_lost"),
  };
  EXPECT_EQ(Evaluate(spec, 15.0, kDt, events, {}, {}).detected_by, "");
  const Outcome never = Evaluate(spec, -1.0, kDt, events, {}, {});
  EXPECT_LT(never.detected_at_s, 0.0);
  EXPECT_TRUE(never.mode_reached.empty());
}

TEST(FaultOutcome, AStandbyTakeoverIsTheRecovery) {
  const fault::FaultSpec spec = fault::ParseFaultSpec("controller:kill@15");
  const std::vector<Event> events = {
      Ev("plant", 15.003, K::kInfo, "standby_takeover"),
      Ev("supervisor", 15.5, K::kTransition, "primary_controller_lost", Mode::kDegraded),
  };
  const Outcome o = Evaluate(spec, 15.0, kDt, events, {}, {});
  EXPECT_EQ(o.detected_by, "plant:standby_takeover");
  EXPECT_DOUBLE_EQ(o.takeover_at_s, 15.003);
  EXPECT_DOUBLE_EQ(o.recovered_at_s, 15.003);
}

}  // namespace
}  // namespace amdtdc::faults
