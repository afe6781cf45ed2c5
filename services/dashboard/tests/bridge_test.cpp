#include "bridge.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace amdtdc::dashboard_service {
namespace {

using nlohmann::json;

struct Sent {
  dashboard::ChannelId channel;
  dashboard::FrameClass kind;
  std::uint64_t key;
  std::uint64_t stamp_ns;
  json payload;
};

class RecordingSink : public Sink {
 public:
  void Publish(dashboard::ChannelId channel, dashboard::FrameClass kind, std::uint64_t key,
               std::uint64_t stamp_ns, const std::string& payload) override {
    sent.push_back({channel, kind, key, stamp_ns, json::parse(payload)});
  }
  bool Subscribed(dashboard::ChannelId channel) const override {
    return subscribed.count(channel) > 0;
  }
  std::set<dashboard::ChannelId> subscribed{kPlantOutput, kMeasurement, kCommand,
                                            kStatus,      kHeartbeat,   kEvent};
  std::vector<Sent> sent;
};

constexpr std::int64_t kMs = 1'000'000;

transport::PlantOutputMsg Output(std::uint64_t k, double accel) {
  transport::PlantOutputMsg m;
  m.k = k;
  m.t_s = static_cast<double>(k) * 1e-3;
  m.accel_mps2 = accel;
  m.twin_accel_mps2 = 2 * accel;
  m.applied_force_n = -100.0 * accel;
  m.actuator_mode = 1;
  return m;
}

TEST(Channels, AreTheSixTopicsWithJsonSchemas) {
  const auto channels = Channels();
  std::set<std::string> topics;
  std::set<dashboard::ChannelId> ids;
  for (const auto& c : channels) {
    topics.insert(c.topic);
    ids.insert(c.id);
    EXPECT_EQ(c.encoding, "json");
    EXPECT_EQ(c.schema_encoding, "jsonschema");
    const json schema = json::parse(c.schema);
    EXPECT_EQ(schema.at("type"), "object") << c.topic;
  }
  EXPECT_EQ(topics, (std::set<std::string>{"amdtdc/plant_output", "amdtdc/measurement",
                                           "amdtdc/command", "amdtdc/status", "amdtdc/heartbeat",
                                           "amdtdc/event"}));
  EXPECT_EQ(ids.size(), channels.size());
  // The plant output's schema names the twin: the page plots it beside the controlled line.
  const json plant = json::parse(channels.front().schema);
  EXPECT_TRUE(plant.at("properties").contains("twin_accel_mps2"));
}

TEST(Bridge, DecimatesTheLoopTo50PerSecondAndKeepsAOneSampleSpike) {
  RecordingSink sink;
  Bridge bridge(sink);
  // 1 s at 1 kHz, one spike at k = 437.
  for (std::uint64_t k = 0; k < 1000; ++k) {
    const double accel = k == 437 ? 9.5 : 0.01 * std::sin(static_cast<double>(k) * 0.05);
    const std::int64_t t = static_cast<std::int64_t>(k) * kMs;
    bridge.OnPlantOutput(Output(k, accel), {t, 1'700'000'000'000'000'000 + t});
  }
  bridge.Poll({1000 * kMs, 1'700'000'000'000'000'000 + 1000 * kMs});
  ASSERT_GE(sink.sent.size(), 45u);
  EXPECT_LE(sink.sent.size(), 50u);
  double peak = 0.0;
  std::uint64_t samples = 0;
  for (const Sent& s : sink.sent) {
    EXPECT_EQ(s.channel, kPlantOutput);
    EXPECT_EQ(s.kind, dashboard::FrameClass::kStream);
    const json& a = s.payload.at("accel_mps2");
    EXPECT_LE(a.at("min").get<double>(), a.at("last").get<double>());
    EXPECT_LE(a.at("last").get<double>(), a.at("max").get<double>());
    EXPECT_DOUBLE_EQ(s.payload.at("twin_accel_mps2").at("last").get<double>(),
                     2 * a.at("last").get<double>());
    // Stamped at the window's last sample, on the wall clock.
    EXPECT_EQ(s.stamp_ns,
              1'700'000'000'000'000'000ull + s.payload.at("t_last_ns").get<std::uint64_t>());
    EXPECT_DOUBLE_EQ(s.payload.at("t_s").at("last").get<double>(),
                     s.payload.at("k").at("last").get<double>() * 1e-3);
    peak = std::max(peak, a.at("max").get<double>());
    samples += s.payload.at("count").get<std::uint64_t>();
  }
  EXPECT_EQ(peak, 9.5);
  EXPECT_EQ(samples, 1000u);
  EXPECT_EQ(bridge.windows_sent(kPlantOutput), sink.sent.size());
}

TEST(Bridge, CountsThePlantSamplesItNeverGot) {
  RecordingSink sink;
  Bridge bridge(sink);
  for (std::uint64_t k : {0, 1, 2, 5, 6, 10, 3, 4}) {  // two gaps, then a new run from k = 3
    bridge.OnPlantOutput(Output(k, 0.0), {static_cast<std::int64_t>(k) * kMs, 0});
  }
  EXPECT_EQ(bridge.plant_samples_missed(), 2u + 3u);
}

TEST(Bridge, EncodesNothingForAChannelNobodyWatches) {
  RecordingSink sink;
  sink.subscribed = {kStatus};
  Bridge bridge(sink);
  for (std::uint64_t k = 0; k < 200; ++k) {
    bridge.OnPlantOutput(Output(k, 0.1), {static_cast<std::int64_t>(k) * kMs, 0});
  }
  EXPECT_TRUE(sink.sent.empty());
  EXPECT_GT(bridge.windows_sent(kPlantOutput), 0u);  // still decimated: ages and counts hold
  EXPECT_NEAR(bridge.Ages(250 * kMs).at("amdtdc/plant_output"), 0.051, 1e-9);
}

TEST(Bridge, StatusGoesOutWholeAsStateWithModeNames) {
  RecordingSink sink;
  Bridge bridge(sink);
  transport::StatusMsg st;
  st.mode = 3;
  st.k = 1234;
  st.t_s = 1.234;
  st.mode_reason = "operator_safe: dashboard: alice: safe";
  st.alarms = {"command_gap"};
  transport::ServiceHealthMsg h;
  h.service = "plant";
  h.pid = 42;
  h.state = transport::ServiceState::kRunning;
  h.alive = true;
  h.heartbeat_age_s = 0.05;
  st.services.push_back(h);
  bridge.OnStatus(st, {5 * kMs, 9});
  ASSERT_EQ(sink.sent.size(), 1u);
  const Sent& s = sink.sent[0];
  EXPECT_EQ(s.channel, kStatus);
  EXPECT_EQ(s.kind, dashboard::FrameClass::kState);
  EXPECT_EQ(s.payload.at("mode"), "SAFE");
  EXPECT_EQ(s.payload.at("k"), 1234);
  EXPECT_EQ(s.payload.at("mode_reason"), st.mode_reason);
  EXPECT_EQ(s.payload.at("alarms"), json::array({"command_gap"}));
  EXPECT_EQ(s.payload.at("services").at(0).at("state"), "running");
  EXPECT_EQ(s.payload.at("services").at(0).at("alive"), true);
  ASSERT_TRUE(bridge.LastStatus().has_value());
  EXPECT_EQ(bridge.LastStatus()->second, 5 * kMs);
}

TEST(Bridge, HeartbeatsAreStateKeyedByServiceSoASlowClientKeepsEachNewest) {
  RecordingSink sink;
  Bridge bridge(sink);
  transport::HeartbeatMsg a, b;
  a.service = "plant";
  a.host = "roof";
  a.pid = 7;
  b.service = "sensor";
  bridge.OnHeartbeat(a, {0, 0});
  bridge.OnHeartbeat(b, {0, 0});
  bridge.OnHeartbeat(a, {0, 0});
  ASSERT_EQ(sink.sent.size(), 3u);
  EXPECT_EQ(sink.sent[0].kind, dashboard::FrameClass::kState);
  EXPECT_EQ(sink.sent[0].key, sink.sent[2].key);
  EXPECT_NE(sink.sent[0].key, sink.sent[1].key);
  EXPECT_EQ(sink.sent[0].payload.at("host"), "roof");
  EXPECT_EQ(sink.sent[0].payload.at("state"), "starting");
  EXPECT_EQ(sink.sent[0].payload.at("age_s"), 0.0);
}

TEST(Bridge, EventsNameTheirKindAndModesAndSurviveBadText) {
  RecordingSink sink;
  Bridge bridge(sink);
  transport::EventMsg e;
  e.source = "supervisor";
  e.kind = transport::EventKind::kTransition;
  e.from_mode = 1;
  e.to_mode = 2;
  e.code = "command_missing";
  e.detail = std::string("bad \xff byte");
  e.value = std::numeric_limits<double>::quiet_NaN();
  bridge.OnEvent(e, {0, 0});
  ASSERT_EQ(sink.sent.size(), 1u);
  const json& p = sink.sent[0].payload;
  EXPECT_EQ(p.at("kind"), "transition");
  EXPECT_EQ(p.at("from_mode"), "ACTIVE");
  EXPECT_EQ(p.at("to_mode"), "DEGRADED");
  EXPECT_TRUE(p.at("value").is_null());
  EXPECT_EQ(sink.sent[0].kind, dashboard::FrameClass::kStream);

  e.kind = transport::EventKind::kAlarm;
  bridge.OnEvent(e, {0, 0});
  EXPECT_TRUE(sink.sent[1].payload.at("from_mode").is_null());
  EXPECT_EQ(sink.sent[1].payload.at("kind"), "alarm");
}

}  // namespace
}  // namespace amdtdc::dashboard_service
