#pragma once

#include <cstdint>
#include <vector>

namespace amdtdc::sim {

/// The realtime plant's accounting of commands against the samples it published: which sample
/// has been answered, which command came on time (in its own period), which came late, which
/// never came (lost). Pure and clock-free: times are the caller's monotonic nanoseconds. No
/// allocation after construction.
///
/// A command answers its sample when the actuator applied it, or, while the actuator is not
/// engaged (SAFE, STANDBY), when it was valid: such a command was not lost, only not used. A
/// valid command that the actuator ignored while engaged (a hot standby's while the primary
/// owns) answers nothing: the owner's command for the same sample may still come, and is
/// then integrated and timed as usual.
class CommandLedger {
 public:
  /// window: samples kept; a sample still unanswered `window` samples later is lost.
  explicit CommandLedger(std::size_t window = 1024);

  /// Sample k is published at t_publish_ns (k increases by one per call). Counts the sample
  /// that leaves the window unanswered as lost.
  void Publish(std::uint64_t k, std::int64_t t_publish_ns);

  enum class Arrival : std::uint8_t {
    kIgnored,  ///< not for a sample in the window, already answered, or not used while engaged
    kOnTime,   ///< applied, for the current sample
    kLate,     ///< applied, for an earlier sample
    kAnswered, ///< valid, not applied because the actuator is not engaged
  };
  struct Result {
    Arrival arrival = Arrival::kIgnored;
    double latency_us = -1.0;  ///< arrival − publication of its sample (on time and late)
  };
  /// A command for sample cmd_k, validated by the guard (valid: not rejected; applied: it
  /// became the commanded force; engaged: the actuator is ACTIVE/DEGRADED), arriving at t_rx_ns
  /// while the plant is at sample current_k.
  Result OnCommand(std::uint64_t cmd_k, std::uint64_t current_k, bool valid, bool applied,
                   bool engaged, std::int64_t t_rx_ns);

  /// The run is over after `steps` samples: the unanswered ones still in the window are lost.
  void Finish(std::uint64_t steps);

  bool answered(std::uint64_t k) const { return answered_[k % answered_.size()] != 0; }
  std::uint64_t lost() const { return lost_; }
  std::uint64_t late() const { return late_; }
  std::uint64_t on_time() const { return on_time_; }

 private:
  std::vector<std::int64_t> published_ns_;
  std::vector<std::uint8_t> answered_;
  std::uint64_t published_ = 0;  ///< samples published so far
  std::uint64_t lost_ = 0, late_ = 0, on_time_ = 0;
};

}  // namespace amdtdc::sim
