// ParseClientMessage (foxglove.hpp): the strict reading of client text messages.
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "amdtdc/dashboard/foxglove.hpp"

namespace amdtdc::dashboard {
namespace {

using Json = nlohmann::json;

constexpr std::size_t kMaxValuePreview = 40;
constexpr std::size_t kMaxParserDetail = 160;
constexpr std::size_t kMaxListedChannels = 20;
constexpr const char* kIdRange = "an integer in [0, 4294967295]";

ParseResult Fail(std::string message) { return {std::nullopt, std::move(message)}; }

// Cuts at a UTF-8 character boundary so that a shortened echo stays readable.
std::string Truncate(std::string s, std::size_t max_bytes) {
  if (s.size() <= max_bytes) return s;
  std::size_t cut = max_bytes;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0u) == 0x80u) --cut;
  s.resize(cut);
  return s + "...";
}

// json::dump() recurses once per nesting level: a 32k-deep array from a client would overflow
// the stack. The echo needs only its first few characters, so it stops early and goes no deeper
// than kMaxPreviewDepth.
void PreviewInto(const Json& v, std::string& out, int depth) {
  constexpr int kMaxPreviewDepth = 4;
  if (!v.is_structured()) {
    out += v.dump(-1, ' ', false, Json::error_handler_t::replace);
    return;
  }
  out += v.is_array() ? '[' : '{';
  if (depth >= kMaxPreviewDepth && !v.empty()) out += "...";
  bool first = true;
  for (auto it = v.begin(); depth < kMaxPreviewDepth && it != v.end(); ++it) {
    if (out.size() > kMaxValuePreview) {
      out += ",...";
      break;
    }
    if (!first) out += ',';
    first = false;
    if (v.is_object())
      out += Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace) + ':';
    PreviewInto(it.value(), out, depth + 1);
  }
  out += v.is_array() ? ']' : '}';
}

std::string Preview(const Json& v) {
  std::string out;
  PreviewInto(v, out, 0);
  return Truncate(std::move(out), kMaxValuePreview);
}

std::optional<std::uint32_t> AsId(const Json& v) {
  constexpr std::uint64_t kMax = std::numeric_limits<std::uint32_t>::max();
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u <= kMax) return static_cast<std::uint32_t>(u);
  } else if (v.is_number_integer()) {
    const auto s = v.get<std::int64_t>();  // "-0" arrives here as a signed zero
    if (s == 0) return 0;
  }
  return std::nullopt;
}

std::string Advertised(const std::set<ChannelId>& advertised) {
  if (advertised.empty()) return "no channel is advertised";
  std::string out = "advertised: ";
  std::size_t n = 0;
  for (ChannelId id : advertised) {
    if (n == kMaxListedChannels) return out + ", ...";
    out += (n++ ? ", " : "") + std::to_string(id);
  }
  return out;
}

/// The JSON text as a value, or why it is not one (malformed, a key repeated in an object).
struct Parsed {
  Json value;
  std::string error;
};

Parsed ParseJson(std::string_view text) {
  // nlohmann keeps the last of repeated keys silently; a strict reader must see them.
  std::vector<std::set<std::string>> open_objects;
  std::string repeated;
  const Json::parser_callback_t track_keys = [&](int, Json::parse_event_t event, Json& parsed) {
    switch (event) {
      case Json::parse_event_t::object_start:
        open_objects.emplace_back();
        break;
      case Json::parse_event_t::object_end:
        if (!open_objects.empty()) open_objects.pop_back();
        break;
      case Json::parse_event_t::key:
        if (!open_objects.empty() && parsed.is_string() &&
            !open_objects.back().insert(parsed.get<std::string>()).second && repeated.empty()) {
          repeated = parsed.get<std::string>();
        }
        break;
      default:
        break;
    }
    return true;
  };
  Parsed out;
  try {
    out.value = Json::parse(text.begin(), text.end(), track_keys);
  } catch (const Json::parse_error& e) {
    // what() is "[json.exception.parse_error.101] parse error at line 1, column 7: <detail>".
    const std::string what = e.what();
    const std::size_t column = what.find("column");
    const std::size_t colon = what.find(": ", column == std::string::npos ? 0 : column);
    const std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
    out.error = "malformed JSON at byte " + std::to_string(e.byte) + ": " +
                Truncate(detail, kMaxParserDetail);
    return out;
  } catch (const Json::exception& e) {
    // e.g. "[json.exception.out_of_range.406] number overflow parsing '1e400'"
    const std::string what = e.what();
    const std::size_t tag_end = what.rfind("] ", what.find(' '));
    const std::string detail = tag_end == std::string::npos ? what : what.substr(tag_end + 2);
    out.error = "malformed JSON: " + Truncate(detail, kMaxParserDetail);
    return out;
  }
  if (!repeated.empty()) {
    out.error = "key \"" + Truncate(repeated, kMaxValuePreview) +
                "\" appears twice in one object; each key may appear once";
  }
  return out;
}

