// The per-client send queue: its byte bound, what it drops, what it keeps, and when it warns.
#include "amdtdc/dashboard/send_queue.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {
namespace {

constexpr std::size_t kMax = 1000;
constexpr std::size_t kReserve = 100;  // data frames may use 900 bytes

SendQueue Queue() { return SendQueue({kMax, kReserve}); }
std::string Bytes(std::size_t n, char c = 'x') { return std::string(n, c); }

std::vector<Frame> Drain(SendQueue& q) {
  std::vector<Frame> out;
  while (auto f = q.Pop()) out.push_back(std::move(*f));
  return out;
}

std::string ErrorOf(SendQueueConfig config) {
  try {
    SendQueue q(config);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SendQueue, PopsFramesInFifoOrder) {
  SendQueue q = Queue();
  EXPECT_EQ(q.Push(Frame::Control("{\"op\":\"serverInfo\"}")), PushResult::kQueued);
  EXPECT_EQ(q.Push(Frame::Stream(1, "a")), PushResult::kQueued);
  EXPECT_EQ(q.Push(Frame::State(2, 0, "b")), PushResult::kQueued);
  EXPECT_EQ(q.Push(Frame::Stream(1, "c")), PushResult::kQueued);
  const std::vector<Frame> out = Drain(q);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_FALSE(out[0].binary);
  EXPECT_EQ(out[0].channel_id, kControlChannel);
  EXPECT_EQ(out[1].bytes, "a");
  EXPECT_TRUE(out[1].binary);
  EXPECT_EQ(out[2].bytes, "b");
  EXPECT_EQ(out[3].bytes, "c");
  EXPECT_TRUE(q.empty());
  EXPECT_EQ(q.queued_bytes(), 0u);
  EXPECT_FALSE(q.Pop().has_value());
}

TEST(SendQueue, BytesNeverExceedTheBoundUnderRandomTraffic) {
  SendQueue q = Queue();
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_int_distribution<std::size_t> size(0, 400);
  std::uniform_int_distribution<std::uint32_t> channel(1, 4);
  std::uniform_int_distribution<int> pops(0, 2);
  std::uint64_t dropped = 0;
  for (int i = 0; i < 20'000; ++i) {
    const int k = kind(rng);
    const std::string bytes = Bytes(size(rng));
    Frame f = k < 6   ? Frame::Stream(channel(rng), bytes)
              : k < 9 ? Frame::State(channel(rng), channel(rng), bytes)
                      : Frame::Control(bytes);
    dropped += q.Push(std::move(f)) != PushResult::kQueued;
    ASSERT_LE(q.queued_bytes(), kMax);
    if (i % 3 == 0) {
      for (int p = pops(rng); p > 0; --p) q.Pop();
    }
  }
  EXPECT_GT(dropped, 1000u);  // the traffic did overrun the bound
  // What the queue says it holds is what it holds, and data stayed out of the reserve.
  const std::size_t reported = q.queued_bytes();
  std::size_t total = 0;
  std::size_t data = 0;
  for (const Frame& f : Drain(q)) {
    total += f.bytes.size();
    if (f.kind != FrameClass::kControl) data += f.bytes.size();
  }
  EXPECT_EQ(total, reported);
  EXPECT_LE(data, kMax - kReserve);
  EXPECT_EQ(q.total_dropped().frames, dropped);
}

TEST(SendQueue, StreamFrameThatDoesNotFitIsDroppedAndCounted) {
  SendQueue q = Queue();
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(500, 'a'))), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(400, 'b'))), PushResult::kQueued);  // 900: data full
  EXPECT_EQ(q.Push(Frame::Stream(1, Bytes(1, 'c'))), PushResult::kDropped);
  EXPECT_EQ(q.Push(Frame::Stream(3, Bytes(30, 'd'))), PushResult::kDropped);
  EXPECT_EQ(q.Push(Frame::Stream(3, Bytes(20, 'e'))), PushResult::kDropped);
  EXPECT_EQ(q.queued_bytes(), 900u);
  EXPECT_EQ(q.dropped(1).frames, 1u);
  EXPECT_EQ(q.dropped(1).bytes, 1u);
  EXPECT_EQ(q.dropped(3).frames, 2u);
  EXPECT_EQ(q.dropped(3).bytes, 50u);
  EXPECT_EQ(q.dropped(3).replaced, 0u);
  EXPECT_EQ(q.dropped(7).frames, 0u);
  EXPECT_EQ(q.total_dropped().frames, 3u);
  EXPECT_EQ(q.total_dropped().bytes, 51u);
  EXPECT_EQ(q.dropped_by_channel().size(), 2u);
  const std::vector<Frame> out = Drain(q);  // the old frames, untouched
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].bytes, Bytes(500, 'a'));
  EXPECT_EQ(out[1].bytes, Bytes(400, 'b'));
}

