#include "recorder_service.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <thread>

#include "amdtdc/common/csv.hpp"
#include "amdtdc/common/error.hpp"
#include "amdtdc/common/json.hpp"
#include "amdtdc/common/realtime.hpp"
#include "amdtdc/record/record_file.hpp"

namespace amdtdc::recorder {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// After a stop, a taker goes on until its readers have been quiet this long (samples still in
/// flight, the services' last heartbeats), but no longer than kDrainCapNs.
constexpr std::int64_t kQuietNs = 250'000'000;
constexpr std::int64_t kDrainCapNs = 2'000'000'000;
/// Samples queued per topic before new ones are dropped (and counted): a disk that stalls for
/// minutes must not exhaust memory. ~17 min of one loop topic at 1 kHz.
constexpr std::size_t kMaxQueued = 1u << 20;
constexpr std::int64_t kFlushEveryNs = 1'000'000'000;

}  // namespace

/// One recorded topic: its reader, the queue between the taker and the writer thread, the file.
class Channel {
 public:
  Channel(const record::TopicInfo& info, const fs::path& dir, service::Counters& counters)
      : info_(info), file_(record::RecordPath(dir, info), info), counters_(counters) {}
  virtual ~Channel() = default;

  const record::TopicInfo& info() const { return info_; }
  virtual bool Wait(std::chrono::nanoseconds timeout) = 0;
  /// Takes every sample available now, each stamped with the time it was taken, into the
  /// queue. Returns how many. Taker thread only.
  virtual std::size_t TakeAvailable() = 0;
  virtual int MatchedWriters() const = 0;
  virtual std::uint64_t Rejected() const = 0;
  virtual std::uint64_t Lost() const = 0;
  /// Appends what is queued to the file. Returns how many. Writer thread only.
  virtual std::size_t WriteQueued() = 0;
  void Flush() { file_.Flush(); }
  void Close() { file_.Close(); }
  std::uint64_t dropped() const { return dropped_.load(); }

  /// The topic's entry of index.json (after Close()).
  void AddToIndex(JsonWriter& j) {
    j.BeginObject(info_.name);
    j.String("topic", info_.topic).String("type", info_.type);
    j.String("file", file_.path().filename().string());
    j.Integer("samples", static_cast<long long>(file_.records()));
    if (info_.loop) {
      std::sort(ks_.begin(), ks_.end());
      const auto distinct =
          static_cast<std::uint64_t>(std::unique(ks_.begin(), ks_.end()) - ks_.begin());
      const bool any = distinct > 0;
      j.Number("first_k", any ? static_cast<double>(ks_.front()) : std::nan(""));
      j.Number("last_k", any ? static_cast<double>(ks_[distinct - 1]) : std::nan(""));
      j.Integer("missing_k",
                any ? static_cast<long long>(ks_[distinct - 1] - ks_.front() + 1 - distinct) : 0);
      j.Integer("duplicate_k", static_cast<long long>(file_.records() - distinct));
    }
    j.Integer("dropped", static_cast<long long>(dropped()));
    j.Integer("rejected", static_cast<long long>(Rejected()));
    j.Integer("dds_lost", static_cast<long long>(Lost()));
    j.EndObject();
  }

 protected:
  record::TopicInfo info_;
  record::RecordWriter file_;
  service::Counters& counters_;
  std::atomic<std::uint64_t> dropped_{0};
  std::vector<std::uint64_t> ks_;  ///< loop topics: every k written (writer thread)
};

namespace {

template <typename Msg>
class TypedChannel final : public Channel {
 public:
  using Observe = std::function<void(const Msg&)>;
  TypedChannel(const fs::path& dir, transport::Participant& p, const char* profile,
               service::Counters& counters, Observe observe = {})
      : Channel(record::TopicOf<Msg>::kInfo, dir, counters),
        reader_(p.MakeReader<Msg>(record::TopicOf<Msg>::kInfo.topic, profile)),
        observe_(std::move(observe)) {}

  bool Wait(std::chrono::nanoseconds timeout) override { return reader_->Wait(timeout); }
  int MatchedWriters() const override { return reader_->MatchedWriters(); }
  std::uint64_t Rejected() const override { return reader_->rejected(); }
  std::uint64_t Lost() const override { return reader_->lost(); }

  std::size_t TakeAvailable() override {
    std::size_t n = 0;
    while (reader_->Take(sample_)) {
      const std::int64_t t = rt::MonotonicNs();
      ++n;
      counters_.samples_in.fetch_add(1, std::memory_order_relaxed);
      if (observe_) observe_(sample_);
      std::lock_guard<std::mutex> lock(mutex_);
      if (queue_.size() >= kMaxQueued) {
        dropped_.fetch_add(1);
        continue;
      }
      queue_.emplace_back(t, sample_);
    }
    return n;
  }

