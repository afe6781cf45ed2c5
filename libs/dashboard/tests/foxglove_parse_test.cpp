// Client → server messages of foxglove.websocket.v1: what is accepted, and every rejection by its
// message; garbage, truncated and hostile input never crash the parser.
#include <gtest/gtest.h>
#include <pthread.h>

#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <variant>

#include "amdtdc/dashboard/foxglove.hpp"

namespace amdtdc::dashboard {
namespace {

const std::set<ChannelId> kAdvertised = {1, 2, 3};
const std::map<SubscriptionId, ChannelId> kNone;

ParseResult Parse(std::string_view text,
                  const std::map<SubscriptionId, ChannelId>& active = kNone) {
  return ParseClientMessage(text, kAdvertised, active);
}

/// The error of a message that must be rejected ("" if it was accepted).
std::string ErrorOf(std::string_view text,
                    const std::map<SubscriptionId, ChannelId>& active = kNone) {
  const ParseResult r = Parse(text, active);
  EXPECT_EQ(r.ok(), r.error.empty());
  return r.ok() ? std::string() : r.error;
}

TEST(FoxgloveParse, SubscribeAsTheFoxgloveClientSendsIt) {
  const ParseResult r = Parse(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":7,"channelId":1}]})");
  ASSERT_TRUE(r.ok()) << r.error;
  const auto& s = std::get<SubscribeRequest>(*r.request);
  ASSERT_EQ(s.subscriptions.size(), 2u);
  EXPECT_EQ(s.subscriptions[0].id, 0u);
  EXPECT_EQ(s.subscriptions[0].channel_id, 3u);
  EXPECT_EQ(s.subscriptions[1].id, 7u);
  EXPECT_EQ(s.subscriptions[1].channel_id, 1u);
}

TEST(FoxgloveParse, SubscribeAcceptsMaxIdAndIgnoresUnknownFields) {
  const ParseResult r = Parse(
      R"({"op":"subscribe","x":1,"subscriptions":[{"id":4294967295,"channelId":2,"extra":[]}]})");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(std::get<SubscribeRequest>(*r.request).subscriptions[0].id, 4294967295u);
}

TEST(FoxgloveParse, UnsubscribeOfActiveSubscriptions) {
  const ParseResult r =
      Parse(R"({"op": "unsubscribe", "subscriptionIds": [4, 0]})", {{0, 1}, {4, 2}, {5, 3}});
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(std::get<UnsubscribeRequest>(*r.request).subscription_ids,
            (std::vector<SubscriptionId>{4, 0}));
}

TEST(FoxgloveParse, RejectsMalformedJsonWithItsPosition) {
  EXPECT_EQ(ErrorOf(""),
            "malformed JSON at byte 1: syntax error while parsing value - unexpected end of "
            "input; expected '[', '{', or a literal");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe",)"),
            "malformed JSON at byte 19: syntax error while parsing object key - unexpected end "
            "of input; expected string literal");
  EXPECT_EQ(ErrorOf("{\"op\":\"subscribe\"} trailing"),
            "malformed JSON at byte 22: syntax error while parsing value - invalid literal; last "
            "read: '\"subscribe\"} tra'; expected end of input");
  EXPECT_EQ(ErrorOf("{\"op\":\"subscr\xff\"}").rfind("malformed JSON at byte 14: ", 0), 0u);
}

TEST(FoxgloveParse, RejectsRepeatedKeys) {
  EXPECT_EQ(ErrorOf(R"({"op":"unsubscribe","op":"subscribe","subscriptions":[]})"),
            "key \"op\" appears twice in one object; each key may appear once");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1,"id":2}]})"),
            "key \"id\" appears twice in one object; each key may appear once");
}

TEST(FoxgloveParse, RejectsWhatIsNotAnObjectWithAStringOp) {
  EXPECT_EQ(ErrorOf("[1,2]"), "expected a JSON object with an \"op\" field, got array [1,2]");
  EXPECT_EQ(ErrorOf("\"subscribe\""),
            "expected a JSON object with an \"op\" field, got string \"subscribe\"");
  EXPECT_EQ(ErrorOf("{}"), "missing \"op\"; expected \"op\": \"subscribe\" or \"unsubscribe\"");
  EXPECT_EQ(ErrorOf(R"({"op":1})"),
            "\"op\" is number 1; expected the string \"subscribe\" or \"unsubscribe\"");
  EXPECT_EQ(ErrorOf(R"({"op":"getParameters","parameterNames":[]})"),
            "unknown op \"getParameters\"; this server accepts only \"subscribe\" and "
            "\"unsubscribe\" (it declares no capabilities)");
}

