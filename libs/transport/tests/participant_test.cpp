#include "amdtdc/transport/participant.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <tuple>

namespace amdtdc::transport {

// Field-wise equality for the round trips (messages.hpp defines none).
auto Tie(const WindBlockMsg& m) {
  return std::tie(m.first_k, m.count, m.columns, m.dt_s, m.last, m.forces_n);
}
auto Tie(const PlantOutputMsg& m) {
  return std::tie(m.k, m.t_publish_ns, m.disp_m, m.vel_mps, m.accel_mps2, m.applied_force_n,
                  m.t_s, m.twin_accel_mps2, m.stroke_m, m.actuator_mode);
}
auto Tie(const MeasurementMsg& m) {
  return std::tie(m.k, m.t_plant_ns, m.t_publish_ns, m.disp_m, m.vel_mps, m.accel_mps2,
                  m.applied_force_n, m.quality);
}
auto Tie(const CommandMsg& m) {
  return std::tie(m.k, m.t_plant_ns, m.t_sensor_ns, m.t_publish_ns, m.force_n, m.mode,
                  m.source);
}
auto Tie(const PlantStateMsg& m) {
  return std::tie(m.k, m.t_s, m.applied_force_n, m.disp_m, m.vel_mps, m.accel_mps2);
}
auto Tie(const HeartbeatMsg& m) {
  return std::tie(m.service, m.host, m.pid, m.seq, m.t_ns, m.state, m.detail, m.k, m.samples_in,
                  m.samples_out, m.rejected, m.late, m.lost, m.deadline_missed, m.loop_allocations,
                  m.overruns, m.latency_p50_us, m.latency_p99_us, m.latency_max_us, m.top_accel_mps2,
                  m.force_n, m.mode);
}
auto Tie(const ServiceHealthMsg& m) {
  return std::tie(m.service, m.pid, m.state, m.alive, m.heartbeat_age_s, m.k, m.rejected,
                  m.deadline_missed);
}
bool operator==(const ServiceHealthMsg& a, const ServiceHealthMsg& b) { return Tie(a) == Tie(b); }
auto Tie(const StatusMsg& m) {
  return std::tie(m.t_ns, m.seq, m.mode, m.k, m.t_s, m.top_accel_mps2, m.force_n, m.late_commands,
                  m.lost_commands, m.deadline_missed, m.latency_p50_us, m.latency_p99_us,
                  m.latency_max_us, m.services, m.mode_reason, m.mode_since_s, m.alarms);
}
auto Tie(const DirectiveMsg& m) {
  return std::tie(m.seq, m.t_ns, m.kind, m.target, m.mode, m.reason);
}
auto Tie(const EventMsg& m) {
  return std::tie(m.source, m.seq, m.t_ns, m.k, m.t_s, m.kind, m.code, m.from_mode, m.to_mode,
                  m.value, m.detail);
}

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// A domain in 1..200 for this test process; `offset` separates the tests of one process.
int TestDomain(int offset) {
  return 1 + static_cast<int>(
                 (static_cast<unsigned>(getpid()) * 13u + static_cast<unsigned>(offset)) % 200u);
}

/// Topic names private to this process, so that test processes that happen to share a
/// domain never see each other's samples.
std::string TestTopic(const char* topic) {
  return std::string(topic) + "/test-" + std::to_string(getpid());
}

ParticipantOptions Options(int domain, const std::string& name) {
  ParticipantOptions o;
  o.domain = domain;
  o.name = name;
  return o;
}

/// Polls `done` until it holds or `limit` passes (discovery takes a few ms to a few 100 ms).
bool Eventually(const std::function<bool()>& done, std::chrono::milliseconds limit = 10s) {
  const auto end = Clock::now() + limit;
  while (!done()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

template <typename W, typename R>
bool Matched(W& writer, R& reader) {
  return Eventually([&] { return writer.MatchedReaders() >= 1 && reader.MatchedWriters() >= 1; });
}

/// Waits for and takes one sample, with a bounded wait.
template <typename Msg>
bool TakeWithin(Reader<Msg>& reader, Msg& out, std::chrono::milliseconds limit = 5s) {
  const auto end = Clock::now() + limit;
  while (Clock::now() < end) {
    if (reader.Take(out)) return true;
    reader.Wait(50ms);
  }
  return reader.Take(out);
}

/// Ends the test process if its scope has not closed within `limit`: a deadlock in Fast DDS
/// (see the durability note of loop_writer in amdtdc_qos.xml) fails the test instead of
/// hanging it. Declare it first, so that it outlives every DDS entity of the test.
class Watchdog {
 public:
  explicit Watchdog(std::chrono::seconds limit)
      : thread_([this, limit] {
          std::unique_lock<std::mutex> lock(mutex_);
          if (!done_cv_.wait_for(lock, limit, [this] { return done_; })) {
            std::fprintf(stderr, "watchdog: test still running after %llds (deadlock?)\n",
                         static_cast<long long>(limit.count()));
            std::_Exit(3);
          }
        }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

// ---------------------------------------------------------------------------------------------
// One case per message type: a sample with every field set, the topic and the profiles.

template <typename Msg>
struct Case;

template <>
struct Case<WindBlockMsg> {
  static constexpr const char* kTopic = kWindTopic;
  static constexpr const char* kWriter = profile::kWindWriter;
  static constexpr const char* kReader = profile::kWindReader;
  static WindBlockMsg Sample() {
    WindBlockMsg m;
    m.first_k = 4096;
    m.count = 3;
    m.columns = 2;
    m.dt_s = 0.001;
    m.last = true;
    m.forces_n = {1.5, -2.5, 3.25, 4e3, -5e-3, 6.0};
    return m;
  }
};
template <>
struct Case<PlantOutputMsg> {
  static constexpr const char* kTopic = kPlantOutputTopic;
  static constexpr const char* kWriter = profile::kLoopWriter;
  static constexpr const char* kReader = profile::kLoopReader;
  static PlantOutputMsg Sample() {
    return {123456789012ull, -42, 0.01, -0.2, 3.5, -1234.5, 123456.789, -7.25, 0.07, 3};
  }
};
template <>
struct Case<MeasurementMsg> {
  static constexpr const char* kTopic = kMeasurementTopic;
  static constexpr const char* kWriter = profile::kLoopWriter;
  static constexpr const char* kReader = profile::kLoopReader;
  static MeasurementMsg Sample() { return {77, 1000, 2000, 0.5, -0.25, 9.81, 250.0, 0x5u}; }
};
template <>
struct Case<CommandMsg> {
  static constexpr const char* kTopic = kCommandTopic;
  static constexpr const char* kWriter = profile::kLoopWriter;
  static constexpr const char* kReader = profile::kLoopReader;
  static CommandMsg Sample() { return {78, 1000, 2000, 3000, -5000.25, 1, 1}; }
};
template <>
struct Case<PlantStateMsg> {
  static constexpr const char* kTopic = kPlantStateTopic;
  static constexpr const char* kWriter = profile::kStatusWriter;
  static constexpr const char* kReader = profile::kMonitorReader;
  static PlantStateMsg Sample() {
    return {9, 0.009, 12.5, {1, 2, 3, 4, 5}, {-1, -2, -3, -4, -5}, {0.1, 0.2, 0.3, 0.4, 0.5}};
  }
};
template <>
struct Case<HeartbeatMsg> {
  static constexpr const char* kTopic = kHeartbeatTopic;
  static constexpr const char* kWriter = profile::kStatusWriter;
  static constexpr const char* kReader = profile::kStatusReader;
  static HeartbeatMsg Sample() {
    return {"sensor", "roof-1", 4242, 17, 123456, ServiceState::kRunning, "all matched", 1000, 1001, 1002, 3,
            4,        5,    6,  0,  2, 210.5, 480.25, 990.0, -0.125, 1234.5, 2};
  }
};
template <>
struct Case<StatusMsg> {
  static constexpr const char* kTopic = kStatusTopic;
  static constexpr const char* kWriter = profile::kStatusWriter;
  static constexpr const char* kReader = profile::kStatusReader;
  static StatusMsg Sample() {
    StatusMsg m{5, 6, 1, 7000, 7.0, -0.3, 800.0, 1, 2, 3, 110.5, 250.25, 900.0, {}, "", 0.0, {}};
    m.services = {{"plant", 11, ServiceState::kRunning, true, 0.05, 7000, 0, 1},
                  {"controller", 12, ServiceState::kFailed, false, 2.5, 6990, 4, 9}};
    m.mode = 3;
    m.mode_reason = "no valid command for 5 ms";
    m.mode_since_s = 6.5;
    m.alarms = {"command_timeout", "heartbeat_lost"};
    return m;
  }
};
template <>
struct Case<DirectiveMsg> {
  static constexpr const char* kTopic = kDirectiveTopic;
  static constexpr const char* kWriter = profile::kDirectiveWriter;
  static constexpr const char* kReader = profile::kDirectiveReader;
  static DirectiveMsg Sample() {
    return {3, 99, DirectiveKind::kActuatorMode, "plant", 2, "measurement spike"};
  }
};
template <>
struct Case<EventMsg> {
  static constexpr const char* kTopic = kEventTopic;
  static constexpr const char* kWriter = profile::kEventWriter;
  static constexpr const char* kReader = profile::kEventReader;
  static EventMsg Sample() {
    return {"supervisor", 4, 77, 5000, 5.0, EventKind::kTransition, "command_timeout", 1, 3,
            5.25, "no valid command for 5 ms"};
  }
};

template <typename Msg>
class RoundTrip : public ::testing::Test {};

using AllMessages = ::testing::Types<WindBlockMsg, PlantOutputMsg, MeasurementMsg, CommandMsg,
                                     PlantStateMsg, HeartbeatMsg, StatusMsg, DirectiveMsg,
                                     EventMsg>;
TYPED_TEST_SUITE(RoundTrip, AllMessages);

TYPED_TEST(RoundTrip, EveryFieldArrivesUnchanged) {
  using Msg = TypeParam;
  const int domain = TestDomain(1);
  Participant pub(Options(domain, "test-pub"));
  Participant sub(Options(domain, "test-sub"));
  const std::string topic = TestTopic(Case<Msg>::kTopic);
  auto writer = pub.MakeWriter<Msg>(topic, Case<Msg>::kWriter);
  auto reader = sub.MakeReader<Msg>(topic, Case<Msg>::kReader);
  ASSERT_TRUE(Matched(*writer, *reader));

  const Msg sent = Case<Msg>::Sample();
  ASSERT_TRUE(writer->Write(sent));
  Msg got{};
  ASSERT_TRUE(TakeWithin(*reader, got));
  EXPECT_TRUE(Tie(got) == Tie(sent));
  EXPECT_EQ(reader->rejected(), 0u);
  EXPECT_EQ(reader->lost(), 0u);
}

// ---------------------------------------------------------------------------------------------

TEST(Writer, RefusesAMalformedMessageWithoutSendingIt) {
  Participant p(Options(TestDomain(2), "test-malformed"));
  auto wind = p.MakeWriter<WindBlockMsg>(TestTopic(kWindTopic), profile::kWindWriter);
  WindBlockMsg m = Case<WindBlockMsg>::Sample();
  m.forces_n.pop_back();  // 5 values for 3 steps x 2 columns
  EXPECT_FALSE(wind->Write(m));
  auto hb = p.MakeWriter<HeartbeatMsg>(TestTopic(kHeartbeatTopic), profile::kStatusWriter);
  HeartbeatMsg h = Case<HeartbeatMsg>::Sample();
  h.state = static_cast<ServiceState>(9);
  EXPECT_FALSE(hb->Write(h));
}

TEST(Writer, SendsAWindBlockLargerThanOneDatagram) {
  const int domain = TestDomain(3);
  Participant pub(Options(domain, "test-pub"));
  Participant sub(Options(domain, "test-sub"));
  auto writer = pub.MakeWriter<WindBlockMsg>(TestTopic(kWindTopic), profile::kWindWriter);
  auto reader = sub.MakeReader<WindBlockMsg>(TestTopic(kWindTopic), profile::kWindReader);
  ASSERT_TRUE(Matched(*writer, *reader));
  WindBlockMsg m;
  m.count = 4000;
  m.columns = 5;  // 20 000 doubles = 160 kB
  m.dt_s = 0.001;
  for (std::uint32_t i = 0; i < m.count * m.columns; ++i) m.forces_n.push_back(0.5 * i);
  ASSERT_TRUE(writer->Write(m));
  WindBlockMsg got;
  ASSERT_TRUE(TakeWithin(*reader, got));
  EXPECT_TRUE(Tie(got) == Tie(m));
}

TEST(Reader, WaitTimesOutWithoutData) {
  Participant p(Options(TestDomain(4), "test-wait"));
  auto reader = p.MakeReader<CommandMsg>(TestTopic(kCommandTopic), profile::kLoopReader);
  const auto t0 = Clock::now();
  EXPECT_FALSE(reader->Wait(100ms));
  const auto waited = Clock::now() - t0;
  EXPECT_GE(waited, 90ms);
  EXPECT_LT(waited, 1s);
  CommandMsg c;
  EXPECT_FALSE(reader->Take(c));
}

TEST(Reader, InterruptWakesAWaitingThreadPromptly) {
  Participant p(Options(TestDomain(5), "test-interrupt"));
  auto reader = p.MakeReader<CommandMsg>(TestTopic(kCommandTopic), profile::kLoopReader);
  std::atomic<bool> returned{false};
  std::atomic<bool> result{true};
  Clock::time_point woke;
  std::thread waiter([&] {
    result = reader->Wait(30s);
    woke = Clock::now();
    returned = true;
  });
  // Let the waiter block first (if it has not yet, the interrupt is kept for its Wait).
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(returned);
  const auto interrupted = Clock::now();
  reader->Interrupt();
  waiter.join();
  EXPECT_FALSE(result);
  EXPECT_LT(woke - interrupted, 100ms);
}

TEST(Reader, AnInterruptBeforeWaitIsConsumedByOneWait) {
  Participant p(Options(TestDomain(6), "test-interrupt"));
  auto reader = p.MakeReader<CommandMsg>(TestTopic(kCommandTopic), profile::kLoopReader);
  reader->Interrupt();
  const auto t0 = Clock::now();
  EXPECT_FALSE(reader->Wait(10s));
  EXPECT_LT(Clock::now() - t0, 100ms);
  EXPECT_FALSE(reader->Wait(20ms));  // a plain timeout again: the interrupt was consumed
}

TEST(Reader, WaitReturnsAtOnceWhileUntakenSamplesRemain) {
  const int domain = TestDomain(7);
  Participant pub(Options(domain, "test-pub"));
  Participant sub(Options(domain, "test-sub"));
  const std::string topic = TestTopic(kCommandTopic);
  auto writer = pub.MakeWriter<CommandMsg>(topic, profile::kLoopWriter);
  auto reader = sub.MakeReader<CommandMsg>(topic, profile::kLoopReader);
  ASSERT_TRUE(Matched(*writer, *reader));
  for (std::uint64_t k = 0; k < 3; ++k) ASSERT_TRUE(writer->Write(CommandMsg{k, 0, 0, 0, 1.0, 0}));
  CommandMsg c;
  ASSERT_TRUE(TakeWithin(*reader, c));
  EXPECT_EQ(c.k, 0u);
  ASSERT_TRUE(Eventually([&] { return reader->Wait(0ns); }, 2s));
  for (std::uint64_t k = 1; k < 3; ++k) {
    ASSERT_TRUE(reader->Wait(1s));
    ASSERT_TRUE(reader->Take(c));
    EXPECT_EQ(c.k, k);  // in order, none lost
  }
  EXPECT_FALSE(reader->Take(c));
}

TEST(Reader, LateJoinerGetsTheLatestHeartbeatOfEachService) {
  const int domain = TestDomain(8);
  Participant pub(Options(domain, "test-pub"));
  const std::string topic = TestTopic(kHeartbeatTopic);
  auto writer = pub.MakeWriter<HeartbeatMsg>(topic, profile::kStatusWriter);
  HeartbeatMsg h = Case<HeartbeatMsg>::Sample();
  for (std::uint64_t seq = 1; seq <= 3; ++seq) {
    h.service = "plant";
    h.seq = seq;
    ASSERT_TRUE(writer->Write(h));
    if (seq == 1) {
      h.service = "sensor";
      ASSERT_TRUE(writer->Write(h));
    }
  }

  Participant sub(Options(domain, "test-late"));
  auto reader = sub.MakeReader<HeartbeatMsg>(topic, profile::kStatusReader);
  std::map<std::string, std::uint64_t> latest;
  int samples = 0;
  ASSERT_TRUE(Eventually([&] {
    HeartbeatMsg got;
    while (reader->Take(got)) {
      latest[got.service] = got.seq;
      ++samples;
    }
    return latest.size() == 2;
  }));
  EXPECT_EQ(latest["plant"], 3u);
  EXPECT_EQ(latest["sensor"], 1u);
  EXPECT_EQ(samples, 2);  // KEEP_LAST 1 per service: the older plant heartbeats are gone
}

TEST(Writer, LoopWriterNeverBlocksWithoutAReader) {
  Participant p(Options(TestDomain(9), "test-noblock"));
  auto writer = p.MakeWriter<PlantOutputMsg>(TestTopic(kPlantOutputTopic), profile::kLoopWriter);
  const auto t0 = Clock::now();
  for (std::uint64_t k = 0; k < 10000; ++k) {
    ASSERT_TRUE(writer->Write(PlantOutputMsg{k, 0, 0, 0, 0, 0, 0})) << "k = " << k;
  }
  EXPECT_LT(Clock::now() - t0, 2s);
}

TEST(Writer, ReliableLoopWriterNeverBlocksOnAReaderThatTakesNothing) {
  const Watchdog watchdog(30s);
  const int domain = TestDomain(10);
  Participant pub(Options(domain, "test-pub"));
  Participant sub(Options(domain, "test-sub"));
  const std::string topic = TestTopic(kCommandTopic);
  // The lockstep (reliable) loop writer is the one that could wait for acknowledgements.
  auto writer = pub.MakeWriter<CommandMsg>(topic, profile::kLoopWriterLockstep);
  // Two reliable readers that never take: a KEEP_LAST one (its history overwrites) and a
  // bounded KEEP_ALL one, which refuses samples once full and so never acknowledges them.
  auto keep_last = sub.MakeReader<CommandMsg>(topic, profile::kLoopReaderLockstep);
  auto keep_all = sub.MakeReader<CommandMsg>(topic, profile::kWindReader);
  ASSERT_TRUE(Eventually([&] {
    return writer->MatchedReaders() == 2 && keep_last->MatchedWriters() == 1 &&
           keep_all->MatchedWriters() == 1;
  }));
  const auto t0 = Clock::now();
  for (std::uint64_t k = 0; k < 10000; ++k) {
    ASSERT_TRUE(writer->Write(CommandMsg{k, 0, 0, 0, 1.0, 0})) << "k = " << k;
  }
  EXPECT_LT(Clock::now() - t0, 3s);
  // The newest samples survive in the KEEP_LAST 8 histories and reach the KEEP_LAST reader.
  CommandMsg c;
  EXPECT_TRUE(Eventually([&] {
    while (keep_last->Take(c)) {
      if (c.k == 9999u) return true;
    }
    keep_last->Wait(50ms);
    return false;
  }));
}

TEST(Writer, WindWriterIsPacedByAReaderThatDoesNotTake) {
  const Watchdog watchdog(30s);
  const int domain = TestDomain(18);
  Participant pub(Options(domain, "test-pub"));
  Participant sub(Options(domain, "test-sub"));
  const std::string topic = TestTopic(kWindTopic);
  auto writer = pub.MakeWriter<WindBlockMsg>(topic, profile::kWindWriter);
  auto reader = sub.MakeReader<WindBlockMsg>(topic, profile::kWindReader);
  ASSERT_TRUE(Matched(*writer, *reader));
  WindBlockMsg block = Case<WindBlockMsg>::Sample();
  // KEEP_ALL bounded to 16 on both sides: once the reader holds 16 and the writer 16 more,
  // unacknowledged, Write() refuses (after at most max_blocking_time, 100 ms; Fast DDS 2.9
  // sometimes refuses at once when its history first fills).
  int accepted = 0;
  auto refusal = Clock::duration::zero();
  for (int i = 0; i < 64; ++i) {
    block.first_k = static_cast<std::uint64_t>(i) * block.count;
    const auto t0 = Clock::now();
    if (!writer->Write(block)) {
      refusal = Clock::now() - t0;
      break;
    }
    ++accepted;
  }
  EXPECT_GE(accepted, 16);
  EXPECT_LE(accepted, 32);
  EXPECT_LT(refusal, 500ms);
  // Once the plant takes, nothing was lost: every accepted block arrives, in order.
  WindBlockMsg got;
  for (int i = 0; i < accepted; ++i) {
    ASSERT_TRUE(TakeWithin(*reader, got)) << "block " << i;
    EXPECT_EQ(got.first_k, static_cast<std::uint64_t>(i) * block.count);
  }
  // And the writer is free again once the acknowledgements are back.
  EXPECT_TRUE(Eventually([&] { return writer->Write(block); }, 3s));
}

TEST(Reader, LateLoopReaderGetsOnlyNewSamples) {
  // loop_writer is TRANSIENT_LOCAL (to dodge a 2.9.1 deadlock), loop_reader VOLATILE: a reader
  // that joins late must not be handed the writer's history.
  const int domain = TestDomain(19);
  Participant pub(Options(domain, "test-pub"));
  const std::string topic = TestTopic(kCommandTopic);
  auto writer = pub.MakeWriter<CommandMsg>(topic, profile::kLoopWriter);
  for (std::uint64_t k = 0; k < 5; ++k) ASSERT_TRUE(writer->Write(CommandMsg{k, 0, 0, 0, 1.0, 0}));
  Participant sub(Options(domain, "test-late"));
  auto reader = sub.MakeReader<CommandMsg>(topic, profile::kLoopReader);
  ASSERT_TRUE(Matched(*writer, *reader));
  EXPECT_FALSE(reader->Wait(200ms));
  ASSERT_TRUE(writer->Write(CommandMsg{100, 0, 0, 0, 1.0, 0}));
  CommandMsg c;
  ASSERT_TRUE(TakeWithin(*reader, c));
  EXPECT_EQ(c.k, 100u);
}

TEST(Participant, MatchedCountsRiseToOneAfterDiscovery) {
  const int domain = TestDomain(11);
  Participant pub(Options(domain, "test-pub"));
  const std::string topic = TestTopic(kMeasurementTopic);
  auto writer = pub.MakeWriter<MeasurementMsg>(topic, profile::kLoopWriter);
  EXPECT_EQ(writer->MatchedReaders(), 0);
  Participant sub(Options(domain, "test-sub"));
  auto reader = sub.MakeReader<MeasurementMsg>(topic, profile::kLoopReader);
  ASSERT_TRUE(Matched(*writer, *reader));
  EXPECT_EQ(writer->MatchedReaders(), 1);
  EXPECT_EQ(reader->MatchedWriters(), 1);
  reader.reset();
  EXPECT_TRUE(Eventually([&] { return writer->MatchedReaders() == 0; }));
}

TEST(Participant, LoopReaderWithoutDeadlineMatchesAOneMillisecondWriter) {
  // loop_reader requests no deadline (infinite >= any offer), so it matches a writer offering
  // 1 ms; a monitor reader (best effort) matches the reliable writer too.
  const int domain = TestDomain(12);
  Participant sub(Options(domain, "test-sub"));  // loads the deployed profiles first
  ParticipantOptions o = Options(domain, "test-pub");
  o.qos_file = AMDTDC_SOURCE_DIR "/libs/transport/tests/extra_qos.xml";
  Participant pub(o);
  const std::string topic = TestTopic(kPlantOutputTopic);
  auto writer = pub.MakeWriter<PlantOutputMsg>(topic, "test_loop_writer_1ms_deadline");
  auto loop = sub.MakeReader<PlantOutputMsg>(topic, profile::kLoopReader);
  auto monitor = sub.MakeReader<PlantOutputMsg>(topic, profile::kMonitorReader);
  ASSERT_TRUE(Eventually([&] {
    return writer->MatchedReaders() == 2 && loop->MatchedWriters() == 1 &&
           monitor->MatchedWriters() == 1;
  }));
  ASSERT_TRUE(writer->Write(Case<PlantOutputMsg>::Sample()));
  PlantOutputMsg got;
  ASSERT_TRUE(TakeWithin(*loop, got));
  // Then silent: the offered deadline is missed (and over-counted by Fast DDS 2.9).
  EXPECT_TRUE(Eventually([&] { return writer->DdsDeadlineMisses() >= 1; }, 1s));
}

TEST(Writer, ShippedLoopWriterDeadlineIsTwoPeriodsWithoutAStorm) {
  // A silent writer with the shipped 2 ms offered deadline reports about one miss per 2 ms;
  // the 2.9 storm at 1 ms would report thousands in the same time.
  Participant p(Options(TestDomain(17), "test-deadline"));
  auto writer = p.MakeWriter<PlantOutputMsg>(TestTopic(kPlantOutputTopic), profile::kLoopWriter);
  ASSERT_TRUE(writer->Write(Case<PlantOutputMsg>::Sample()));
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(200ms);
  const double elapsed_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const auto misses = writer->DdsDeadlineMisses();
  EXPECT_GT(misses, 0u);
  EXPECT_LT(static_cast<double>(misses), elapsed_ms);  // fewer than one per millisecond
}

TEST(Participant, UnknownProfileThrowsNamingIt) {
  Participant p(Options(TestDomain(13), "test-profile"));
  try {
    p.MakeWriter<CommandMsg>(TestTopic(kCommandTopic), "no_such_writer_profile");
    FAIL() << "no exception";
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("'no_such_writer_profile' not found"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("AMDTDC_QOS_FILE"), std::string::npos) << e.what();
  }
  try {
    p.MakeReader<CommandMsg>(TestTopic(kCommandTopic), "no_such_reader_profile");
    FAIL() << "no exception";
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("'no_such_reader_profile' not found"), std::string::npos)
        << e.what();
  }
}

TEST(Participant, OneTypePerTopic) {
  Participant p(Options(TestDomain(14), "test-types"));
  const std::string topic = TestTopic(kCommandTopic);
  auto writer = p.MakeWriter<CommandMsg>(topic, profile::kLoopWriter);
  auto reader = p.MakeReader<CommandMsg>(topic, profile::kLoopReader);  // same topic, reused
  EXPECT_THROW(p.MakeReader<MeasurementMsg>(topic, profile::kLoopReader), TransportError);
}

TEST(Participant, MissingQosFileThrowsNamingTheFile) {
  ParticipantOptions o = Options(TestDomain(15), "test-file");
  o.qos_file = "/nonexistent/amdtdc_qos.xml";
  try {
    Participant p(o);
    FAIL() << "no exception";
  } catch (const TransportError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/amdtdc_qos.xml' not found"),
              std::string::npos)
        << e.what();
  }
}

TEST(Participant, DomainOutOfRangeThrows) {
  EXPECT_THROW(Participant(Options(233, "test-domain")), TransportError);
  EXPECT_THROW(Participant(Options(-1, "test-domain")), TransportError);
}

TEST(Participant, DefaultQosFileIsTheDeployedOne) {
  const std::filesystem::path f = DefaultQosFile();
  EXPECT_EQ(f.filename(), "amdtdc_qos.xml");
  EXPECT_TRUE(std::filesystem::is_regular_file(f)) << f;
}

/// Names of Fast DDS shared-memory files (SHM transport, data-sharing) now in /dev/shm.
std::set<std::string> FastDdsShmFiles() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string n = e.path().filename().string();
    if (n.find("fastrtps") != std::string::npos ||
        n.find("fast_datasharing") != std::string::npos) {
      names.insert(n);
    }
  }
  return names;
}

TEST(Participant, UsesNoSharedMemoryFiles) {
  const std::set<std::string> before = FastDdsShmFiles();
  {
    const int domain = TestDomain(16);
    Participant pub(Options(domain, "test-pub"));
    Participant sub(Options(domain, "test-sub"));
    const std::string topic = TestTopic(kPlantOutputTopic);
    auto writer = pub.MakeWriter<PlantOutputMsg>(topic, profile::kLoopWriter);
    auto reader = sub.MakeReader<PlantOutputMsg>(topic, profile::kLoopReader);
    ASSERT_TRUE(Matched(*writer, *reader));
    ASSERT_TRUE(writer->Write(Case<PlantOutputMsg>::Sample()));
    PlantOutputMsg got;
    ASSERT_TRUE(TakeWithin(*reader, got));
    std::set<std::string> created;
    for (const std::string& n : FastDdsShmFiles()) {
      if (!before.count(n)) created.insert(n);
    }
    EXPECT_TRUE(created.empty()) << "first new file: " << *created.begin();
  }
}

}  // namespace
}  // namespace amdtdc::transport
