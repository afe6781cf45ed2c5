#pragma once

#include <cstdint>
#include <optional>

#include "amdtdc/control/tdc.hpp"
#include "amdtdc/safety/alarms.hpp"
#include "amdtdc/safety/measurement_monitor.hpp"

namespace amdtdc::loop {

/// A command as the controller sends it.
struct CommandOut {
  std::uint64_t k = 0;
  double force_n = 0.0;
  /// 0: the TDC law; 1: a hold (a faulty sample, or a stream not yet trusted again).
  std::uint8_t mode = 0;
};

/// The controller's logic, free of DDS and clocks (`now_ns` is the caller's monotonic time,
/// or sample time in lockstep): the measurement monitor before the TDC law, the hold tiers,
/// readmission and resynchronisation (docs/safety.md, "Tiers, release and ride-through").
/// `amdtdc-controller` is a DDS adapter around it. Real-time safe: no allocation, no throw
/// after construction.
///
///  - Every arriving sample is judged (Judge); only the newest judged one is answered
///    (Answer): after a stall of the process the backlog is skipped, never answered.
///  - A faulty sample is answered by holding the last command (mode 1).
///  - A stream not trusted (MeasurementMonitor::trusted: after a faulty sample or a lost
///    stream, until readmit_ns of clean samples) is answered by holding the force acting at
///    the sample (the time-aligned pair; mode 1), so that the law takes up without a jump.
///  - A gap shorter than the monitor's hold_ns is ridden through: the next sample is trusted.
///  - After a gap, a loss or a restart, the paper's form takes up its remembered command from
///    the force acting at the first sample it answers.
class ControllerCore {
 public:
  /// Validates both (std::invalid_argument naming the field).
  ControllerCore(const control::TdcParams& tdc, const safety::MonitorParams& monitor);

  /// Judges one arriving sample. Its verdict says whether it is faulty (the caller raises
  /// AlarmOf(verdict.fault) and counts it).
  safety::SampleVerdict Judge(const safety::SampleIn& s, std::int64_t now_ns) noexcept;

  /// The command for the newest judged sample (call once after judging what was waiting).
  /// Precondition: a sample has been judged since the last Answer.
  CommandOut Answer(std::int64_t now_ns) noexcept;

  /// No sample arrived: the alarm that the silence amounts to at now_ns, if any (repeated
  /// while it lasts: the caller's publisher rate-limits): kMeasurementGap from gap_ns,
  /// kMeasurementLost from hold_ns.
  std::optional<safety::Alarm> OnSilence(std::int64_t now_ns) noexcept;

  const safety::MeasurementMonitor& monitor() const { return monitor_; }
  /// Samples judged but superseded by a newer one before they were answered.
  std::uint64_t skipped() const { return skipped_; }
  /// Answers that held (mode 1), and those of the law.
  std::uint64_t holds() const { return holds_; }

 private:
  const control::TdcController law_;
  control::TdcState state_;
  safety::MeasurementMonitor monitor_;
  safety::SampleIn newest_{};
  safety::SampleVerdict newest_verdict_{};
  bool pending_ = false;
  bool resync_ = true;
  std::uint64_t skipped_ = 0;
  std::uint64_t holds_ = 0;
};

}  // namespace amdtdc::loop
