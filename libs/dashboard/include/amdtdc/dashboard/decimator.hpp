#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace amdtdc::dashboard {

/// The statistics of one field over one window.
struct FieldStats {
  double min = 0.0;   ///< smallest finite value; NaN when the window had none
  double max = 0.0;   ///< largest finite value; NaN when the window had none
  double last = 0.0;  ///< the value of the window's last sample, whatever it was (may be NaN)
  std::uint32_t nan_count = 0;  ///< samples whose value was not finite (NaN or ±Inf)
};

/// One decimated window: every sample of a topic from `t_first_ns` to `t_last_ns`.
struct Window {
  std::int64_t t_first_ns = 0;     ///< timestamp of the window's first sample
  std::int64_t t_last_ns = 0;      ///< timestamp of the window's last sample
  std::uint32_t count = 0;         ///< samples in the window (>= 1 for an emitted window)
  std::vector<FieldStats> fields;  ///< one per field, in the Decimator's field order
};

/// Reduces a fast topic (1 kHz) to at most one window per `min_interval_ns` for display, keeping
/// per field the min, max and last value so that a one-sample spike is never lost.
///
/// Guarantees:
/// - Every sample given to Add() lands in exactly one window; a window's min/max cover all its
///   finite values, so a spike of a single sample shows up as that window's max (or min).
/// - Time is the caller's: the sample timestamps, and the `now_ns` given to Poll(), in one time
///   base (e.g. the sample's own time, simulated or monotonic). The wall clock is never read.
/// - Rate: a window closed by Add() or Poll() is closed by a trigger time (the sample's timestamp,
///   or `now_ns`) at least `min_interval_ns` after its first sample and after the trigger that
///   closed the previous window. With non-decreasing timestamps this gives at most
///   ceil(T / min_interval_ns) windows in any span T of that time: at the default 20 ms, at most
///   50 per second. Flush() is explicit and outside this bound.
/// - A sample earlier than the previous one means the source's clock restarted (a replay, a
///   restarted service): the open window is closed (Add returns true) and a new one begins.
/// - Allocation-free after construction: Add(), Poll() and Flush() never allocate, never throw.
///
/// Not thread-safe: one owner feeds it and reads window().
class Decimator {
 public:
  static constexpr std::int64_t kDefaultMinIntervalNs = 20'000'000;  ///< 20 ms: <= 50 windows/s

  /// `field_names`: the topic's numeric fields, in the order Add() receives their values;
  /// non-empty, unique, and none of the window's own keys (`t_first_ns`, `t_last_ns`, `count`).
  /// Throws amdtdc::InputError naming the offending name or value.
  explicit Decimator(std::vector<std::string> field_names,
                     std::int64_t min_interval_ns = kDefaultMinIntervalNs);

  /// Adds one sample: `values[i]` is field i. Returns true when the sample closed the open window
  /// (it then starts the next one): the closed window is in window() until the next emission.
  /// A sample whose `values.size()` differs from field_count() is ignored and counted in
  /// rejected_samples() (returns false).
  bool Add(std::int64_t t_ns, std::span<const double> values) noexcept;

  /// Closes the open window if `now_ns` (same time base as the samples) has reached its earliest
  /// close time: lets the last window of a topic that went quiet get out. Returns true if closed.
  bool Poll(std::int64_t now_ns) noexcept;

  /// Closes the open window now, however short. Returns false (and window() is unchanged) when
  /// no sample is pending.
  bool Flush() noexcept;

  /// The last window emitted by Add(), Poll() or Flush(). Overwritten by the next emission:
  /// read it (e.g. encode it) before feeding more samples.
  const Window& window() const { return emitted_; }

  const std::vector<std::string>& field_names() const { return field_names_; }
  std::size_t field_count() const { return field_names_.size(); }
  std::int64_t min_interval_ns() const { return min_interval_ns_; }
  /// Samples in the open window (not yet emitted).
  std::uint32_t pending_count() const { return open_.count; }
  /// Samples ignored because they had the wrong number of values.
  std::uint64_t rejected_samples() const { return rejected_samples_; }

 private:
  void Open(std::int64_t t_ns) noexcept;
  void Accumulate(std::int64_t t_ns, std::span<const double> values) noexcept;
  void Close(std::int64_t trigger_ns) noexcept;

  std::vector<std::string> field_names_;
  std::int64_t min_interval_ns_;
  Window open_;
  Window emitted_;
  std::int64_t close_not_before_ns_ = 0;  ///< earliest trigger that may close the open window
  std::int64_t last_close_trigger_ns_ = 0;
  bool have_last_close_ = false;
  std::int64_t previous_t_ns_ = 0;
  bool have_previous_ = false;
  std::uint64_t rejected_samples_ = 0;
};

}  // namespace amdtdc::dashboard
