#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>

namespace amdtdc::dashboard {

/// How a queued frame may be treated when the client does not keep up.
enum class FrameClass : std::uint8_t {
  kStream,   ///< every frame matters but may be lost (1 kHz windows, events): dropped when full
  kState,    ///< only the newest frame of (channel, state_key) matters: replaces the queued one
  kControl,  ///< protocol messages (serverInfo, advertise, status): may use the control reserve
};

/// The channel id control frames are counted under (never a Foxglove channel id we advertise).
inline constexpr std::uint32_t kControlChannel = std::numeric_limits<std::uint32_t>::max();

/// One outgoing WebSocket message.
struct Frame {
  FrameClass kind = FrameClass::kStream;
  std::uint32_t channel_id = 0;  ///< Foxglove channel id (kControlChannel for control frames)
  /// State frames: which entity's state this is, within the channel (e.g. one key per service
  /// on a heartbeat topic shared by five services). Frames replace only frames of the same key.
  std::uint64_t state_key = 0;
  bool binary = true;  ///< WebSocket binary frame (messageData) or text frame (JSON)
  std::string bytes;

  static Frame Stream(std::uint32_t channel_id, std::string bytes) {
    return {FrameClass::kStream, channel_id, 0, true, std::move(bytes)};
  }
  static Frame State(std::uint32_t channel_id, std::uint64_t state_key, std::string bytes) {
    return {FrameClass::kState, channel_id, state_key, true, std::move(bytes)};
  }
  static Frame Control(std::string json_text) {
    return {FrameClass::kControl, kControlChannel, 0, false, std::move(json_text)};
  }
};

struct SendQueueConfig {
  /// Upper bound on the bytes (sum of Frame::bytes sizes) held in the queue.
  std::size_t max_bytes = 4 * 1024 * 1024;
  /// Part of max_bytes that only control frames may use, so that the status warning about
  /// dropped frames (and other protocol replies) still fits when data has filled the queue.
  std::size_t control_reserve_bytes = 64 * 1024;
};

/// What Push() did with a frame.
enum class PushResult : std::uint8_t {
  kQueued,    ///< appended
  kReplaced,  ///< a state frame took the place (and FIFO position) of the queued older one
  kDropped,   ///< not queued: no room (counted)
};

/// Frames (and their bytes) lost on one channel.
struct DropStats {
  std::uint64_t frames = 0;  ///< frames lost: dropped new frames plus superseded state frames
  std::uint64_t bytes = 0;
  std::uint64_t replaced = 0;  ///< of `frames`, older state frames superseded by a newer one
};

/// A bounded per-client queue of outgoing frames.
///
/// Guarantees:
/// - queued_bytes() <= max_bytes at all times; stream and state frames never hold more than
///   max_bytes - control_reserve_bytes, leaving the reserve to control frames.
/// - Push() never blocks and never waits for the client: when a frame does not fit,
///   - a state frame replaces, in place, the newest queued frame of the same (channel, key) if
///     the queue then fits (the superseded frame is counted as lost); otherwise it is dropped;
///   - a stream or control frame is dropped.
///   A frame larger than its whole budget is always dropped. Every loss is counted per channel.
/// - Pop() returns frames in FIFO order (a replacing state frame keeps its predecessor's place).
/// - TakeWarning() is true once per drop episode: an episode begins with the first loss and ends
///   when the queue has drained empty, so a client that never reads is warned once, not per frame.
///
/// Not thread-safe: it belongs to one connection and is used from that connection's executor
/// (strand). The frame being written is the caller's, outside the queue: a connection holds at
/// most max_bytes plus one frame.
class SendQueue {
 public:
  /// Throws amdtdc::InputError unless max_bytes > 0 and control_reserve_bytes < max_bytes.
  explicit SendQueue(SendQueueConfig config = {});

  PushResult Push(Frame frame);
  /// The oldest frame, removed from the queue; nullopt when empty.
  std::optional<Frame> Pop();

  /// True once when dropping has begun since the last time the queue was empty; clears the flag.
  /// The caller then pushes a status warning (a control frame).
  bool TakeWarning();

  bool empty() const { return frames_.empty(); }
  std::size_t size() const { return frames_.size(); }
  std::size_t queued_bytes() const { return queued_bytes_; }
  const SendQueueConfig& config() const { return config_; }
  /// Losses on `channel_id` since construction (all zero if none).
  DropStats dropped(std::uint32_t channel_id) const;
  /// Losses on all channels since construction.
  DropStats total_dropped() const { return total_dropped_; }
  /// Losses per channel id, for the warning's text.
  const std::map<std::uint32_t, DropStats>& dropped_by_channel() const { return dropped_; }

 private:
  using StateKey = std::pair<std::uint32_t, std::uint64_t>;

  std::size_t BudgetFor(FrameClass kind) const;
  void CountLoss(std::uint32_t channel_id, std::size_t bytes, bool replaced);
  Frame* QueuedState(const StateKey& key);

  SendQueueConfig config_;
  std::deque<Frame> frames_;
  std::size_t queued_bytes_ = 0;
  std::size_t data_bytes_ = 0;                      ///< of queued_bytes_, stream and state frames
  std::uint64_t head_seq_ = 0;                      ///< sequence number of frames_.front()
  std::map<StateKey, std::uint64_t> newest_state_;  ///< sequence number of the newest queued one
  std::map<std::uint32_t, DropStats> dropped_;
  DropStats total_dropped_;
  bool in_episode_ = false;
  bool warning_ = false;
};

}  // namespace amdtdc::dashboard