TEST(FoxgloveParse, RejectsSubscribeWithoutAListOfSubscriptions) {
  const std::string shape =
      "expected \"subscriptions\": [{\"id\": <new subscription id>, \"channelId\": <advertised "
      "channel id>}, ...]";
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe"})"), "subscribe: missing \"subscriptions\"; " + shape);
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":{"id":1,"channelId":1}})"),
            "subscribe: \"subscriptions\" is object {\"channelId\":1,\"id\":1}; " + shape);
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[]})"),
            "subscribe: \"subscriptions\" is empty; " + shape);
}

TEST(FoxgloveParse, RejectsIllFormedSubscriptionEntries) {
  auto sub = [](const std::string& entries) {
    return ErrorOf(R"({"op":"subscribe","subscriptions":[)" + entries + "]}");
  };
  EXPECT_EQ(sub("5"),
            "subscribe: subscriptions[0] is number 5; expected {\"id\": <new subscription id>, "
            "\"channelId\": <channel id>}");
  EXPECT_EQ(sub(R"({"id":1,"channelId":1},{"channelId":2})"),
            "subscribe: subscriptions[1] has no \"id\"; expected an integer in [0, 4294967295]");
  EXPECT_EQ(sub(R"({"id":1})"),
            "subscribe: subscriptions[0] has no \"channelId\"; expected an integer in [0, "
            "4294967295]");
  EXPECT_EQ(sub(R"({"id":-1,"channelId":1})"),
            "subscribe: subscriptions[0].id = -1 must be an integer in [0, 4294967295]");
  EXPECT_EQ(sub(R"({"id":1.5,"channelId":1})"),
            "subscribe: subscriptions[0].id = 1.5 must be an integer in [0, 4294967295]");
  EXPECT_EQ(sub(R"({"id":4294967296,"channelId":1})"),
            "subscribe: subscriptions[0].id = 4294967296 must be an integer in [0, 4294967295]");
  EXPECT_EQ(sub(R"({"id":"1","channelId":1})"),
            "subscribe: subscriptions[0].id = \"1\" must be an integer in [0, 4294967295]");
  EXPECT_EQ(sub(R"({"id":true,"channelId":1})"),
            "subscribe: subscriptions[0].id = true must be an integer in [0, 4294967295]");
  EXPECT_EQ(sub(R"({"id":1,"channelId":null})"),
            "subscribe: subscriptions[0].channelId = null must be an integer in [0, 4294967295]");
  EXPECT_EQ(sub(R"({"id":1,"channelId":1e400})"),
            "malformed JSON: number overflow parsing '1e400'");
  EXPECT_EQ(sub(R"({"id":-0,"channelId":1})"), "");  // -0 is 0
}

TEST(FoxgloveParse, RejectsUnknownChannels) {
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":9}]})"),
            "subscribe: subscriptions[0].channelId = 9 is not an advertised channel (advertised: "
            "1, 2, 3)");
  const ParseResult none =
      ParseClientMessage(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})", {}, {});
  EXPECT_EQ(none.error,
            "subscribe: subscriptions[0].channelId = 1 is not an advertised channel (no channel "
            "is advertised)");
  std::set<ChannelId> many;
  for (ChannelId id = 100; id < 130; ++id) many.insert(id);
  const ParseResult long_list = ParseClientMessage(
      R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})", many, {});
  EXPECT_NE(long_list.error.find("(advertised: 100, 101,"), std::string::npos);
  EXPECT_NE(long_list.error.find("119, ...)"), std::string::npos) << long_list.error;
}

TEST(FoxgloveParse, RejectsDuplicateAndReusedSubscriptionIds) {
  EXPECT_EQ(
      ErrorOf(
          R"({"op":"subscribe","subscriptions":[{"id":4,"channelId":1},{"id":4,"channelId":2}]})"),
      "subscribe: subscriptions[1].id = 4 is used twice in this message; each subscription needs "
      "its own id");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":4,"channelId":1}]})", {{4, 2}}),
            "subscribe: subscriptions[0].id = 4 is already an active subscription; unsubscribe it "
            "first or pick another id");
}

TEST(FoxgloveParse, RejectsASecondSubscriptionToOneChannel) {
  EXPECT_EQ(
      ErrorOf(
          R"({"op":"subscribe","subscriptions":[{"id":4,"channelId":1},{"id":5,"channelId":1}]})"),
      "subscribe: subscriptions[1].channelId = 1 is already subscribed (subscription 4); one "
      "subscription per channel");
  EXPECT_EQ(ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":2}]})", {{0, 2}}),
            "subscribe: subscriptions[0].channelId = 2 is already subscribed (subscription 0); "
            "one subscription per channel");
}

