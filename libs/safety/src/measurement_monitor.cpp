#include "amdtdc/safety/measurement_monitor.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace amdtdc::safety {

namespace {

template <typename T>
[[noreturn]] void Fail(const char* field, T value, const char* expected) {
  std::ostringstream os;
  os << "MonitorParams." << field << " = " << value << " must be " << expected;
  throw std::invalid_argument(os.str());
}

void RequirePositive(const char* field, double v) {
  if (!(v > 0.0)) Fail(field, v, "> 0 (use inf to disable)");
}

bool BitEqual(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

std::uint64_t Distance(std::uint64_t a, std::uint64_t b) { return a > b ? a - b : b - a; }

}  // namespace

void Validate(const MonitorParams& p) {
  RequirePositive("max_abs_accel_mps2", p.max_abs_accel_mps2);
  RequirePositive("max_abs_disp_m", p.max_abs_disp_m);
  RequirePositive("max_abs_vel_mps", p.max_abs_vel_mps);
  RequirePositive("max_abs_force_n", p.max_abs_force_n);
  RequirePositive("spike_mps2", p.spike_mps2);
  if (p.stuck_samples < 2) Fail("stuck_samples", p.stuck_samples, ">= 2");
  if (p.gap_ns <= 0) Fail("gap_ns", p.gap_ns, "> 0");
  if (p.hold_ns < p.gap_ns) Fail("hold_ns", p.hold_ns, ">= gap_ns (the hold follows the gap)");
  if (p.readmit_ns < 0) Fail("readmit_ns", p.readmit_ns, ">= 0");
}

const char* SampleFaultName(SampleFault f) {
  switch (f) {
    case SampleFault::kNone:
      return "none";
    case SampleFault::kBadQuality:
      return "bad_quality";
    case SampleFault::kNonFinite:
      return "non_finite";
    case SampleFault::kOutOfRange:
      return "out_of_range";
    case SampleFault::kSpike:
      return "spike";
    case SampleFault::kStuck:
      return "stuck";
    case SampleFault::kGap:
      return "gap";
    case SampleFault::kCount:
      break;
  }
  return "unknown";
}

MeasurementMonitor::MeasurementMonitor(const MonitorParams& p) : p_(p) { Validate(p); }

bool MeasurementMonitor::SameValues(const SampleIn& s) const {
  return BitEqual(s.accel_mps2, last_sample_.accel_mps2) &&
         BitEqual(s.disp_m, last_sample_.disp_m) && BitEqual(s.vel_mps, last_sample_.vel_mps);
}

SampleFault MeasurementMonitor::Classify(const SampleIn& s) const {
  if (s.quality != 0) return SampleFault::kBadQuality;
  if (!std::isfinite(s.disp_m) || !std::isfinite(s.vel_mps) || !std::isfinite(s.accel_mps2) ||
      !std::isfinite(s.applied_force_n)) {
    return SampleFault::kNonFinite;
  }
  if (std::abs(s.accel_mps2) > p_.max_abs_accel_mps2 || std::abs(s.disp_m) > p_.max_abs_disp_m ||
      std::abs(s.vel_mps) > p_.max_abs_vel_mps ||
      std::abs(s.applied_force_n) > p_.max_abs_force_n) {
    return SampleFault::kOutOfRange;
  }
  if (has_usable_ && Distance(s.k, usable_k_) <= kSpikeWindowSamples &&
      std::abs(s.accel_mps2 - usable_accel_mps2_) > p_.spike_mps2) {
    return SampleFault::kSpike;
  }
  if (identical_run_ >= p_.stuck_samples) return SampleFault::kStuck;
  return SampleFault::kNone;
}

void MeasurementMonitor::RaiseGap() {
  in_gap_ = true;
  ++counts_[static_cast<std::size_t>(SampleFault::kGap)];
}

bool MeasurementMonitor::CheckLost(std::int64_t now_ns) noexcept {
  CheckGap(now_ns);
  if (!in_gap_ || lost_ || now_ns - last_arrival_ns_ < p_.hold_ns) return false;
  lost_ = true;
  ++losses_;
  return true;
}

SampleVerdict MeasurementMonitor::Check(const SampleIn& s, std::int64_t now_ns) noexcept {
  if (seen_ && !in_gap_ && now_ns - last_arrival_ns_ >= p_.gap_ns) RaiseGap();
  if (in_gap_) {
    if (!lost_ && now_ns - last_arrival_ns_ >= p_.hold_ns) {
      lost_ = true;
      ++losses_;
    }
    // A lost stream is a fault: readmission counts from the sample that ended it. A shorter
    // gap is ridden through.
    if (lost_) last_fault_ns_ = now_ns;
    in_gap_ = false;
  }
  lost_ = false;

  const bool same = seen_ && SameValues(s);
  identical_run_ = same ? std::min(identical_run_ + 1, p_.stuck_samples) : 1;
  seen_ = true;
  last_arrival_ns_ = now_ns;
  last_sample_ = s;

  const SampleFault fault = Classify(s);
  if (fault == SampleFault::kNone) {
    has_usable_ = true;
    usable_k_ = s.k;
    usable_accel_mps2_ = s.accel_mps2;
  } else {
    ++counts_[static_cast<std::size_t>(fault)];
    last_fault_ns_ = now_ns;
  }
  const bool raised = fault != SampleFault::kNone && fault != last_fault_;
  last_fault_ = fault;
  return {.usable = fault == SampleFault::kNone, .fault = fault, .raised = raised};
}

bool MeasurementMonitor::CheckGap(std::int64_t now_ns) noexcept {
  if (!seen_ || in_gap_ || now_ns - last_arrival_ns_ < p_.gap_ns) return false;
  RaiseGap();
  return true;
}

bool MeasurementMonitor::trusted(std::int64_t now_ns) const {
  if (!seen_ || in_gap_ || now_ns - last_arrival_ns_ >= p_.gap_ns) return false;
  if (last_fault_ != SampleFault::kNone) return false;
  return last_fault_ns_ < 0 || now_ns - last_fault_ns_ >= p_.readmit_ns;
}

SampleFault MeasurementMonitor::active() const { return in_gap_ ? SampleFault::kGap : last_fault_; }

std::uint64_t MeasurementMonitor::count(SampleFault f) const {
  if (f == SampleFault::kNone || static_cast<std::size_t>(f) >= counts_.size()) return 0;
  return counts_[static_cast<std::size_t>(f)];
}

}  // namespace amdtdc::safety