ParseResult ParseSubscribe(const Json& msg, const std::set<ChannelId>& advertised,
                           const std::map<SubscriptionId, ChannelId>& active) {
  constexpr const char* kShape =
      "expected \"subscriptions\": [{\"id\": <new subscription id>, \"channelId\": <advertised "
      "channel id>}, ...]";
  const auto list = msg.find("subscriptions");
  if (list == msg.end())
    return Fail(std::string("subscribe: missing \"subscriptions\"; ") + kShape);
  if (!list->is_array()) {
    return Fail("subscribe: \"subscriptions\" is " + std::string(list->type_name()) + " " +
                Preview(*list) + "; " + kShape);
  }
  if (list->empty()) return Fail(std::string("subscribe: \"subscriptions\" is empty; ") + kShape);

  std::map<ChannelId, SubscriptionId> channels_taken;  // this client's, then this message's
  for (const auto& [sub, channel] : active) channels_taken.emplace(channel, sub);
  std::set<SubscriptionId> ids_in_message;
  SubscribeRequest request;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const Json& entry = (*list)[i];
    const std::string where = "subscribe: subscriptions[" + std::to_string(i) + "]";
    if (!entry.is_object()) {
      return Fail(where + " is " + std::string(entry.type_name()) + " " + Preview(entry) +
                  "; expected {\"id\": <new subscription id>, \"channelId\": <channel id>}");
    }
    Subscription s;
    for (const auto& [key, target] :
         {std::pair{"id", &s.id}, std::pair{"channelId", &s.channel_id}}) {
      const auto field = entry.find(key);
      if (field == entry.end())
        return Fail(where + " has no \"" + key + "\"; expected " + kIdRange);
      const std::optional<std::uint32_t> value = AsId(*field);
      if (!value) return Fail(where + "." + key + " = " + Preview(*field) + " must be " + kIdRange);
      *target = *value;
    }
    if (!advertised.contains(s.channel_id)) {
      return Fail(where + ".channelId = " + std::to_string(s.channel_id) +
                  " is not an advertised channel (" + Advertised(advertised) + ")");
    }
    if (!ids_in_message.insert(s.id).second) {
      return Fail(where + ".id = " + std::to_string(s.id) +
                  " is used twice in this message; each subscription needs its own id");
    }
    if (active.contains(s.id)) {
      return Fail(where + ".id = " + std::to_string(s.id) +
                  " is already an active subscription; unsubscribe it first or pick another id");
    }
    if (const auto [it, added] = channels_taken.emplace(s.channel_id, s.id); !added) {
      return Fail(where + ".channelId = " + std::to_string(s.channel_id) +
                  " is already subscribed (subscription " + std::to_string(it->second) +
                  "); one subscription per channel");
    }
    request.subscriptions.push_back(s);
  }
  return {ClientRequest{std::move(request)}, {}};
}

ParseResult ParseUnsubscribe(const Json& msg, const std::map<SubscriptionId, ChannelId>& active) {
  constexpr const char* kShape = "expected \"subscriptionIds\": [<active subscription id>, ...]";
  const auto list = msg.find("subscriptionIds");
  if (list == msg.end()) {
    return Fail(std::string("unsubscribe: missing \"subscriptionIds\"; ") + kShape);
  }
  if (!list->is_array()) {
    return Fail("unsubscribe: \"subscriptionIds\" is " + std::string(list->type_name()) + " " +
                Preview(*list) + "; " + kShape);
  }
  if (list->empty())
    return Fail(std::string("unsubscribe: \"subscriptionIds\" is empty; ") + kShape);
  std::set<SubscriptionId> seen;
  UnsubscribeRequest request;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const std::string where = "unsubscribe: subscriptionIds[" + std::to_string(i) + "]";
    const std::optional<std::uint32_t> id = AsId((*list)[i]);
    if (!id) return Fail(where + " = " + Preview((*list)[i]) + " must be " + kIdRange);
    if (!seen.insert(*id).second) {
      return Fail(where + " = " + std::to_string(*id) + " is listed twice in this message");
    }
    if (!active.contains(*id)) {
      return Fail(where + " = " + std::to_string(*id) + " is not an active subscription");
    }
    request.subscription_ids.push_back(*id);
  }
  return {ClientRequest{std::move(request)}, {}};
}

}  // namespace

ParseResult ParseClientMessage(std::string_view text, const std::set<ChannelId>& advertised,
                               const std::map<SubscriptionId, ChannelId>& active) {
  if (text.size() > kMaxClientMessageBytes) {
    return Fail("message is " + std::to_string(text.size()) + " bytes; at most " +
                std::to_string(kMaxClientMessageBytes) + " are accepted");
  }
  Parsed parsed = ParseJson(text);
  if (!parsed.error.empty()) return Fail(std::move(parsed.error));
  const Json& msg = parsed.value;
  if (!msg.is_object()) {
    return Fail("expected a JSON object with an \"op\" field, got " + std::string(msg.type_name()) +
                " " + Preview(msg));
  }
  const auto op = msg.find("op");
  if (op == msg.end()) {
    return Fail("missing \"op\"; expected \"op\": \"subscribe\" or \"unsubscribe\"");
  }
  if (!op->is_string()) {
    return Fail("\"op\" is " + std::string(op->type_name()) + " " + Preview(*op) +
                "; expected the string \"subscribe\" or \"unsubscribe\"");
  }
  const std::string& name = op->get_ref<const std::string&>();
  if (name == "subscribe") return ParseSubscribe(msg, advertised, active);
  if (name == "unsubscribe") return ParseUnsubscribe(msg, active);
  return Fail("unknown op " + Preview(*op) +
              "; this server accepts only \"subscribe\" and \"unsubscribe\" (it declares no "
              "capabilities)");
}

}  // namespace amdtdc::dashboard