  std::size_t WriteQueued() override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.swap(writing_);
    }
    for (const auto& [t, m] : writing_) {
      file_.Append(t, m);
      if constexpr (requires { m.k; }) {
        if (info_.loop) ks_.push_back(m.k);
      }
    }
    const std::size_t n = writing_.size();
    writing_.clear();
    return n;
  }

 private:
  std::unique_ptr<transport::Reader<Msg>> reader_;
  Observe observe_;
  Msg sample_{};
  std::mutex mutex_;
  std::vector<std::pair<std::int64_t, Msg>> queue_;    ///< guarded by mutex_
  std::vector<std::pair<std::int64_t, Msg>> writing_;  ///< writer thread
};

bool ForUs(const transport::DirectiveMsg& d) { return d.target == "*" || d.target == "recorder"; }

}  // namespace

RecorderService::RecorderService(const service::ServiceOptions& o,
                                 transport::Participant& participant, service::Counters& counters)
    : options_(o), dir_(o.out), counters_(counters) {
  if (o.out.empty()) throw InputError("--out DIR is required: the folder to record into");
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) {
    throw InputError("--out " + o.out + ": cannot create the folder: " +
                     (ec ? ec.message() : "a file of that name exists"));
  }
  // An index is written only by a recorder that finished: a stale one must not describe this run.
  fs::remove(dir_ / "index.json", ec);

  using namespace transport;
  namespace qos = transport::profile;
  loop_.push_back(std::make_unique<TypedChannel<PlantOutputMsg>>(
      dir_, participant, qos::kRecorderLoopReader, counters_,
      [this](const PlantOutputMsg& m) { counters_.k.store(m.k, std::memory_order_relaxed); }));
  loop_.push_back(std::make_unique<TypedChannel<MeasurementMsg>>(
      dir_, participant, qos::kRecorderLoopReader, counters_));
  loop_.push_back(std::make_unique<TypedChannel<CommandMsg>>(dir_, participant,
                                                             qos::kRecorderLoopReader, counters_));
  supervision_.push_back(std::make_unique<TypedChannel<HeartbeatMsg>>(
      dir_, participant, qos::kStatusReader, counters_));
  supervision_.push_back(
      std::make_unique<TypedChannel<StatusMsg>>(dir_, participant, qos::kStatusReader, counters_));
  supervision_.push_back(
      std::make_unique<TypedChannel<EventMsg>>(dir_, participant, qos::kEventReader, counters_));
  // Directives are recorded and obeyed through the same reader (one taker per reader).
  supervision_.push_back(std::make_unique<TypedChannel<DirectiveMsg>>(
      dir_, participant, qos::kDirectiveReader, counters_, [this](const DirectiveMsg& d) {
        if (!ForUs(d)) return;
        if (d.kind == DirectiveKind::kStart) started_.store(true);
        if (d.kind == DirectiveKind::kStop) service::RequestStop();
      }));
}

RecorderService::~RecorderService() = default;

std::string RecorderService::Unmatched() const {
  std::string missing;
  for (const auto& c : loop_) {
    if (c->MatchedWriters() < 1)
      missing += (missing.empty() ? "" : ", ") + std::string(c->info().name);
  }
  return missing;
}

// One thread per loop reader rather than one thread visiting them in turn: Reader::Wait blocks
// on one reader only, so a shared thread would sit in one topic's Wait while another topic's
// burst (lockstep runs thousands of samples a second) fills its history, and would stamp that
// topic's receive times late by up to its timeout. Each loop taker sleeps in its own Wait and
// takes a sample within one wake-up of its arrival.
void RecorderService::TakeLoop(Channel& c) {
  std::int64_t last_sample = rt::MonotonicNs(), stop_seen = -1;
  while (true) {
    if (c.Wait(100ms) && c.TakeAvailable() > 0) last_sample = rt::MonotonicNs();
    if (!service::StopRequested()) continue;
    const std::int64_t now = rt::MonotonicNs();
    if (stop_seen < 0) stop_seen = now;
    if (now - last_sample >= kQuietNs || now - stop_seen >= kDrainCapNs) break;
  }
  takers_running_.fetch_sub(1);
}

