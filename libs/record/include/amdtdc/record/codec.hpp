#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <type_traits>
#include <vector>

#include "amdtdc/transport/messages.hpp"

namespace amdtdc::record {

/// The recorded topics. `name` is the topic without "amdtdc/" and names the file
/// (`DIR/<name>.amdrec`), `type` is the message struct's name written in the file header.
/// Loop topics carry a sample number k that the recorder checks for gaps.
struct TopicInfo {
  const char* name;
  const char* topic;
  const char* type;
  bool loop;
};

template <typename Msg>
struct TopicOf;
template <>
struct TopicOf<transport::PlantOutputMsg> {
  static constexpr TopicInfo kInfo{"plant_output", transport::kPlantOutputTopic, "PlantOutputMsg",
                                   true};
};
template <>
struct TopicOf<transport::MeasurementMsg> {
  static constexpr TopicInfo kInfo{"measurement", transport::kMeasurementTopic, "MeasurementMsg",
                                   true};
};
template <>
struct TopicOf<transport::CommandMsg> {
  static constexpr TopicInfo kInfo{"command", transport::kCommandTopic, "CommandMsg", true};
};
template <>
struct TopicOf<transport::StatusMsg> {
  static constexpr TopicInfo kInfo{"status", transport::kStatusTopic, "StatusMsg", false};
};
template <>
struct TopicOf<transport::HeartbeatMsg> {
  static constexpr TopicInfo kInfo{"heartbeat", transport::kHeartbeatTopic, "HeartbeatMsg", false};
};
template <>
struct TopicOf<transport::EventMsg> {
  static constexpr TopicInfo kInfo{"event", transport::kEventTopic, "EventMsg", false};
};
template <>
struct TopicOf<transport::DirectiveMsg> {
  static constexpr TopicInfo kInfo{"directive", transport::kDirectiveTopic, "DirectiveMsg", false};
};

/// Every recorded topic, loop topics first.
inline constexpr TopicInfo kRecordedTopics[] = {
    TopicOf<transport::PlantOutputMsg>::kInfo, TopicOf<transport::MeasurementMsg>::kInfo,
    TopicOf<transport::CommandMsg>::kInfo,     TopicOf<transport::StatusMsg>::kInfo,
    TopicOf<transport::HeartbeatMsg>::kInfo,   TopicOf<transport::EventMsg>::kInfo,
    TopicOf<transport::DirectiveMsg>::kInfo,
};

/// Calls `f(std::type_identity<Msg>{})` for the recorded message type called `type` (a file
/// header's `type=`, e.g. "CommandMsg"). Returns false, calling nothing, for another name.
template <typename F>
bool WithRecordedType(std::string_view type, F&& f) {
  using namespace transport;
  auto is = [&](auto id) {
    using Msg = typename decltype(id)::type;
    if (type != TopicOf<Msg>::kInfo.type) return false;
    f(id);
    return true;
  };
  return is(std::type_identity<PlantOutputMsg>{}) || is(std::type_identity<MeasurementMsg>{}) ||
         is(std::type_identity<CommandMsg>{}) || is(std::type_identity<StatusMsg>{}) ||
         is(std::type_identity<HeartbeatMsg>{}) || is(std::type_identity<EventMsg>{}) ||
         is(std::type_identity<DirectiveMsg>{});
}

/// Appends the encoding of a message to `out` (docs/recording.md): its fields in declaration
/// order of messages.hpp, little-endian; integers and doubles at their fixed size, bool and
/// uint8 as 1 byte, enums as their uint8, strings as u32 length + bytes, vectors as u32 count
/// + elements.
void Encode(const transport::PlantOutputMsg& m, std::vector<std::uint8_t>& out);
void Encode(const transport::MeasurementMsg& m, std::vector<std::uint8_t>& out);
void Encode(const transport::CommandMsg& m, std::vector<std::uint8_t>& out);
void Encode(const transport::StatusMsg& m, std::vector<std::uint8_t>& out);
void Encode(const transport::HeartbeatMsg& m, std::vector<std::uint8_t>& out);
void Encode(const transport::EventMsg& m, std::vector<std::uint8_t>& out);
void Encode(const transport::DirectiveMsg& m, std::vector<std::uint8_t>& out);

/// Decodes exactly `bytes` (one encoded message) into `m`. Returns false, leaving `m`
/// unspecified, if the bytes end early, bytes are left over, a bool is not 0 or 1, or an enum
/// is out of its range.
bool Decode(std::span<const std::uint8_t> bytes, transport::PlantOutputMsg& m);
bool Decode(std::span<const std::uint8_t> bytes, transport::MeasurementMsg& m);
bool Decode(std::span<const std::uint8_t> bytes, transport::CommandMsg& m);
bool Decode(std::span<const std::uint8_t> bytes, transport::StatusMsg& m);
bool Decode(std::span<const std::uint8_t> bytes, transport::HeartbeatMsg& m);
bool Decode(std::span<const std::uint8_t> bytes, transport::EventMsg& m);
bool Decode(std::span<const std::uint8_t> bytes, transport::DirectiveMsg& m);

}  // namespace amdtdc::record
