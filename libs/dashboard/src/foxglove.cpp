#include "amdtdc/dashboard/foxglove.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

namespace amdtdc::dashboard {
namespace {

using Json = nlohmann::ordered_json;

// Replacing bad UTF-8 instead of throwing keeps every encoder total: a hostile or corrupt string
// (a DDS event text, an echoed client token) can never take the connection down.
std::string Dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

void PutLittleEndian(std::string& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
}

}  // namespace

std::string EncodeServerInfo(const ServerInfo& info) {
  Json j = {{"op", "serverInfo"}, {"name", info.name}, {"capabilities", info.capabilities}};
  if (!info.supported_encodings.empty()) j["supportedEncodings"] = info.supported_encodings;
  if (!info.metadata.empty()) j["metadata"] = info.metadata;
  if (!info.session_id.empty()) j["sessionId"] = info.session_id;
  return Dump(j);
}

std::string EncodeAdvertise(std::span<const Channel> channels) {
  Json list = Json::array();
  for (const Channel& c : channels) {
    Json entry = {{"id", c.id},
                  {"topic", c.topic},
                  {"encoding", c.encoding},
                  {"schemaName", c.schema_name},
                  {"schema", c.schema}};
    if (!c.schema_encoding.empty()) entry["schemaEncoding"] = c.schema_encoding;
    list.push_back(std::move(entry));
  }
  return Dump({{"op", "advertise"}, {"channels", std::move(list)}});
}

std::string EncodeUnadvertise(std::span<const ChannelId> channel_ids) {
  Json ids = Json::array();
  for (ChannelId id : channel_ids) ids.push_back(id);
  return Dump({{"op", "unadvertise"}, {"channelIds", std::move(ids)}});
}

std::string EncodeStatus(const Status& status) {
  Json j = {
      {"op", "status"}, {"level", static_cast<int>(status.level)}, {"message", status.message}};
  if (!status.id.empty()) j["id"] = status.id;
  return Dump(j);
}

std::string EncodeMessageData(SubscriptionId subscription_id, std::uint64_t receive_time_ns,
                              std::string_view payload) {
  std::string out;
  out.reserve(kMessageDataHeaderBytes + payload.size());
  out.push_back(static_cast<char>(kMessageDataOpcode));
  PutLittleEndian(out, subscription_id, 4);
  PutLittleEndian(out, receive_time_ns, 8);
  out.append(payload);
  return out;
}

std::string EncodeWindowPayload(std::span<const std::string> field_names, const Window& window) {
  Json j = {
      {"t_first_ns", window.t_first_ns}, {"t_last_ns", window.t_last_ns}, {"count", window.count}};
  const std::size_t n = std::min(field_names.size(), window.fields.size());
  for (std::size_t i = 0; i < n; ++i) {
    const FieldStats& f = window.fields[i];
    j[field_names[i]] = {{"min", Number(f.min)},
                         {"max", Number(f.max)},
                         {"last", Number(f.last)},
                         {"nan_count", f.nan_count}};
  }
  return Dump(j);
}

std::string WindowJsonSchema(std::span<const std::string> field_names, std::string_view title) {
  auto integer = [](const char* description) {
    return Json{{"type", "integer"}, {"description", description}};
  };
  auto number = [](const char* description) {
    return Json{{"type", "number"}, {"description", description}};
  };
  Json properties = {{"t_first_ns", integer("timestamp of the window's first sample, ns")},
                     {"t_last_ns", integer("timestamp of the window's last sample, ns")},
                     {"count", integer("samples in the window")}};
  Json required = {"t_first_ns", "t_last_ns", "count"};
  const Json field_schema = {
      {"type", "object"},
      {"properties",
       {{"min", number("smallest finite value in the window; null if none was finite")},
        {"max", number("largest finite value in the window; null if none was finite")},
        {"last", number("value of the window's last sample; null if not finite")},
        {"nan_count", integer("samples whose value was not finite (NaN or Inf)")}}},
      {"required", {"min", "max", "last", "nan_count"}}};
  for (const std::string& name : field_names) {
    properties[name] = field_schema;
    required.push_back(name);
  }
  return Dump({{"$schema", "https://json-schema.org/draft/2020-12/schema"},
               {"title", std::string(title)},
               {"description",
                "One decimated window of a fast topic: per field the min, max and last value of "
                "every sample from t_first_ns to t_last_ns"},
               {"type", "object"},
               {"properties", std::move(properties)},
               {"required", std::move(required)}});
}

}  // namespace amdtdc::dashboard
