#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <condition_variable>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "amdtdc/common/alloc_counter.hpp"
#include "amdtdc/common/systemd.hpp"
#include "amdtdc/config/scenario.hpp"
#include "amdtdc/safety/alarms.hpp"
#include "amdtdc/transport/messages.hpp"
#include "amdtdc/transport/participant.hpp"

namespace amdtdc::service {

enum class Pacing { kRealtime, kLockstep };

/// Command line shared by every service: `--config SCENARIO.yaml --domain N [--set k=v ...]
/// [--mode realtime|lockstep] [--duration S] [--out DIR] [--allow-unstable] [--qos FILE]`.
struct ServiceOptions {
  std::string name;  ///< "plant", "sensor", ... (logger and heartbeat name)
  std::string config;
  int domain = 0;
  std::vector<std::string> sets;
  Pacing pacing = Pacing::kRealtime;
  double duration_s = 0.0;  ///< 0: the scenario's sim.duration_s
  /// Run until stopped (SIGTERM or STOP), not for a duration: an installed site (realtime only).
  bool forever = false;
  std::string out;
  bool allow_unstable = false;
  std::string qos_file;
  /// Controller: "primary" or "standby" (a hot standby publishes as source 1 under the name
  /// "controller-standby").
  std::string role = "primary";
  /// Plant (actuator): start in ACTIVE (the launcher arms at START) instead of STANDBY.
  bool armed = false;
  /// A deployment over several hosts (docs/deploy.md): the site file and this host's name in
  /// it. The domain, the discovery peers, the address to bind and the identity come from it.
  std::string site;
  std::string host;
};

/// The options of this service's DDS participant `participant` ("amdtdc-plant"): on its own,
/// the domain and QoS file; in a site, also unicast discovery to every host, bound to this
/// host's address (checked to be this machine's), a 1 s lease, and the service's identity if
/// the site is secured. Throws InputError.
transport::ParticipantOptions ParticipantFor(const ServiceOptions& o,
                                             const std::string& participant);

/// The loop topics' QoS profiles for a pacing: best effort in realtime, reliable in lockstep.
inline const char* LoopWriterProfile(Pacing p) {
  return p == Pacing::kLockstep ? transport::profile::kLoopWriterLockstep
                                : transport::profile::kLoopWriter;
}
inline const char* LoopReaderProfile(Pacing p) {
  return p == Pacing::kLockstep ? transport::profile::kLoopReaderLockstep
                                : transport::profile::kLoopReader;
}

/// Steps "forever" amounts to: 2^62 periods, longer than any building stands.
inline constexpr std::uint64_t kForeverSteps = std::uint64_t{1} << 62;

/// The steps a plant or wind service runs: kForeverSteps with --forever, else --duration (or
/// the scenario's `scenario_steps`) in periods of dt_s.
std::uint64_t StepsToRun(const ServiceOptions& o, double dt_s, std::int64_t scenario_steps);

/// Parses the command line. Returns an exit code >= 0 if the process should exit now (help,
/// bad option), -1 to go on.
int ParseOptions(int argc, char** argv, ServiceOptions& o);

/// Loads the scenario with the --set overrides, exactly as the offline CLI does.
config::Scenario LoadScenario(const ServiceOptions& o);

/// Installs SIGINT/SIGTERM handlers that set a flag the service loops poll.
void InstallStopHandlers();
bool StopRequested();
void RequestStop();

/// Counters a service updates from its loop (relaxed atomics) and its heartbeat publishes.
struct Counters {
  std::atomic<std::uint64_t> k{0}, samples_in{0}, samples_out{0}, rejected{0}, late{0}, lost{0},
      deadline_missed{0}, loop_allocations{0}, overruns{0};
  std::atomic<double> latency_p50_us{0}, latency_p99_us{0}, latency_max_us{0};
  std::atomic<double> top_accel_mps2{0}, force_n{0};
  std::atomic<transport::ServiceState> state{transport::ServiceState::kStarting};
  std::atomic<std::uint8_t> mode{0};  ///< safety::Mode: plant = actuator guard, supervisor = system
  std::atomic<bool> latched{false};   ///< plant: the actuator's SAFE is latched (heartbeat)
  /// CLOCK_MONOTONIC when the service's loop last went round (-1: never): under systemd the
  /// watchdog is fed only while it advances (systemd::Notifier).
  std::atomic<std::int64_t> alive_ns{-1};
  void Alive(std::int64_t now_ns) { alive_ns.store(now_ns, std::memory_order_relaxed); }
  /// Guarded by detail_mutex: what the service is waiting for, or why it failed.
  std::string detail;
  std::mutex detail_mutex;
  void SetDetail(const std::string& d);
};

/// Counts a loop's heap allocations once it is steady (after its first `warmup` iterations)
/// into counters.loop_allocations. Tick() once per iteration; it returns true every 1000
/// steady iterations, when it has updated the count, so the caller can refresh its other
/// statistics at the same pace. Only for executables that link amdtdc::alloc_counter.
class AllocationMeter {
 public:
  explicit AllocationMeter(Counters& counters, std::uint64_t warmup = 1000)
      : counters_(counters), warmup_(warmup) {}
  bool Tick() {
    if (++iterations_ == warmup_) base_ = ThreadHeapAllocations();
    if (iterations_ <= warmup_ || iterations_ % 1000 != 0) return false;
    counters_.loop_allocations.store(ThreadHeapAllocations() - base_, std::memory_order_relaxed);
    return true;
  }

