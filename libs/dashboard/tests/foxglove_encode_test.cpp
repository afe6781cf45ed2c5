// Server → client messages of foxglove.websocket.v1, read back as JSON (and bytes) by the test.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amdtdc/dashboard/foxglove.hpp"

namespace amdtdc::dashboard {
namespace {

using Json = nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Json Parse(const std::string& text) {
  Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  EXPECT_FALSE(j.is_discarded()) << "not JSON: " << text;
  return j;
}

TEST(FoxgloveEncode, ServerInfoCarriesEveryField) {
  ServerInfo info;
  info.name = "amdtdc-dashboard 0.1.0";
  info.capabilities = {"time"};
  info.supported_encodings = {"json"};
  info.metadata = {{"domain", "7"}, {"host", "ctl-1"}};
  info.session_id = "1714000000000";
  const Json j = Parse(EncodeServerInfo(info));
  EXPECT_EQ(j, Json::parse(R"({"op": "serverInfo", "name": "amdtdc-dashboard 0.1.0",
      "capabilities": ["time"], "supportedEncodings": ["json"],
      "metadata": {"domain": "7", "host": "ctl-1"}, "sessionId": "1714000000000"})"));
}

TEST(FoxgloveEncode, ServerInfoOmitsEmptyOptionalFields) {
  ServerInfo info;
  info.name = "d";
  const Json j = Parse(EncodeServerInfo(info));
  EXPECT_EQ(j, Json::parse(R"({"op": "serverInfo", "name": "d", "capabilities": []})"));
}

TEST(FoxgloveEncode, AdvertiseListsChannelsWithTheirJsonSchemas) {
  const std::vector<std::string> fields = {"accel_mps2", "force_n"};
  const std::vector<Channel> channels = {
      {3, "amdtdc/plant_output", "json", "amdtdc::PlantOutput",
       WindowJsonSchema(fields, "amdtdc/plant_output"), "jsonschema"},
      {4, "amdtdc/status", "json", "amdtdc::Status", R"({"type": "object"})", ""}};
  const Json j = Parse(EncodeAdvertise(channels));
  EXPECT_EQ(j["op"], "advertise");
  ASSERT_EQ(j["channels"].size(), 2u);
  const Json& c = j["channels"][0];
  EXPECT_EQ(c["id"], 3);
  EXPECT_EQ(c["topic"], "amdtdc/plant_output");
  EXPECT_EQ(c["encoding"], "json");
  EXPECT_EQ(c["schemaName"], "amdtdc::PlantOutput");
  EXPECT_EQ(c["schemaEncoding"], "jsonschema");
  ASSERT_TRUE(c["schema"].is_string());  // a schema is a string holding JSON, not an object
  EXPECT_EQ(Parse(c["schema"].get<std::string>())["title"], "amdtdc/plant_output");
  EXPECT_FALSE(j["channels"][1].contains("schemaEncoding"));  // empty: left out
  EXPECT_EQ(Parse(EncodeAdvertise({})), Json::parse(R"({"op": "advertise", "channels": []})"));
}

TEST(FoxgloveEncode, UnadvertiseListsChannelIds) {
  const std::vector<ChannelId> ids = {1, 4294967295u};
  EXPECT_EQ(Parse(EncodeUnadvertise(ids)),
            Json::parse(R"({"op": "unadvertise", "channelIds": [1, 4294967295]})"));
}

TEST(FoxgloveEncode, StatusHasLevelMessageAndOptionalId) {
  EXPECT_EQ(Parse(EncodeStatus({StatusLevel::kInfo, "connected", ""})),
            Json::parse(R"({"op": "status", "level": 0, "message": "connected"})"));
  EXPECT_EQ(Parse(EncodeStatus({StatusLevel::kWarning, "dropped 12 frames", "send-queue"})),
            Json::parse(R"({"op": "status", "level": 1, "message": "dropped 12 frames",
                "id": "send-queue"})"));
  EXPECT_EQ(Parse(EncodeStatus({StatusLevel::kError, "bad", ""}))["level"], 2);
}

TEST(FoxgloveEncode, InvalidUtf8IsReplacedSoTheOutputIsAlwaysJson) {
  const Json j = Parse(EncodeStatus({StatusLevel::kError, "bad \xff\xfe bytes \"quoted\"\n", ""}));
  EXPECT_EQ(j["message"], "bad \xEF\xBF\xBD\xEF\xBF\xBD bytes \"quoted\"\n");
}

TEST(FoxgloveEncode, MessageDataFrameLayoutIsExact) {
  const std::string frame = EncodeMessageData(0x04030201u, 0x0807060504030201ull, "{\"a\":1}");
  const std::vector<unsigned char> expected = {0x01, 0x01, 0x02, 0x03, 0x04, 0x01, 0x02,
                                               0x03, 0x04, 0x05, 0x06, 0x07, 0x08, '{',
                                               '"',  'a',  '"',  ':',  '1',  '}'};
  ASSERT_EQ(frame.size(), kMessageDataHeaderBytes + 7);
  EXPECT_EQ(std::vector<unsigned char>(frame.begin(), frame.end()), expected);
}

TEST(FoxgloveEncode, MessageDataWithEmptyPayloadAndExtremeValues) {
  const std::string frame = EncodeMessageData(0xFFFFFFFFu, 0xFFFFFFFFFFFFFFFFull, "");
  ASSERT_EQ(frame.size(), kMessageDataHeaderBytes);
  EXPECT_EQ(static_cast<unsigned char>(frame[0]), kMessageDataOpcode);
  for (std::size_t i = 1; i < frame.size(); ++i) {
    EXPECT_EQ(static_cast<unsigned char>(frame[i]), 0xFF) << i;
  }
}

TEST(FoxgloveEncode, WindowPayloadHasMinMaxLastPerFieldAndTheWindowTimes) {
  Window w;
  w.t_first_ns = 14'000'000'000;
  w.t_last_ns = 14'019'000'000;
  w.count = 20;
  w.fields = {{-0.25, 1.5, 0.125, 0}, {kNaN, kNaN, kNaN, 20}};
  const std::vector<std::string> names = {"accel_mps2", "force_n"};
  const std::string text = EncodeWindowPayload(names, w);
  EXPECT_EQ(Parse(text), Json::parse(R"({"t_first_ns": 14000000000, "t_last_ns": 14019000000,
      "count": 20, "accel_mps2": {"min": -0.25, "max": 1.5, "last": 0.125, "nan_count": 0},
      "force_n": {"min": null, "max": null, "last": null, "nan_count": 20}})"));
  // The window's own keys come first, then the fields in their order (easy to read on the wire).
  EXPECT_LT(text.find("\"count\""), text.find("\"accel_mps2\""));
  EXPECT_LT(text.find("\"accel_mps2\""), text.find("\"force_n\""));
}

TEST(FoxgloveEncode, WindowPayloadRoundTripsDoublesExactly) {
  Window w;
  w.count = 1;
  w.fields = {{0.1, 1.0 / 3.0, -2.2250738585072014e-308, 0}};
  const std::vector<std::string> names = {"x"};
  const Json j = Parse(EncodeWindowPayload(names, w));
  EXPECT_EQ(j["x"]["min"].get<double>(), 0.1);
  EXPECT_EQ(j["x"]["max"].get<double>(), 1.0 / 3.0);
  EXPECT_EQ(j["x"]["last"].get<double>(), -2.2250738585072014e-308);
}

TEST(FoxgloveEncode, WindowJsonSchemaDescribesThePayload) {
  const std::vector<std::string> names = {"accel_mps2", "force_n"};
  const Json s = Parse(WindowJsonSchema(names, "amdtdc/plant_output"));
  EXPECT_EQ(s["type"], "object");
  EXPECT_EQ(s["title"], "amdtdc/plant_output");
  EXPECT_EQ(s["required"], Json::parse(R"(["t_first_ns", "t_last_ns", "count", "accel_mps2",
      "force_n"])"));
  EXPECT_EQ(s["properties"]["t_first_ns"]["type"], "integer");
  EXPECT_EQ(s["properties"]["count"]["type"], "integer");
  for (const std::string& name : names) {
    const Json& f = s["properties"][name];
    EXPECT_EQ(f["type"], "object");
    EXPECT_EQ(f["required"], Json::parse(R"(["min", "max", "last", "nan_count"])"));
    for (const char* key : {"min", "max", "last"})
      EXPECT_EQ(f["properties"][key]["type"], "number");
    EXPECT_EQ(f["properties"]["nan_count"]["type"], "integer");
  }
  // Every key of a payload is described by the schema, and every required key is present.
  Window w;
  w.fields.resize(2);
  const Json payload = Parse(EncodeWindowPayload(names, w));
  for (const auto& [key, value] : payload.items())
    EXPECT_TRUE(s["properties"].contains(key)) << key;
  for (const Json& key : s["required"])
    EXPECT_TRUE(payload.contains(key.get<std::string>())) << key;
}

TEST(FoxgloveEncode, SubprotocolName) { EXPECT_EQ(kFoxgloveSubprotocol, "foxglove.websocket.v1"); }

}  // namespace
}  // namespace amdtdc::dashboard
