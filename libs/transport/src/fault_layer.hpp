#pragma once

// The working parts of the transport fault layer (amdtdc/transport/fault_layer.hpp says what
// it does). Private to libs/transport: Writer<Msg>::Write (endpoints.cpp) takes the fault path
// only when FaultsOff() is false.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "amdtdc/transport/fault_layer.hpp"
#include "amdtdc/transport/messages.hpp"
#include "loop.h"

namespace amdtdc::transport::internal {

/// 0: no message fault can apply. Otherwise the fault path decides: the environment is not
/// read yet, message faults are configured, or the configuration is malformed.
extern std::atomic<std::uint8_t> fault_mode;

/// The hot-path test of every Write(): one load and one branch.
inline bool FaultsOff() noexcept { return fault_mode.load(std::memory_order_relaxed) == 0; }

/// Reads AMDTDC_FAULTS on first use; throws TransportError if the configuration is malformed.
void CheckFaults();

/// A measurement writer's sensor-fault state. Not thread-safe: used under the writer's mutex.
class MeasurementFaults {
 public:
  /// Applies the configured sensor faults to `msg`. Returns false when it must not be sent
  /// (dropout). Counts in FaultStats(). Throws TransportError for a malformed configuration.
  bool Apply(MeasurementMsg& msg);
  /// Records a sample that was sent: what sensor:stuck repeats.
  void Sent(const MeasurementMsg& msg);

 private:
  bool have_last_ = false;
  double disp_m_ = 0, vel_mps_ = 0, accel_mps2_ = 0, applied_force_n_ = 0;
};

/// What the command faults do to one command.
struct CommandPlan {
  bool drop = false;
  bool corrupt = false;
  std::chrono::nanoseconds delay{0};
};

/// The plan for `msg` under the configured command faults; counts it in FaultStats().
/// Throws TransportError for a malformed configuration.
CommandPlan PlanCommand(const CommandMsg& msg);

/// Flips one bit of force_n in a sample whose CRC is already set.
void CorruptCommand(idl::Command& sample);

/// Commands to be sent late, in order, by a thread of their own. Start and Push are called
/// under the writer's mutex; Stop discards what is pending and joins the thread.
class CommandDelayQueue {
 public:
  using Clock = std::chrono::steady_clock;
  using Send = std::function<void(idl::Command&)>;

  CommandDelayQueue() = default;
  CommandDelayQueue(const CommandDelayQueue&) = delete;
  CommandDelayQueue& operator=(const CommandDelayQueue&) = delete;
  ~CommandDelayQueue() { Stop(); }

  bool started() const { return thread_.joinable(); }
  /// Starts the thread; `send` writes one due sample (it takes the writer's mutex itself).
  void Start(Send send);
  /// Queues `sample` to be sent at `due`.
  void Push(Clock::time_point due, const idl::Command& sample);
  /// Discards the pending samples and joins the thread (waiting for a send under way).
  void Stop();

 private:
  struct Entry {
    Clock::time_point due;
    idl::Command sample;
  };
  void Run();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<Entry> ring_;  // grows by doubling, never shrinks: no allocation once warm
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  bool stop_ = false;
  Send send_;
  std::thread thread_;
};

/// The fault state a Writer<Msg> carries: none but for measurements and commands.
template <typename Msg>
struct WriterFaults {
  void Stop() {}
};
template <>
struct WriterFaults<MeasurementMsg> {
  MeasurementFaults sensor;
  void Stop() {}
};
template <>
struct WriterFaults<CommandMsg> {
  CommandDelayQueue delay;
  void Stop() { delay.Stop(); }
};

}  // namespace amdtdc::transport::internal
