#include "amdtdc/dashboard/send_queue.hpp"

#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {

SendQueue::SendQueue(SendQueueConfig config) : config_(config) {
  if (config_.max_bytes == 0) {
    throw InputError("dashboard send queue: max_bytes = 0 must be > 0 (e.g. 4194304 for 4 MiB)");
  }
  if (config_.control_reserve_bytes >= config_.max_bytes) {
    throw InputError("dashboard send queue: control_reserve_bytes = " +
                     std::to_string(config_.control_reserve_bytes) +
                     " must be < max_bytes = " + std::to_string(config_.max_bytes) +
                     " (the reserve is the part only control frames may use)");
  }
}

std::size_t SendQueue::BudgetFor(FrameClass kind) const {
  return kind == FrameClass::kControl ? config_.max_bytes
                                      : config_.max_bytes - config_.control_reserve_bytes;
}

PushResult SendQueue::Push(Frame frame) {
  const std::size_t size = frame.bytes.size();
  const bool data = frame.kind != FrameClass::kControl;
  // Control frames may use the whole bound, data frames all but the reserve; both must fit.
  const std::size_t used = data ? data_bytes_ : queued_bytes_;
  const std::size_t budget = BudgetFor(frame.kind);
  // used <= budget and queued_bytes_ <= max_bytes always hold, so the sums cannot wrap.
  const bool fits =
      size <= budget && used + size <= budget && queued_bytes_ + size <= config_.max_bytes;
  if (fits) {
    if (frame.kind == FrameClass::kState) {
      newest_state_[{frame.channel_id, frame.state_key}] = head_seq_ + frames_.size();
    }
    queued_bytes_ += size;
    if (data) data_bytes_ += size;
    frames_.push_back(std::move(frame));
    return PushResult::kQueued;
  }
  if (frame.kind == FrameClass::kState) {
    if (Frame* old = QueuedState({frame.channel_id, frame.state_key})) {
      const std::size_t old_size = old->bytes.size();
      const std::size_t data_after = data_bytes_ - old_size;
      const std::size_t queued_after = queued_bytes_ - old_size;
      if (size <= budget && data_after + size <= budget &&
          queued_after + size <= config_.max_bytes) {
        CountLoss(old->channel_id, old_size, /*replaced=*/true);
        data_bytes_ = data_after + size;
        queued_bytes_ = queued_after + size;
        *old = std::move(frame);
        return PushResult::kReplaced;
      }
    }
  }
  CountLoss(frame.channel_id, size, /*replaced=*/false);
  return PushResult::kDropped;
}

std::optional<Frame> SendQueue::Pop() {
  if (frames_.empty()) return std::nullopt;
  Frame frame = std::move(frames_.front());
  frames_.pop_front();
  queued_bytes_ -= frame.bytes.size();
  if (frame.kind != FrameClass::kControl) data_bytes_ -= frame.bytes.size();
  if (frame.kind == FrameClass::kState) {
    const auto it = newest_state_.find({frame.channel_id, frame.state_key});
    if (it != newest_state_.end() && it->second == head_seq_) newest_state_.erase(it);
  }
  ++head_seq_;
  if (frames_.empty()) in_episode_ = false;
  return frame;
}

bool SendQueue::TakeWarning() {
  const bool warning = warning_;
  warning_ = false;
  return warning;
}

DropStats SendQueue::dropped(std::uint32_t channel_id) const {
  const auto it = dropped_.find(channel_id);
  return it == dropped_.end() ? DropStats{} : it->second;
}

void SendQueue::CountLoss(std::uint32_t channel_id, std::size_t bytes, bool replaced) {
  DropStats& s = dropped_[channel_id];
  for (DropStats* d : {&s, &total_dropped_}) {
    ++d->frames;
    d->bytes += bytes;
    if (replaced) ++d->replaced;
  }
  if (!in_episode_) {
    in_episode_ = true;
    warning_ = true;
  }
}

Frame* SendQueue::QueuedState(const StateKey& key) {
  const auto it = newest_state_.find(key);
  if (it == newest_state_.end() || it->second < head_seq_) return nullptr;
  return &frames_[static_cast<std::size_t>(it->second - head_seq_)];
}

}  // namespace amdtdc::dashboard
