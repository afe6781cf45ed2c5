#include "fault_layer.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "amdtdc/common/error.hpp"
#include "amdtdc/common/fault_spec.hpp"
#include "amdtdc/transport/participant.hpp"

namespace amdtdc::transport {
namespace internal {
namespace {

using fault::Kind;

constexpr const char* kVariable = "AMDTDC_FAULTS";

enum Mode : std::uint8_t { kOff = 0, kUnread = 1, kOn = 2, kBad = 3 };

/// A message fault in sample numbers: it acts on begin <= k < end.
struct Window {
  Kind kind;
  std::uint64_t begin;
  std::uint64_t end;
  double value;
  bool Contains(std::uint64_t k) const { return k >= begin && k < end; }
};

struct Config {
  std::vector<Window> sensor;
  std::vector<Window> command;
};

struct Registry {
  std::mutex mutex;
  bool read = false;                     // the environment was read or ConfigureFaults replaced it
  std::shared_ptr<const Config> config;  // null: no message fault
  std::string error;                     // non-empty: malformed
};

Registry& TheRegistry() {
  static Registry registry;
  return registry;
}

constinit std::atomic<std::uint64_t> dropped{0};
constinit std::atomic<std::uint64_t> delayed{0};
constinit std::atomic<std::uint64_t> corrupted{0};
constinit std::atomic<std::uint64_t> altered{0};

void Count(std::atomic<std::uint64_t>& counter) { counter.fetch_add(1, std::memory_order_relaxed); }

std::uint64_t ToSample(double k) {
  if (k >= 1.8e19) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(k);
}

/// The first k with k × dt >= t. T / dt is rarely exact in binary (0.015 / 0.001 =
/// 15.000000000000002): within a tolerance the nearest integer counts as exact.
std::uint64_t FirstSampleAtOrAfter(double t_s, double dt_s) {
  const double x = t_s / dt_s;
  const double nearest = std::round(x);
  const bool exact = std::abs(x - nearest) <= 1e-9 * std::max(1.0, nearest);
  return ToSample(exact ? nearest : std::ceil(x));
}

Window WindowOf(const fault::FaultSpec& s, double dt_s) {
  Window w{s.kind, 0, 0, s.value};
  if (s.duration_s > 0) {
    w.begin = FirstSampleAtOrAfter(s.at_s, dt_s);
    w.end = FirstSampleAtOrAfter(s.at_s + s.duration_s, dt_s);
  } else {
    w.begin = ToSample(std::round(s.at_s / dt_s));
    w.end = w.begin == std::numeric_limits<std::uint64_t>::max() ? w.begin : w.begin + 1;
  }
  return w;
}

/// Parses `dt=<seconds>;<spec>...`; null when there is no message fault. Throws
/// TransportError quoting `origin` and the text.
std::shared_ptr<const Config> Parse(const std::string& text, const std::string& origin) {
  const std::string where = origin + "='" + text + "': ";
  const std::size_t semi = text.find(';');
  const std::string_view head = std::string_view(text).substr(0, semi);
  if (!head.starts_with("dt=")) {
    throw TransportError(where +
                         "must start with dt=<seconds> (the control period), e.g. "
                         "dt=0.001;sensor:nan@5");
  }
  const std::string_view dt_text = head.substr(3);
  double dt_s = 0;
  const char* end = dt_text.data() + dt_text.size();
  const auto [ptr, ec] = std::from_chars(dt_text.data(), end, dt_s);
  if (ec != std::errc() || ptr != end || dt_text.empty() || !std::isfinite(dt_s) || dt_s <= 0) {
    throw TransportError(where + "dt '" + std::string(dt_text) +
                         "' must be a number of seconds > 0, e.g. dt=0.001");
  }
  std::vector<fault::FaultSpec> specs;
  try {
    specs = fault::ParseFaultList(semi == std::string::npos ? "" : text.substr(semi + 1));
  } catch (const InputError& e) {
    throw TransportError(where + e.what());
  }
  auto config = std::make_shared<Config>();
  for (const fault::FaultSpec& s : specs) {
    if (!s.message()) continue;
    (s.target == fault::Target::kSensor ? config->sensor : config->command)
        .push_back(WindowOf(s, dt_s));
  }
  if (config->sensor.empty() && config->command.empty()) return nullptr;
  return config;
}

/// The configuration in force, read from the environment on first use.
std::shared_ptr<const Config> Current() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!r.read) {
    r.read = true;
    const char* text = std::getenv(kVariable);
    try {
      r.config = text == nullptr || *text == '\0' ? nullptr : Parse(text, kVariable);
    } catch (const TransportError& e) {
      r.error = e.what();
    }
    const Mode mode = !r.error.empty() ? kBad : r.config ? kOn : kOff;
    fault_mode.store(mode, std::memory_order_relaxed);
  }
  if (!r.error.empty()) throw TransportError(r.error);
  return r.config;
}

bool Any(const std::vector<Window>& windows, Kind kind, std::uint64_t k) {
  return std::any_of(windows.begin(), windows.end(),
                     [&](const Window& w) { return w.kind == kind && w.Contains(k); });
}

/// A uniform number in [0, 1) from (k, source): splitmix64's finaliser.
double UnitHash(std::uint64_t k, std::uint8_t source) {
  std::uint64_t z = k * 0x9E3779B97F4A7C15ull + source + 0xD1B54A32D192ED03ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

}  // namespace

constinit std::atomic<std::uint8_t> fault_mode{kUnread};

void CheckFaults() { Current(); }

bool MeasurementFaults::Apply(MeasurementMsg& msg) {
  const std::shared_ptr<const Config> config = Current();
  if (!config) return true;
  const std::vector<Window>& sensor = config->sensor;
  if (Any(sensor, Kind::kDropout, msg.k)) {
    Count(dropped);
    return false;
  }
  bool changed = false;
  if (have_last_ && Any(sensor, Kind::kStuck, msg.k)) {
    msg.disp_m = disp_m_;
    msg.vel_mps = vel_mps_;
    msg.accel_mps2 = accel_mps2_;
    msg.applied_force_n = applied_force_n_;
    changed = true;
  }
  for (const Window& w : sensor) {
    if (!w.Contains(msg.k)) continue;
    if (w.kind == Kind::kNan) {
      msg.accel_mps2 = std::numeric_limits<double>::quiet_NaN();
      changed = true;
    } else if (w.kind == Kind::kSpike) {
      msg.accel_mps2 += w.value;
      changed = true;
    }
  }
  if (changed) Count(altered);
  return true;
}

void MeasurementFaults::Sent(const MeasurementMsg& msg) {
  have_last_ = true;
  disp_m_ = msg.disp_m;
  vel_mps_ = msg.vel_mps;
  accel_mps2_ = msg.accel_mps2;
  applied_force_n_ = msg.applied_force_n;
}

CommandPlan PlanCommand(const CommandMsg& msg) {
  CommandPlan plan;
  const std::shared_ptr<const Config> config = Current();
  if (!config) return plan;
  for (const Window& w : config->command) {
    if (!w.Contains(msg.k)) continue;
    if (w.kind == Kind::kDrop) {
      plan.drop = plan.drop || UnitHash(msg.k, msg.source) < w.value / 100.0;
    } else if (w.kind == Kind::kDelay) {
      const auto delay = std::chrono::nanoseconds(static_cast<std::int64_t>(w.value * 1e6));
      plan.delay = std::max(plan.delay, delay);
    } else if (w.kind == Kind::kCorrupt) {
      plan.corrupt = true;
    }
  }
  if (plan.drop) {
    Count(dropped);
    return CommandPlan{true, false, {}};
  }
  if (plan.corrupt) Count(corrupted);
  if (plan.delay > std::chrono::nanoseconds::zero()) Count(delayed);
  return plan;
}

void CorruptCommand(idl::Command& sample) {
  // A mantissa bit: the value stays plausible, so only the CRC can tell.
  std::uint64_t bits = 0;
  const double force_n = sample.force_n();
  std::memcpy(&bits, &force_n, sizeof bits);
  bits ^= std::uint64_t{1} << (sample.k() % 52);
  double flipped = 0;
  std::memcpy(&flipped, &bits, sizeof bits);
  sample.force_n(flipped);
}

// ---------------------------------------------------------------------------------------------
// CommandDelayQueue

void CommandDelayQueue::Start(Send send) {
  send_ = std::move(send);
  ring_.resize(64);
  thread_ = std::thread([this] { Run(); });
}

void CommandDelayQueue::Push(Clock::time_point due, const idl::Command& sample) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stop_) return;
    if (size_ == ring_.size()) {
      std::vector<Entry> bigger(std::max<std::size_t>(64, 2 * ring_.size()));
      for (std::size_t i = 0; i < size_; ++i) bigger[i] = ring_[(head_ + i) % ring_.size()];
      ring_ = std::move(bigger);
      head_ = 0;
    }
    ring_[(head_ + size_) % ring_.size()] = Entry{due, sample};
    ++size_;
  }
  wake_.notify_one();
}