 private:
  Counters& counters_;
  std::uint64_t warmup_;
  std::uint64_t iterations_ = 0;
  std::uint64_t base_ = 0;
};

/// Under systemd (an installed site's Type=notify units, docs/deploy.md): READY=1 once the
/// service is ready, STATUS= its state, and the watchdog fed only while its loop goes round
/// (systemd::Notifier). Does nothing when systemd did not start the process.
class SystemdNotice {
 public:
  SystemdNotice();
  /// ready: matched with its peers; alive_ns: its loop's last round (Counters::alive_ns).
  void Tick(std::int64_t now_ns, bool ready, std::int64_t alive_ns, std::string_view status);
  /// STOPPING=1: the service is leaving on purpose.
  void Stopping();
  bool active() const { return socket_.has_value(); }

 private:
  std::optional<systemd::NotifySocket> socket_;
  systemd::Notifier notifier_;
};

/// Publishes a HeartbeatMsg every `period` from a thread of its own, and keeps systemd told
/// (SystemdNotice) from the same thread.
class HeartbeatPublisher {
 public:
  HeartbeatPublisher(transport::Participant& p, std::string service, Counters& counters,
                     std::chrono::milliseconds period = std::chrono::milliseconds(100));
  ~HeartbeatPublisher();
  void PublishNow();

 private:
  void Run();
  std::unique_ptr<transport::Writer<transport::HeartbeatMsg>> writer_;
  std::string service_;
  std::string host_;
  Counters& counters_;
  std::chrono::milliseconds period_;
  SystemdNotice systemd_;
  std::uint64_t seq_ = 0;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::thread thread_;
};

/// Counts missed periods of a stream from arrival times: a gap of g periods between two
/// samples misses round(g) − 1 of them (so jitter within half a period counts nothing, and a
/// writer paused for 100 ms counts 100). A gap still open is included by Pending().
class DeadlineCounter {
 public:
  explicit DeadlineCounter(std::int64_t period_ns) : period_ns_(period_ns) {}
  void OnSample(std::int64_t t_ns);
  std::uint64_t closed() const { return missed_; }
  /// Most periods missed by a single closed gap (the longest silence seen so far).
  std::uint64_t worst() const { return worst_; }
  std::uint64_t Pending(std::int64_t now_ns) const;
  std::uint64_t Total(std::int64_t now_ns) const { return missed_ + Pending(now_ns); }

 private:
  static std::uint64_t Missed(std::int64_t gap_ns, std::int64_t period_ns);
  std::int64_t period_ns_;
  std::int64_t last_ns_ = -1;
  std::uint64_t missed_ = 0;
  std::uint64_t worst_ = 0;
};

/// A sentence for an event, formatted into a fixed buffer: no allocation (cut at 255 bytes).
class EventText {
 public:
  template <typename... Args>
  void Format(fmt::format_string<Args...> f, Args&&... args) {
    const auto r = fmt::format_to_n(buf_.data(), buf_.size() - 1, f, std::forward<Args>(args)...);
    size_ = std::min<std::size_t>(r.size, buf_.size() - 1);
  }
  void Set(std::string_view s) {
    size_ = std::min(s.size(), buf_.size() - 1);
    std::copy_n(s.data(), size_, buf_.data());
  }
  std::string_view view() const { return {buf_.data(), size_}; }

