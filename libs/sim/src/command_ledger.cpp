#include "amdtdc/sim/command_ledger.hpp"

#include <algorithm>

namespace amdtdc::sim {

CommandLedger::CommandLedger(std::size_t window)
    : published_ns_(std::max<std::size_t>(window, 1), 0),
      answered_(std::max<std::size_t>(window, 1), 1) {}

void CommandLedger::Publish(std::uint64_t k, std::int64_t t_publish_ns) {
  const std::size_t slot = k % answered_.size();
  if (k >= answered_.size() && !answered_[slot]) ++lost_;
  answered_[slot] = 0;
  published_ns_[slot] = t_publish_ns;
  published_ = k + 1;
}

CommandLedger::Result CommandLedger::OnCommand(std::uint64_t cmd_k, std::uint64_t current_k,
                                               bool valid, bool applied, bool engaged,
                                               std::int64_t t_rx_ns) {
  Result r;
  if (!valid || cmd_k > current_k || current_k - cmd_k >= answered_.size() ||
      cmd_k >= published_) {
    return r;
  }
  const std::size_t slot = cmd_k % answered_.size();
  if (answered_[slot]) return r;
  if (!applied) {
    // Used by nobody because the actuator is not engaged: answered. Ignored while engaged (a
    // standby's while the primary owns): the owner's may still come.
    if (!engaged) {
      answered_[slot] = 1;
      r.arrival = Arrival::kAnswered;
    }
    return r;
  }
  answered_[slot] = 1;
  r.latency_us = static_cast<double>(t_rx_ns - published_ns_[slot]) * 1e-3;
  if (cmd_k == current_k) {
    r.arrival = Arrival::kOnTime;
    ++on_time_;
  } else {
    r.arrival = Arrival::kLate;
    ++late_;
  }
  return r;
}

void CommandLedger::Finish(std::uint64_t steps) {
  const std::uint64_t tail = std::min<std::uint64_t>(steps, answered_.size());
  for (std::uint64_t j = steps - tail; j < steps; ++j) {
    if (!answered_[j % answered_.size()]) ++lost_;
  }
}

}  // namespace amdtdc::sim