void CommandDelayQueue::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    size_ = 0;
  }
  wake_.notify_one();
  if (thread_.joinable()) thread_.join();
}

void CommandDelayQueue::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    if (size_ == 0) {
      wake_.wait(lock);
      continue;
    }
    const Clock::time_point due = ring_[head_].due;
    if (Clock::now() < due) {
      wake_.wait_until(lock, due);
      continue;
    }
    idl::Command sample = ring_[head_].sample;
    head_ = (head_ + 1) % ring_.size();
    --size_;
    lock.unlock();
    send_(sample);
    lock.lock();
  }
}

}  // namespace internal

void ConfigureFaults(const std::string& list_with_dt) {
  std::shared_ptr<const internal::Config> config =
      list_with_dt.empty() ? nullptr : internal::Parse(list_with_dt, "ConfigureFaults");
  internal::Registry& r = internal::TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.read = true;
  r.config = std::move(config);
  r.error.clear();
  for (auto* counter :
       {&internal::dropped, &internal::delayed, &internal::corrupted, &internal::altered}) {
    counter->store(0, std::memory_order_relaxed);
  }
  internal::fault_mode.store(r.config ? internal::kOn : internal::kOff, std::memory_order_relaxed);
}

FaultCounters FaultStats() {
  return {internal::dropped.load(std::memory_order_relaxed),
          internal::delayed.load(std::memory_order_relaxed),
          internal::corrupted.load(std::memory_order_relaxed),
          internal::altered.load(std::memory_order_relaxed)};
}

}  // namespace amdtdc::transport
