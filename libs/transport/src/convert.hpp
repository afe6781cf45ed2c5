#pragma once

// Conversion between the core messages (messages.hpp) and the generated IDL types. Private to
// libs/transport: the only place where the two meet.

#include "amdtdc/transport/messages.hpp"
#include "loop.h"
#include "loopPubSubTypes.h"
#include "plant_state.h"
#include "plant_statePubSubTypes.h"
#include "supervision.h"
#include "supervisionPubSubTypes.h"
#include "wind.h"
#include "windPubSubTypes.h"

namespace amdtdc::transport::internal {

/// The IDL type and its Fast DDS type support for each core message.
template <typename Msg>
struct IdlOf;
template <>
struct IdlOf<WindBlockMsg> {
  using Type = idl::WindBlock;
  using PubSub = idl::WindBlockPubSubType;
};
template <>
struct IdlOf<PlantOutputMsg> {
  using Type = idl::PlantOutput;
  using PubSub = idl::PlantOutputPubSubType;
};
template <>
struct IdlOf<MeasurementMsg> {
  using Type = idl::Measurement;
  using PubSub = idl::MeasurementPubSubType;
};
template <>
struct IdlOf<CommandMsg> {
  using Type = idl::Command;
  using PubSub = idl::CommandPubSubType;
};
template <>
struct IdlOf<PlantStateMsg> {
  using Type = idl::PlantState;
  using PubSub = idl::PlantStatePubSubType;
};
template <>
struct IdlOf<HeartbeatMsg> {
  using Type = idl::Heartbeat;
  using PubSub = idl::HeartbeatPubSubType;
};
template <>
struct IdlOf<StatusMsg> {
  using Type = idl::Status;
  using PubSub = idl::StatusPubSubType;
};
template <>
struct IdlOf<DirectiveMsg> {
  using Type = idl::Directive;
  using PubSub = idl::DirectivePubSubType;
};
template <>
struct IdlOf<EventMsg> {
  using Type = idl::Event;
  using PubSub = idl::EventPubSubType;
};

/// Core -> IDL. Returns false (out unspecified) when the message is malformed: a wind block
/// whose forces_n is not count × columns, plant-state vectors of different lengths, an enum
/// out of range, a heartbeat without a service name. `out` may be reused between calls: its
/// sequences and strings keep their capacity.
bool ToIdl(const WindBlockMsg& in, idl::WindBlock& out);
bool ToIdl(const PlantOutputMsg& in, idl::PlantOutput& out);
bool ToIdl(const MeasurementMsg& in, idl::Measurement& out);
bool ToIdl(const CommandMsg& in, idl::Command& out);
bool ToIdl(const PlantStateMsg& in, idl::PlantState& out);
bool ToIdl(const HeartbeatMsg& in, idl::Heartbeat& out);
bool ToIdl(const StatusMsg& in, idl::Status& out);
bool ToIdl(const DirectiveMsg& in, idl::Directive& out);
bool ToIdl(const EventMsg& in, idl::Event& out);

/// IDL -> core, with the same checks: false for a sample that must be rejected.
bool FromIdl(const idl::WindBlock& in, WindBlockMsg& out);
bool FromIdl(const idl::PlantOutput& in, PlantOutputMsg& out);
bool FromIdl(const idl::Measurement& in, MeasurementMsg& out);
bool FromIdl(const idl::Command& in, CommandMsg& out);
bool FromIdl(const idl::PlantState& in, PlantStateMsg& out);
bool FromIdl(const idl::Heartbeat& in, HeartbeatMsg& out);
bool FromIdl(const idl::Status& in, StatusMsg& out);
bool FromIdl(const idl::Directive& in, DirectiveMsg& out);
bool FromIdl(const idl::Event& in, EventMsg& out);

}  // namespace amdtdc::transport::internal
