// The transport fault layer, configured with ConfigureFaults, between a writer and a reader of
// one process. The reliable (lockstep) profiles and one sample in flight at a time make every
// sample the layer lets through arrive, so what is missing is what the layer removed.
#include "amdtdc/transport/fault_layer.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "amdtdc/transport/participant.hpp"

namespace amdtdc::transport {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

/// A domain in 1..200 for this process (offset 50.. keeps clear of participant_test's).
int TestDomain(int offset) {
  return 1 +
         static_cast<int>(
             (static_cast<unsigned>(getpid()) * 13u + 50u + static_cast<unsigned>(offset)) % 200u);
}

/// A topic private to this process.
std::string TestTopic(const char* topic) {
  return std::string(topic) + "/fault-test-" + std::to_string(getpid());
}

ParticipantOptions Options(int domain, const std::string& name) {
  ParticipantOptions o;
  o.domain = domain;
  o.name = name;
  return o;
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

/// Configures the layer for one test and turns it off again at the end, however it ends.
class ScopedFaults {
 public:
  explicit ScopedFaults(const std::string& list) { ConfigureFaults(list); }
  ~ScopedFaults() { ConfigureFaults(""); }
  ScopedFaults(const ScopedFaults&) = delete;
  ScopedFaults& operator=(const ScopedFaults&) = delete;
};

/// A participant pair with one matched writer and reader of Msg on a private topic.
template <typename Msg>
struct Link {
  Participant pub;
  Participant sub;
  std::unique_ptr<Writer<Msg>> writer;
  std::unique_ptr<Reader<Msg>> reader;

  Link(int domain, const char* topic)
      : pub(Options(domain, "test-fault-pub")), sub(Options(domain, "test-fault-sub")) {
    writer = pub.MakeWriter<Msg>(TestTopic(topic), profile::kLoopWriterLockstep);
    reader = sub.MakeReader<Msg>(TestTopic(topic), profile::kLoopReaderLockstep);
  }
  bool Matched() const {
    const auto end = Clock::now() + 10s;
    while (writer->MatchedReaders() < 1 || reader->MatchedWriters() < 1) {
      if (Clock::now() > end) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }
};

/// Writes `msg`, then takes into `got` until it has arrived, the layer dropped it or the
/// reader rejected a sample: one sample in flight at a time.
template <typename Msg>
void Exchange(Link<Msg>& link, const Msg& msg, std::vector<Msg>& got) {
  const std::uint64_t dropped = FaultStats().dropped;
  const std::uint64_t rejected = link.reader->rejected();
  const std::size_t had = got.size();
  ASSERT_TRUE(link.writer->Write(msg)) << "k = " << msg.k;
  const auto end = Clock::now() + 5s;
  Msg m{};
  while (true) {
    while (link.reader->Take(m)) got.push_back(m);
    if (got.size() > had || FaultStats().dropped > dropped || link.reader->rejected() > rejected) {
      return;
    }
    ASSERT_LT(Clock::now(), end) << "k = " << msg.k << " neither arrived nor was dropped";
    link.reader->Wait(50ms);
  }
}

/// Takes whatever else arrives within `quiet`.
template <typename Msg>
void Drain(Reader<Msg>& reader, std::vector<Msg>& got, std::chrono::milliseconds quiet = 200ms) {
  const auto end = Clock::now() + quiet;
  Msg m{};
  while (Clock::now() < end) {
    while (reader.Take(m)) got.push_back(m);
    reader.Wait(20ms);
  }
}

/// Measurement k with values that tell the samples apart.
MeasurementMsg Measurement(std::uint64_t k) {
  const double x = static_cast<double>(k);
  return {k,
          static_cast<std::int64_t>(1000 + k),
          static_cast<std::int64_t>(2000 + k),
          x,
          2 * x,
          3 * x,
          4 * x,
          0};
}

CommandMsg Command(std::uint64_t k, std::uint8_t source = 0) {
  return {k, 1, 2, 3, 100.0 + static_cast<double>(k), 0, source};
}

void ExpectEqual(const MeasurementMsg& got, const MeasurementMsg& sent) {
  EXPECT_EQ(got.k, sent.k);
  EXPECT_EQ(got.t_plant_ns, sent.t_plant_ns);
  EXPECT_EQ(got.t_publish_ns, sent.t_publish_ns);
  EXPECT_EQ(got.disp_m, sent.disp_m) << "k = " << sent.k;
  EXPECT_EQ(got.vel_mps, sent.vel_mps) << "k = " << sent.k;
  EXPECT_EQ(got.accel_mps2, sent.accel_mps2) << "k = " << sent.k;
  EXPECT_EQ(got.applied_force_n, sent.applied_force_n) << "k = " << sent.k;
  EXPECT_EQ(got.quality, sent.quality);
}

void ExpectEqual(const CommandMsg& got, const CommandMsg& sent) {
  EXPECT_EQ(got.k, sent.k);
  EXPECT_EQ(got.t_plant_ns, sent.t_plant_ns);
  EXPECT_EQ(got.t_sensor_ns, sent.t_sensor_ns);
  EXPECT_EQ(got.t_publish_ns, sent.t_publish_ns);
  EXPECT_EQ(got.force_n, sent.force_n) << "k = " << sent.k;
  EXPECT_EQ(got.mode, sent.mode);
  EXPECT_EQ(got.source, sent.source);
}

template <typename Msg>
std::vector<std::uint64_t> Ks(const std::vector<Msg>& msgs) {
  std::vector<std::uint64_t> ks;
  for (const Msg& m : msgs) ks.push_back(m.k);
  return ks;
}

std::vector<std::uint64_t> Range(std::uint64_t from, std::uint64_t to) {
  std::vector<std::uint64_t> ks;
  for (std::uint64_t k = from; k < to; ++k) ks.push_back(k);
  return ks;
}

std::vector<std::uint64_t> Join(std::vector<std::uint64_t> a, const std::vector<std::uint64_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// ---------------------------------------------------------------------------------------------

TEST(FaultLayer, PassesEverythingUnchangedWithoutFaults) {
  // Off, and on with process faults only: the layer does nothing to either loop topic.
  for (const char* list : {"", "dt=0.001;controller:kill@0;plant:kill@0;supervisor:restart@0"}) {
    SCOPED_TRACE(list);
    const ScopedFaults faults(list);
    Link<MeasurementMsg> measurement(TestDomain(1), kMeasurementTopic);
    Link<CommandMsg> command(TestDomain(1), kCommandTopic);
    ASSERT_TRUE(measurement.Matched());
    ASSERT_TRUE(command.Matched());
    std::vector<MeasurementMsg> got_m;
    std::vector<CommandMsg> got_c;
    for (std::uint64_t k = 0; k < 20; ++k) {
      Exchange(measurement, Measurement(k), got_m);
      Exchange(command, Command(k), got_c);
    }
    Drain(*measurement.reader, got_m);
    Drain(*command.reader, got_c);
    ASSERT_EQ(got_m.size(), 20u);
    ASSERT_EQ(got_c.size(), 20u);
    for (std::uint64_t k = 0; k < 20; ++k) {
      ExpectEqual(got_m[k], Measurement(k));
      ExpectEqual(got_c[k], Command(k));
    }
    const FaultCounters stats = FaultStats();
    EXPECT_EQ(stats.dropped + stats.delayed + stats.corrupted + stats.altered, 0u);
    EXPECT_EQ(command.reader->rejected(), 0u);
  }
}

TEST(FaultLayer, LeavesOtherMessagesUntouched) {
  const ScopedFaults faults("dt=0.001;sensor:dropout@0+1;sensor:nan@0;command:drop=100%@0+1");
  Link<PlantOutputMsg> link(TestDomain(2), kPlantOutputTopic);
  ASSERT_TRUE(link.Matched());
  std::vector<PlantOutputMsg> got;
  for (std::uint64_t k = 0; k < 5; ++k) {
    Exchange(link, PlantOutputMsg{k, 7, 0.1, 0.2, 0.3, 0.4, 0.5, 0}, got);
  }
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got[0].accel_mps2, 0.3);
  EXPECT_EQ(FaultStats().dropped + FaultStats().altered, 0u);
}

TEST(FaultLayer, SensorDropoutRemovesExactlyTheWindow) {
  const ScopedFaults faults("dt=0.001;sensor:dropout@0.010+0.005");  // k = 10..14
  Link<MeasurementMsg> link(TestDomain(3), kMeasurementTopic);
  ASSERT_TRUE(link.Matched());
  std::vector<MeasurementMsg> got;
  for (std::uint64_t k = 0; k < 30; ++k) Exchange(link, Measurement(k), got);  // Write: true
  Drain(*link.reader, got);
  EXPECT_EQ(Ks(got), Join(Range(0, 10), Range(15, 30)));
  EXPECT_EQ(FaultStats().dropped, 5u);
  for (const MeasurementMsg& m : got) ExpectEqual(m, Measurement(m.k));
}

TEST(FaultLayer, SensorStuckRepeatsTheLastValuesSentBeforeTheWindow) {
  const ScopedFaults faults("dt=0.001;sensor:stuck@0.010+0.005");  // k = 10..14 hold k = 9
  Link<MeasurementMsg> link(TestDomain(4), kMeasurementTopic);
  ASSERT_TRUE(link.Matched());
  std::vector<MeasurementMsg> got;
  for (std::uint64_t k = 0; k < 30; ++k) Exchange(link, Measurement(k), got);
  Drain(*link.reader, got);
  ASSERT_EQ(Ks(got), Range(0, 30));
  for (const MeasurementMsg& m : got) {
    MeasurementMsg expected = Measurement(m.k);
    if (m.k >= 10 && m.k < 15) {
      const MeasurementMsg held = Measurement(9);
      expected.disp_m = held.disp_m;
      expected.vel_mps = held.vel_mps;
      expected.accel_mps2 = held.accel_mps2;
      expected.applied_force_n = held.applied_force_n;
    }
    ExpectEqual(m, expected);  // k and times always the sample's own
  }
  EXPECT_EQ(FaultStats().altered, 5u);
  EXPECT_EQ(FaultStats().dropped, 0u);
}

TEST(FaultLayer, SensorNanAndSpikeAlterExactlyOneSampleEach) {
  const ScopedFaults faults("dt=0.001;sensor:nan@0.010;sensor:spike=2.5@0.020");
  Link<MeasurementMsg> link(TestDomain(5), kMeasurementTopic);
  ASSERT_TRUE(link.Matched());
  std::vector<MeasurementMsg> got;
  for (std::uint64_t k = 0; k < 30; ++k) Exchange(link, Measurement(k), got);
  Drain(*link.reader, got);
  ASSERT_EQ(Ks(got), Range(0, 30));
  for (MeasurementMsg m : got) {
    MeasurementMsg expected = Measurement(m.k);
    if (m.k == 10) {
      EXPECT_TRUE(std::isnan(m.accel_mps2));
      m.accel_mps2 = expected.accel_mps2;  // NaN != NaN: checked here, the rest below
    }
    if (m.k == 20) expected.accel_mps2 += 2.5;
    ExpectEqual(m, expected);
  }
  EXPECT_EQ(FaultStats().altered, 2u);
}

TEST(FaultLayer, CommandDropDropsTheSameTenPercentEveryRun) {
  constexpr std::uint64_t kSamples = 2000;
  constexpr double kTolerance = 0.03;  // of the samples
  Link<CommandMsg> link(TestDomain(6), kCommandTopic);
  ASSERT_TRUE(link.Matched());
  std::vector<std::vector<std::uint64_t>> runs;
  for (int run = 0; run < 2; ++run) {
    const ScopedFaults faults("dt=0.001;command:drop=10%@0+10");  // k = 0..9999
    std::vector<CommandMsg> got;
    for (std::uint64_t k = 0; k < kSamples; ++k) Exchange(link, Command(k), got);
    Drain(*link.reader, got);
    std::vector<std::uint64_t> ks = Ks(got);
    ASSERT_TRUE(std::is_sorted(ks.begin(), ks.end()));
    ASSERT_EQ(std::set<std::uint64_t>(ks.begin(), ks.end()).size(), ks.size());  // no repeats
    const std::uint64_t dropped = kSamples - ks.size();
    EXPECT_EQ(FaultStats().dropped, dropped);
    EXPECT_NEAR(static_cast<double>(dropped) / kSamples, 0.10, kTolerance);
    for (const CommandMsg& c : got) ExpectEqual(c, Command(c.k));
    runs.push_back(ks);
  }
  EXPECT_EQ(runs[0], runs[1]);
}

TEST(FaultLayer, CommandDelayDeliversEverySampleNoEarlierThanTheDelay) {
  constexpr std::uint64_t kSamples = 100;
  constexpr std::int64_t kDelayNs = 5'000'000;
  const ScopedFaults faults("dt=0.001;command:delay=5ms@0+0.05");  // k = 0..49
  Link<CommandMsg> link(TestDomain(7), kCommandTopic);
  ASSERT_TRUE(link.Matched());
  std::vector<std::int64_t> write_ns;
  std::thread controller([&] {
    for (std::uint64_t k = 0; k < kSamples; ++k) {
      CommandMsg c = Command(k);
      c.t_publish_ns = NowNs();
      link.writer->Write(c);
      write_ns.push_back(NowNs() - c.t_publish_ns);
      std::this_thread::sleep_for(1ms);
    }
  });
  std::vector<CommandMsg> got;
  std::vector<std::int64_t> latency_ns;
  const auto end = Clock::now() + 10s;
  CommandMsg c;
  while (got.size() < kSamples && Clock::now() < end) {
    while (link.reader->Take(c)) {
      latency_ns.push_back(NowNs() - c.t_publish_ns);
      got.push_back(c);
    }
    link.reader->Wait(20ms);
  }
  controller.join();
  std::vector<std::uint64_t> ks = Ks(got);
  std::sort(ks.begin(), ks.end());  // samples after the window may overtake delayed ones
  ASSERT_EQ(ks, Range(0, kSamples));
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (got[i].k < 50) {
      EXPECT_GE(latency_ns[i], kDelayNs) << "k = " << got[i].k;
    }
  }
  // The delayed ones arrive in order.
  std::vector<std::uint64_t> delayed;
  for (const CommandMsg& m : got) {
    if (m.k < 50) delayed.push_back(m.k);
  }
  EXPECT_EQ(delayed, Range(0, 50));
  EXPECT_EQ(FaultStats().delayed, 50u);
  // Write() hands the sample over and returns: well under the delay.
  std::sort(write_ns.begin(), write_ns.end());
  EXPECT_LT(write_ns[write_ns.size() / 2], kDelayNs / 5);
}

TEST(FaultLayer, DestroyingAWriterDiscardsItsDelayedSamples) {
  const ScopedFaults faults("dt=0.001;command:delay=300ms@0+1");
  Link<CommandMsg> link(TestDomain(8), kCommandTopic);
  ASSERT_TRUE(link.Matched());
  for (std::uint64_t k = 0; k < 20; ++k) ASSERT_TRUE(link.writer->Write(Command(k)));
  EXPECT_EQ(FaultStats().delayed, 20u);
  link.writer.reset();  // 20 samples pending on its delay thread
  std::vector<CommandMsg> got;
  Drain(*link.reader, got, 600ms);
  EXPECT_TRUE(got.empty());
}

TEST(FaultLayer, CommandCorruptIsRejectedByTheReader) {
  const ScopedFaults faults("dt=0.001;command:corrupt@0.010+0.005;command:corrupt@0.030");
  Link<CommandMsg> link(TestDomain(9), kCommandTopic);
  ASSERT_TRUE(link.Matched());
  std::vector<CommandMsg> got;
  for (std::uint64_t k = 0; k < 40; ++k) Exchange(link, Command(k), got);
  Drain(*link.reader, got);
  EXPECT_EQ(Ks(got), Join(Join(Range(0, 10), Range(15, 30)), Range(31, 40)));
  for (const CommandMsg& c : got) ExpectEqual(c, Command(c.k));
  EXPECT_EQ(FaultStats().corrupted, 6u);
  EXPECT_EQ(link.reader->rejected(), FaultStats().corrupted);
}

TEST(FaultLayer, ConfigureFaultsRejectsAMalformedListAndKeepsTheOldOne) {
  const ScopedFaults faults("dt=0.001;command:drop=100%@0+1");
  auto message_of = [](const std::string& list) -> std::string {
    try {
      ConfigureFaults(list);
    } catch (const TransportError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  EXPECT_EQ(message_of("sensor:nan@5"),
            "ConfigureFaults='sensor:nan@5': must start with dt=<seconds> (the control period), "
            "e.g. dt=0.001;sensor:nan@5");
  EXPECT_EQ(message_of("dt=0;sensor:nan@5"),
            "ConfigureFaults='dt=0;sensor:nan@5': dt '0' must be a number of seconds > 0, e.g. "
            "dt=0.001");
  EXPECT_EQ(message_of("dt=1ms"),
            "ConfigureFaults='dt=1ms': dt '1ms' must be a number of seconds > 0, e.g. dt=0.001");
  EXPECT_EQ(message_of("dt=0.001;command:drop=10@5+2"),
            "ConfigureFaults='dt=0.001;command:drop=10@5+2': --fault 'command:drop=10@5+2': the "
            "drop value needs a % sign, e.g. command:drop=10%@5+2");
  Participant p(Options(TestDomain(10), "test-fault-config"));
  auto writer = p.MakeWriter<CommandMsg>(TestTopic(kCommandTopic), profile::kLoopWriter);
  EXPECT_TRUE(writer->Write(Command(0)));
  EXPECT_EQ(FaultStats().dropped, 1u);  // the drop-everything list is still in force
}

// The environment is read once per process: these run their statement in a fresh process.

TEST(FaultLayerDeathTest, AMalformedEnvironmentMakesTheFirstWriteThrow) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        setenv("AMDTDC_FAULTS", "dt=0.001;command:drop=10@5+2", 1);
        Participant p(Options(TestDomain(11), "test-fault-env"));
        auto writer =
            p.MakeWriter<HeartbeatMsg>(TestTopic(kHeartbeatTopic), profile::kStatusWriter);
        HeartbeatMsg h;
        h.service = "sensor";
        try {
          writer->Write(h);
        } catch (const TransportError& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::_Exit(1);
        }
        std::_Exit(0);
      },
      ::testing::ExitedWithCode(1),
      "AMDTDC_FAULTS='dt=0.001;command:drop=10@5.2': --fault 'command:drop=10@5.2': the drop "
      "value needs a % sign");
}

TEST(FaultLayerDeathTest, TheEnvironmentConfiguresTheLayer) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        setenv("AMDTDC_FAULTS", "dt=0.001;command:drop=100%@0+1;sensor:nan@5", 1);
        Participant p(Options(TestDomain(12), "test-fault-env"));
        auto writer = p.MakeWriter<CommandMsg>(TestTopic(kCommandTopic), profile::kLoopWriter);
        const bool written = writer->Write(Command(0)) && writer->Write(Command(1000));
        std::_Exit(written && FaultStats().dropped == 1 ? 0 : 2);
      },
      ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace amdtdc::transport
