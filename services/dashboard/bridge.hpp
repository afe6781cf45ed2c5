#pragma once

// From amdtdc's topics to the dashboard's Foxglove channels: which channels there are, what
// their JSON messages hold, and the decimation of the 1 kHz loop topics (docs/dashboard.md).
// No DDS and no sockets: the service feeds samples in, a Sink (the server) takes the messages.

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "amdtdc/dashboard/decimator.hpp"
#include "amdtdc/dashboard/foxglove.hpp"
#include "amdtdc/dashboard/send_queue.hpp"
#include "amdtdc/transport/messages.hpp"

namespace amdtdc::dashboard_service {

/// The channels, by id. Ids are fixed so that a client's saved layout survives a restart.
enum Channel : dashboard::ChannelId {
  kPlantOutput = 1,
  kMeasurement = 2,
  kCommand = 3,
  kStatus = 4,
  kHeartbeat = 5,
  kEvent = 6,
};

/// Every channel the dashboard advertises, with its JSON schema.
std::vector<dashboard::Channel> Channels();

/// The numeric fields of each loop topic's windows, in order.
const std::vector<std::string>& PlantOutputFields();
const std::vector<std::string>& MeasurementFields();
const std::vector<std::string>& CommandFields();

/// Where the bridge's messages go (the server; a recording sink in tests).
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void Publish(dashboard::ChannelId channel, dashboard::FrameClass kind,
                       std::uint64_t state_key, std::uint64_t timestamp_ns,
                       const std::string& payload) = 0;
  /// Nobody listening: the message need not be encoded.
  virtual bool Subscribed(dashboard::ChannelId channel) const = 0;
};

/// The two clocks of a sample's arrival: monotonic (decimation windows, ages) and the wall
/// clock (the Foxglove message timestamp, nanoseconds since the epoch).
struct Arrival {
  std::int64_t mono_ns = 0;
  std::int64_t wall_ns = 0;
};

/// Turns samples into channel messages. The loop topics are decimated on their arrival time to
/// at most one window per `interval_ns` (min, max and last of every field: a one-sample spike
/// is never lost); status, heartbeats and events go out whole (heartbeats and the status as
/// state frames: a slow client gets the newest). It also keeps what /healthz and the control
/// path need: the last status and when each topic was last heard.
///
/// Thread-safety: the On*/Poll methods are called by one thread (the service's DDS loop); the
/// accessors (LastStatus, Ages) from any thread.
class Bridge {
 public:
  explicit Bridge(Sink& sink,
                  std::int64_t interval_ns = dashboard::Decimator::kDefaultMinIntervalNs);

  void OnPlantOutput(const transport::PlantOutputMsg& m, Arrival at);
  void OnMeasurement(const transport::MeasurementMsg& m, Arrival at);
  void OnCommand(const transport::CommandMsg& m, Arrival at);
  void OnStatus(const transport::StatusMsg& m, Arrival at);
  void OnHeartbeat(const transport::HeartbeatMsg& m, Arrival at);
  void OnEvent(const transport::EventMsg& m, Arrival at);
  /// Lets the last window of a topic that went quiet out (call every few ms).
  void Poll(Arrival now);

  /// The last supervisor status, and when it arrived (monotonic ns).
  std::optional<std::pair<transport::StatusMsg, std::int64_t>> LastStatus() const;
  /// Seconds since each topic was last heard at `now_mono_ns` (topics never heard: absent).
  std::map<std::string, double> Ages(std::int64_t now_mono_ns) const;
  /// Windows sent per loop channel (for the healthz JSON and tests).
  std::uint64_t windows_sent(Channel c) const;
  /// Plant samples that never reached the dashboard (gaps in k): the windows cover the rest.
  std::uint64_t plant_samples_missed() const { return plant_missed_; }

 private:
  struct Loop {
    Channel channel;
    dashboard::Decimator decimator;
    std::uint64_t sent = 0;
  };
  void Feed(Loop& loop, std::span<const double> values, Arrival at);
  void Emit(Loop& loop, Arrival at);
  void Heard(const char* topic, std::int64_t mono_ns);

  Sink& sink_;
  std::array<Loop, 3> loops_;
  std::optional<std::uint64_t> plant_last_k_;
  std::uint64_t plant_missed_ = 0;
  mutable std::mutex mutex_;  ///< guards what the accessors read
  std::optional<std::pair<transport::StatusMsg, std::int64_t>> status_;
  std::map<std::string, std::int64_t> heard_ns_;
};

/// The JSON messages of the whole-message channels (exposed for tests and docs/dashboard.md).
std::string StatusJson(const transport::StatusMsg& m);
std::string HeartbeatJson(const transport::HeartbeatMsg& m, double age_s);
std::string EventJson(const transport::EventMsg& m);

}  // namespace amdtdc::dashboard_service