TEST(SendQueue, StateChannelKeepsOnlyTheNewestFrameInItsPlace) {
  SendQueue q = Queue();
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(400, 'a'))), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::State(9, 0, "mode=STANDBY")), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(488, 'b'))), PushResult::kQueued);  // 900: full
  EXPECT_EQ(q.Push(Frame::State(9, 0, "mode=ACTIVE")), PushResult::kReplaced);
  EXPECT_EQ(q.Push(Frame::State(9, 0, "mode=SAFE")), PushResult::kReplaced);
  EXPECT_EQ(q.queued_bytes(), 400u + 9u + 488u);
  EXPECT_EQ(q.dropped(9).frames, 2u);
  EXPECT_EQ(q.dropped(9).replaced, 2u);
  EXPECT_EQ(q.dropped(9).bytes, 12u + 11u);
  const std::vector<Frame> out = Drain(q);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[1].bytes, "mode=SAFE");
  EXPECT_EQ(out[1].kind, FrameClass::kState);
}

TEST(SendQueue, StateKeysOfOneChannelAreKeptApart) {
  SendQueue q = Queue();
  ASSERT_EQ(q.Push(Frame::State(5, 1, "plant:1")), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::State(5, 2, "controller:1")), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(900 - 19))), PushResult::kQueued);
  EXPECT_EQ(q.Push(Frame::State(5, 2, "controller:2")), PushResult::kReplaced);
  EXPECT_EQ(q.Push(Frame::State(5, 3, "supervisor:1")), PushResult::kDropped);  // none queued
  const std::vector<Frame> out = Drain(q);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].bytes, "plant:1");
  EXPECT_EQ(out[1].bytes, "controller:2");
}

TEST(SendQueue, StateFrameIsDroppedWhenEvenReplacingWouldNotFit) {
  SendQueue q = Queue();
  ASSERT_EQ(q.Push(Frame::State(9, 0, Bytes(10, 'o'))), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(880))), PushResult::kQueued);          // 890
  EXPECT_EQ(q.Push(Frame::State(9, 0, Bytes(21, 'n'))), PushResult::kDropped);   // 901 > 900
  EXPECT_EQ(q.Push(Frame::State(9, 0, Bytes(20, 'n'))), PushResult::kReplaced);  // 900
  EXPECT_EQ(q.queued_bytes(), 900u);
  EXPECT_EQ(q.dropped(9).frames, 2u);  // the 21-byte one and the superseded 10-byte one
  EXPECT_EQ(q.dropped(9).replaced, 1u);
  EXPECT_EQ(q.dropped(9).bytes, 31u);
  EXPECT_EQ(Drain(q)[0].bytes, Bytes(20, 'n'));
}

TEST(SendQueue, StateFrameAfterItsPredecessorWasSentIsQueuedAnew) {
  SendQueue q = Queue();
  ASSERT_EQ(q.Push(Frame::State(9, 0, "first")), PushResult::kQueued);
  ASSERT_EQ(q.Pop()->bytes, "first");
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(900))), PushResult::kQueued);
  // Nothing of channel 9 is queued any more: nothing to replace, so the full queue drops it.
  EXPECT_EQ(q.Push(Frame::State(9, 0, "second")), PushResult::kDropped);
  ASSERT_EQ(q.Pop()->bytes.size(), 900u);
  EXPECT_EQ(q.Push(Frame::State(9, 0, "third")), PushResult::kQueued);
  EXPECT_EQ(q.Pop()->bytes, "third");
}