// The supervision topics are a few hundred samples a second at most: one thread takes them
// all, waking on heartbeats (the busiest) or every 10 ms, so their receive times are late by
// at most 10 ms. Heartbeats never go quiet (ours among them), so after a stop it goes on for
// kQuietNs, long enough for the last heartbeats of services stopped by the same STOP, and
// until the loop takers are done.
void RecorderService::TakeSupervision() {
  std::int64_t stop_seen = -1;
  Channel& heartbeats = *supervision_.front();
  while (true) {
    heartbeats.Wait(10ms);
    for (const auto& c : supervision_) c->TakeAvailable();
    if (!service::StopRequested()) continue;
    const std::int64_t now = rt::MonotonicNs();
    if (stop_seen < 0) stop_seen = now;
    if (now - stop_seen >= kQuietNs && takers_running_.load() == 1) break;
  }
  takers_running_.fetch_sub(1);
}

void RecorderService::WriteLoop() {
  rt::UseNormalScheduling();  // the disk may stall; the takers must not wait behind it
  std::int64_t next_flush = rt::MonotonicNs() + kFlushEveryNs;
  while (true) {
    // Read before writing: a taker that ends after this has queued nothing we will miss.
    const bool last = takers_running_.load() == 0;
    try {
      std::size_t n = 0;
      for (const auto& c : loop_) n += c->WriteQueued();
      for (const auto& c : supervision_) n += c->WriteQueued();
      counters_.samples_out.fetch_add(n, std::memory_order_relaxed);
      if (last || rt::MonotonicNs() >= next_flush) {
        for (const auto& c : loop_) c->Flush();
        for (const auto& c : supervision_) c->Flush();
        next_flush = rt::MonotonicNs() + kFlushEveryNs;
      }
    } catch (const record::RecordError& e) {
      std::lock_guard<std::mutex> lock(error_mutex_);
      write_error_ = e.what();
      service::RequestStop();
      return;
    }
    if (last) return;
    std::this_thread::sleep_for(20ms);
  }
}

int RecorderService::Run() {
  takers_running_.store(static_cast<int>(loop_.size()) + 1);
  std::vector<std::thread> threads;
  for (const auto& c : loop_) threads.emplace_back([this, &c] { TakeLoop(*c); });
  threads.emplace_back([this] { TakeSupervision(); });
  threads.emplace_back([this] { WriteLoop(); });
  spdlog::info("recording {} topics into {}", loop_.size() + supervision_.size(), dir_.string());

  bool ready = false;
  while (!service::StopRequested()) {
    counters_.Alive(rt::MonotonicNs());
    if (!ready) {
      const std::string missing = Unmatched();
      counters_.SetDetail(missing.empty() ? "" : "waiting for writers of " + missing);
      if (missing.empty()) {
        ready = true;
        counters_.state.store(transport::ServiceState::kReady);
        spdlog::info("every loop topic has a writer");
      }
    }
    if (ready && started_.load()) counters_.state.store(transport::ServiceState::kRunning);
    std::uint64_t rejected = 0, lost = 0;
    for (const auto& c : loop_) rejected += c->Rejected(), lost += c->Lost() + c->dropped();
    for (const auto& c : supervision_) rejected += c->Rejected(), lost += c->Lost() + c->dropped();
    counters_.rejected.store(rejected, std::memory_order_relaxed);
    counters_.lost.store(lost, std::memory_order_relaxed);
    std::this_thread::sleep_for(50ms);
  }
  spdlog::info("stopping: taking what is still arriving, then closing the files");
  for (std::thread& t : threads) t.join();
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (!write_error_.empty()) {
      counters_.state.store(transport::ServiceState::kFailed);
      counters_.SetDetail(write_error_);
      throw std::runtime_error(write_error_ + " (the recording is incomplete)");
    }
  }
  for (const auto& c : loop_) c->Close();
  for (const auto& c : supervision_) c->Close();
  WriteIndex();
  std::uint64_t dropped = 0;
  for (const auto& c : loop_) dropped += c->dropped();
  for (const auto& c : supervision_) dropped += c->dropped();
  if (dropped > 0) spdlog::warn("{} samples were dropped: the disk was too slow", dropped);
  spdlog::info("done: {} samples recorded, index in {}", counters_.samples_out.load(),
               (dir_ / "index.json").string());
  counters_.state.store(transport::ServiceState::kFinished);
  return 0;
}

void RecorderService::WriteIndex() const {
  JsonWriter j;
  j.BeginObject();
  j.String("format", "amdrec").Integer("version", record::kVersion);
  j.BeginObject("topics");
  for (const auto& c : loop_) c->AddToIndex(j);
  for (const auto& c : supervision_) c->AddToIndex(j);
  j.EndObject();
  j.EndObject();
  WriteFileAtomically(dir_ / "index.json", j.str());
}

}  // namespace amdtdc::recorder