 private:
  std::array<char, 256> buf_{};
  std::size_t size_ = 0;
};

/// Publishes EventMsg (alarms, transitions, infos) for one source. An alarm that persists is
/// sent when it begins and then at most every `repeat` while it lasts (receivers treat an
/// alarm as active until `safety.readmit_s` after its last repetition). Thread-safe.
///
/// Real-time safe for the loop that raises events: an event is formatted into a fixed slot
/// of a queue preallocated at construction, and a helper thread of its own (normal priority)
/// turns it into a message and writes it. Raising an alarm, a transition or an info therefore
/// never allocates in the caller's thread, during faults included (an alarm's first
/// occurrence of a code in a run records the code once). A queue full of unsent events drops
/// the newest, counted in dropped().
class EventPublisher {
 public:
  EventPublisher(transport::Participant& p, std::string source, double dt_s,
                 std::int64_t repeat_ns = 50'000'000);
  ~EventPublisher();  ///< sends what is queued, then stops its thread
  EventPublisher(const EventPublisher&) = delete;
  EventPublisher& operator=(const EventPublisher&) = delete;

  /// Sends alarm `code` unless the same code was sent less than `repeat` ago. Returns true if
  /// sent. t_s: simulated time of the alarm if not k × dt (e.g. a gap that began after k).
  bool Alarm(std::uint64_t k, safety::Alarm code, double value, std::string_view detail,
             double t_s = -1.0);
  /// As Alarm, but the sentence is written by `detail(EventText&)`, called only when the
  /// alarm is actually sent: a condition that lasts formats nothing between repetitions.
  template <typename Detail>
  bool AlarmWith(std::uint64_t k, safety::Alarm code, double value, Detail&& detail,
                 double t_s = -1.0) {
    if (!Claim(code)) return false;
    EventText text;
    detail(text);
    Enqueue(transport::EventKind::kAlarm, k, t_s, safety::AlarmName(code), 0, 0, value,
            text.view());
    return true;
  }
  void Transition(std::uint64_t k, double t_s, std::uint8_t from, std::uint8_t to,
                  std::string_view code, std::string_view detail);
  /// An info event (standby_takeover, loop_finished, ...); `mode` goes to to_mode.
  void Info(std::uint64_t k, double t_s, std::string_view code, std::string_view detail,
            double value = 0.0, std::uint8_t mode = 0);
  /// Readers of the event topic matched so far (events are VOLATILE: unmatched, they are lost).
  int MatchedReaders() const { return writer_->MatchedReaders(); }
  /// Events dropped because the queue was full.
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    transport::EventKind kind = transport::EventKind::kInfo;
    std::uint64_t k = 0;
    double t_s = 0.0;
    std::int64_t t_ns = 0;
    std::uint8_t from = 0, to = 0;
    double value = 0.0;
    EventText code, detail;
  };
  static constexpr std::size_t kSlots = 128;

  /// True (and the repeat window restarted) if `code` may be sent now.
  bool Claim(safety::Alarm code);
  void Enqueue(transport::EventKind kind, std::uint64_t k, double t_s, std::string_view code,
               std::uint8_t from, std::uint8_t to, double value, std::string_view detail);
  void Run();

  std::unique_ptr<transport::Writer<transport::EventMsg>> writer_;
  std::string source_;
  double dt_s_;
  std::int64_t repeat_ns_;
  std::uint64_t seq_ = 0;  ///< written by the helper thread only
  std::array<std::int64_t, static_cast<std::size_t>(safety::Alarm::kCount)> last_sent_ns_;
  std::vector<Slot> slots_;
  std::size_t head_ = 0, count_ = 0;  ///< guarded by mutex_
  std::atomic<std::uint64_t> dropped_{0};
  bool stop_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread thread_;
};

/// Reports kStarting with `unmatched()` (what has not matched yet) as the heartbeat detail
/// until it returns empty, then kReady, and returns true when a START directive for `name`
/// (or "*") has arrived and everything has matched. Returns false if stop was requested.
bool WaitForStart(transport::Reader<transport::DirectiveMsg>& directives, const std::string& name,
                  Counters& counters, const std::function<std::string()>& unmatched);

/// True if a STOP directive for `name` (or "*") is waiting in the reader.
bool StopDirected(transport::Reader<transport::DirectiveMsg>& directives, const std::string& name);

/// Logs the effective scenario once and runs body, turning errors into exit codes with one
/// clear line on stderr: InputError → 2 ("amdtdc-NAME: error: ..."), TransportError and other
/// exceptions → 1.
int RunService(const ServiceOptions& o, const std::function<int()>& body);

}  // namespace amdtdc::service