TEST(SendQueue, ControlFramesUseTheReserveSoTheWarningGetsThrough) {
  SendQueue q = Queue();
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(900))), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::Stream(1, "x")), PushResult::kDropped);
  ASSERT_TRUE(q.TakeWarning());
  EXPECT_EQ(q.Push(Frame::Control(Bytes(60, 'w'))), PushResult::kQueued);
  EXPECT_EQ(q.Push(Frame::Control(Bytes(40, 'w'))), PushResult::kQueued);  // 1000: the bound
  EXPECT_EQ(q.Push(Frame::Control("w")), PushResult::kDropped);
  EXPECT_EQ(q.dropped(kControlChannel).frames, 1u);
  EXPECT_EQ(q.queued_bytes(), kMax);
}

TEST(SendQueue, ControlFramesInTheDataPartLeaveLessRoomForData) {
  SendQueue q = Queue();
  ASSERT_EQ(q.Push(Frame::Control(Bytes(950))), PushResult::kQueued);
  EXPECT_EQ(q.Push(Frame::Stream(1, Bytes(51))), PushResult::kDropped);  // 1001 > 1000
  EXPECT_EQ(q.Push(Frame::Stream(1, Bytes(50))), PushResult::kQueued);
  EXPECT_EQ(q.queued_bytes(), kMax);
}

TEST(SendQueue, FrameLargerThanItsBudgetIsAlwaysDropped) {
  SendQueue q = Queue();
  EXPECT_EQ(q.Push(Frame::Stream(1, Bytes(901))), PushResult::kDropped);
  EXPECT_EQ(q.Push(Frame::State(2, 0, Bytes(901))), PushResult::kDropped);
  EXPECT_EQ(q.Push(Frame::Control(Bytes(1001))), PushResult::kDropped);
  EXPECT_EQ(q.Push(Frame::Control(Bytes(1000))), PushResult::kQueued);
  EXPECT_EQ(q.total_dropped().frames, 3u);
}

TEST(SendQueue, WarnsOncePerDropEpisode) {
  SendQueue q = Queue();
  EXPECT_FALSE(q.TakeWarning());
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(900))), PushResult::kQueued);
  EXPECT_FALSE(q.TakeWarning());  // full is not yet dropping
  for (int i = 0; i < 100; ++i) ASSERT_EQ(q.Push(Frame::Stream(1, "x")), PushResult::kDropped);
  EXPECT_TRUE(q.TakeWarning());
  EXPECT_FALSE(q.TakeWarning());  // taken
  ASSERT_EQ(q.Push(Frame::Stream(2, "y")), PushResult::kDropped);
  EXPECT_FALSE(q.TakeWarning());     // the same episode: the client was told already
  ASSERT_TRUE(q.Pop().has_value());  // drained: the episode is over
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(900))), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::Stream(1, "x")), PushResult::kDropped);
  EXPECT_TRUE(q.TakeWarning());  // a new episode, a new warning
}

TEST(SendQueue, ReplacingAStateFrameAlsoStartsAWarning) {
  SendQueue q = Queue();
  ASSERT_EQ(q.Push(Frame::State(9, 0, "a")), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::Stream(1, Bytes(899))), PushResult::kQueued);
  ASSERT_EQ(q.Push(Frame::State(9, 0, "b")), PushResult::kReplaced);
  EXPECT_TRUE(q.TakeWarning());
}

TEST(SendQueue, RejectsBadConfiguration) {
  EXPECT_EQ(ErrorOf({0, 0}),
            "dashboard send queue: max_bytes = 0 must be > 0 (e.g. 4194304 for 4 MiB)");
  EXPECT_EQ(ErrorOf({1000, 1000}),
            "dashboard send queue: control_reserve_bytes = 1000 must be < max_bytes = 1000 (the "
            "reserve is the part only control frames may use)");
  EXPECT_EQ(ErrorOf({1000, 999}), "");
}

}  // namespace
}  // namespace amdtdc::dashboard