TEST(FoxgloveParse, RejectsBadUnsubscribe) {
  const std::map<SubscriptionId, ChannelId> active = {{0, 1}, {4, 2}};
  const std::string shape = "expected \"subscriptionIds\": [<active subscription id>, ...]";
  EXPECT_EQ(ErrorOf(R"({"op":"unsubscribe"})", active),
            "unsubscribe: missing \"subscriptionIds\"; " + shape);
  EXPECT_EQ(ErrorOf(R"({"op":"unsubscribe","subscriptionIds":4})", active),
            "unsubscribe: \"subscriptionIds\" is number 4; " + shape);
  EXPECT_EQ(ErrorOf(R"({"op":"unsubscribe","subscriptionIds":[]})", active),
            "unsubscribe: \"subscriptionIds\" is empty; " + shape);
  EXPECT_EQ(ErrorOf(R"({"op":"unsubscribe","subscriptionIds":[0,"4"]})", active),
            "unsubscribe: subscriptionIds[1] = \"4\" must be an integer in [0, 4294967295]");
  EXPECT_EQ(ErrorOf(R"({"op":"unsubscribe","subscriptionIds":[4,0,4]})", active),
            "unsubscribe: subscriptionIds[2] = 4 is listed twice in this message");
  EXPECT_EQ(ErrorOf(R"({"op":"unsubscribe","subscriptionIds":[9]})", active),
            "unsubscribe: subscriptionIds[0] = 9 is not an active subscription");
}

TEST(FoxgloveParse, RejectsOversizeMessagesBeforeParsing) {
  const std::string big(kMaxClientMessageBytes + 1, ' ');
  EXPECT_EQ(ErrorOf(big), "message is 65537 bytes; at most 65536 are accepted");
}

TEST(FoxgloveParse, LongEchoedValuesAreShortened) {
  const std::string error = ErrorOf(R"({"op":"subscribe","subscriptions":[{"id":")" +
                                    std::string(1000, 'a') + R"(","channelId":1}]})");
  EXPECT_EQ(error, "subscribe: subscriptions[0].id = \"" + std::string(39, 'a') +
                       "... must be an integer in [0, 4294967295]");
}

TEST(FoxgloveParse, EveryTruncationOfAValidMessageIsRejectedCleanly) {
  const std::string valid =
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":2}]})";
  for (std::size_t n = 0; n < valid.size(); ++n) {
    const ParseResult r = Parse(valid.substr(0, n));
    EXPECT_FALSE(r.ok()) << n;
    EXPECT_FALSE(r.error.empty()) << n;
    // The error can always be sent back as a status.
    EXPECT_FALSE(
        nlohmann::json::parse(EncodeStatus({StatusLevel::kError, r.error, ""}), nullptr, false)
            .is_discarded());
  }
  EXPECT_TRUE(Parse(valid).ok());
}

TEST(FoxgloveParse, RandomGarbageNeverCrashesAndIsRejected) {
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> length(0, 300);
  const std::string alphabet = "{}[]\":,0123456789-+.eE truefalsnopsubcrityId\\u\xff\xc3";
  std::uniform_int_distribution<std::size_t> pick(0, alphabet.size() - 1);
  for (int i = 0; i < 20'000; ++i) {
    std::string text(length(rng), '\0');
    for (char& c : text) c = static_cast<char>(i % 2 ? byte(rng) : alphabet[pick(rng)]);
    const ParseResult r = Parse(text);
    EXPECT_FALSE(r.ok()) << text;
    ASSERT_FALSE(
        nlohmann::json::parse(EncodeStatus({StatusLevel::kError, r.error, ""}), nullptr, false)
            .is_discarded());
  }
}

/// Runs `f` on a thread with a 256 KiB stack: input-driven recursion would overflow it.
template <typename F>
void OnSmallStack(F f) {
  pthread_attr_t attr;
  ASSERT_EQ(pthread_attr_init(&attr), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&attr, 256 * 1024), 0);
  pthread_t thread;
  auto run = [](void* arg) -> void* {
    (*static_cast<F*>(arg))();
    return nullptr;
  };
  ASSERT_EQ(pthread_create(&thread, &attr, run, &f), 0);
  ASSERT_EQ(pthread_join(thread, nullptr), 0);
  pthread_attr_destroy(&attr);
}

TEST(FoxgloveParse, DeepNestingIsRejectedWithoutOverflowingTheStack) {
  OnSmallStack([] {
    const std::size_t depth = kMaxClientMessageBytes / 2;
    EXPECT_EQ(ErrorOf(std::string(depth, '[') + std::string(depth, ']'))
                  .rfind("expected a JSON object with an \"op\" field, got array [[[[", 0),
              0u);
    EXPECT_EQ(ErrorOf(std::string(kMaxClientMessageBytes, '[')).rfind("malformed JSON at byte", 0),
              0u);
    std::string objects;
    for (std::size_t i = 0; i < 6000; ++i) objects += "{\"a\":";
    objects += "1" + std::string(6000, '}');
    EXPECT_EQ(ErrorOf(objects),
              "missing \"op\"; expected \"op\": \"subscribe\" or \"unsubscribe\"");
  });
}

}  // namespace
}  // namespace amdtdc::dashboard
