#pragma once

// The Foxglove WebSocket protocol, subprotocol `foxglove.websocket.v1`
// (https://github.com/foxglove/ws-protocol, docs/spec.md): the messages the dashboard sends and
// the client requests it accepts, as pure encode/parse functions. No networking here.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "amdtdc/dashboard/decimator.hpp"

namespace amdtdc::dashboard {

/// The WebSocket subprotocol the server must select in the upgrade response.
inline constexpr std::string_view kFoxgloveSubprotocol = "foxglove.websocket.v1";
/// Binary opcode of a Message Data frame (server → client).
inline constexpr std::uint8_t kMessageDataOpcode = 0x01;
/// Opcode (1) + subscription id (uint32 LE) + receive timestamp (uint64 LE, ns).
inline constexpr std::size_t kMessageDataHeaderBytes = 13;
/// Largest client text message ParseClientMessage() accepts; the server should cap WebSocket
/// reads at this size too.
inline constexpr std::size_t kMaxClientMessageBytes = 64 * 1024;

using ChannelId = std::uint32_t;
using SubscriptionId = std::uint32_t;

// ---- Server → client -------------------------------------------------------------------------
//
// Every Encode* function returns the JSON text of one WebSocket text frame (or, for
// EncodeMessageData, the bytes of one binary frame). They never throw except std::bad_alloc:
// strings that are not valid UTF-8 are written with U+FFFD in place of the bad bytes, and
// non-finite numbers are written as null, so the output is always valid JSON.

/// `serverInfo`, sent first on every connection.
struct ServerInfo {
  std::string name;                              ///< free-form, shown by clients
  std::vector<std::string> capabilities;         ///< optional features; none needed to stream
  std::vector<std::string> supported_encodings;  ///< client-publish encodings; omitted when empty
  std::map<std::string, std::string> metadata;   ///< omitted when empty
  std::string session_id;  ///< new per server start, so clients see a restart; omitted if empty
};

/// One advertised channel. `schema` is a JSON Schema document as a string (e.g.
/// WindowJsonSchema()) describing the JSON messages of the channel.
struct Channel {
  ChannelId id = 0;
  std::string topic;  ///< the DDS topic, e.g. "amdtdc/plant_output"
  std::string encoding = "json";
  std::string schema_name;  ///< e.g. the IDL type, "amdtdc::PlantOutput"
  std::string schema;
  std::string schema_encoding = "jsonschema";
};

enum class StatusLevel : std::uint8_t { kInfo = 0, kWarning = 1, kError = 2 };

/// `status`: shown by clients (Foxglove lists it in its problems panel).
struct Status {
  StatusLevel level = StatusLevel::kInfo;
  std::string message;
  std::string id;  ///< optional (lets a later removeStatus clear it); omitted when empty
};

std::string EncodeServerInfo(const ServerInfo& info);
/// `advertise` with every channel given (the spec sends at least one on connection).
std::string EncodeAdvertise(std::span<const Channel> channels);
std::string EncodeUnadvertise(std::span<const ChannelId> channel_ids);
std::string EncodeStatus(const Status& status);

/// Message Data binary frame: 0x01, `subscription_id` as uint32 little-endian,
/// `receive_time_ns` as uint64 little-endian, then `payload` unchanged (JSON text for channels of
/// encoding "json"). Size kMessageDataHeaderBytes + payload.size().
std::string EncodeMessageData(SubscriptionId subscription_id, std::uint64_t receive_time_ns,
                              std::string_view payload);

// ---- Decimated windows -----------------------------------------------------------------------

/// The JSON payload of one decimated window:
/// `{"t_first_ns": .., "t_last_ns": .., "count": .., "<field>": {"min": .., "max": .., "last": ..,
/// "nan_count": ..}, ...}` with fields in `field_names` order. A value that is not finite (min and
/// max of a window without finite values, a NaN last) is null. Times are int64 ns, exact in the
/// JSON text (a JavaScript reader rounds those above 2^53 to a multiple of 256 ns or so).
/// Precondition: field_names.size() == window.fields.size() (extra entries of either are ignored).
std::string EncodeWindowPayload(std::span<const std::string> field_names, const Window& window);

/// A JSON Schema (draft 2020-12) of EncodeWindowPayload()'s output for these fields, for the
/// channel's `schema`. `title` names it (e.g. the topic). Uses plain `type` keywords only, which
/// Foxglove's schema reader understands; nullability is stated in the descriptions.
std::string WindowJsonSchema(std::span<const std::string> field_names, std::string_view title);

// ---- Client → server -------------------------------------------------------------------------

struct Subscription {
  SubscriptionId id = 0;  ///< chosen by the client; tags the Message Data frames it receives
  ChannelId channel_id = 0;
};

/// `subscribe`: every entry was checked (see ParseClientMessage) and can be applied as a whole.
struct SubscribeRequest {
  std::vector<Subscription> subscriptions;
};

/// `unsubscribe`: every id was an active subscription of this client.
struct UnsubscribeRequest {
  std::vector<SubscriptionId> subscription_ids;
};

using ClientRequest = std::variant<SubscribeRequest, UnsubscribeRequest>;

/// Either a request (ok()) or one line saying what is wrong with the message, fit to send back
/// as a status error: what was found, where, and what was expected.
struct ParseResult {
  std::optional<ClientRequest> request;
  std::string error;
  bool ok() const { return request.has_value(); }
};

/// Parses one client text message strictly, against the client's current state:
/// `advertised` are the channel ids advertised to it, `active` its subscriptions
/// (subscription id → channel id).
///
/// Rejected, with the reason in `error` (a rejected message changes nothing; apply an ok()
/// request as a whole):
/// - a message longer than kMaxClientMessageBytes; malformed JSON (with the byte offset); an
///   object with a repeated key; anything but a JSON object;
/// - a missing or non-string `op`; an op other than "subscribe" / "unsubscribe" (the server
///   declares no capabilities, so no other client op is valid);
/// - subscribe: `subscriptions` missing, not an array, or empty; an entry that is not an object;
///   `id` or `channelId` missing or not an integer in [0, 2^32-1]; a channelId not advertised; a
///   subscription id repeated in the message or already active; a channel subscribed twice in
///   the message or already subscribed by this client (the spec allows one subscription per
///   channel);
/// - unsubscribe: `subscriptionIds` missing, not an array, or empty; an entry that is not such
///   an integer; an id repeated or not active.
/// Unknown extra fields are ignored, as the spec's clients may add some.
///
/// Never throws (but std::bad_alloc) and accepts any bytes, including invalid UTF-8 and
/// truncated or deeply nested input.
ParseResult ParseClientMessage(std::string_view text, const std::set<ChannelId>& advertised,
                               const std::map<SubscriptionId, ChannelId>& active);

}  // namespace amdtdc::dashboard
