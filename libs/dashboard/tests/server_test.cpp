// The dashboard's Beast server on real loopback sockets: HTTP to the handler, WebSocket upgrades,
// Foxglove streaming per subscription, clients that misbehave or never read, Stop(), TLS.
// Clients are Beast too, asynchronous on their own io_context so that every step has a deadline.
#include "amdtdc/dashboard/server.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {
namespace {

namespace net = boost::asio;
namespace ssl = boost::asio::ssl;
namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace websocket = boost::beast::websocket;
using tcp = boost::asio::ip::tcp;
using Json = nlohmann::json;
using beast::error_code;

constexpr auto kTimeout = std::chrono::seconds(10);  // any single client step
constexpr ChannelId kStreamChannel = 1;
constexpr ChannelId kStateChannel = 2;
const std::string kFoxglove(kFoxgloveSubprotocol);

using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;
template <class Stream>
inline constexpr bool kIsTls = std::is_same_v<Stream, TlsStream>;

std::string Str(beast::string_view s) { return {s.data(), s.size()}; }

// ---- Server side -----------------------------------------------------------------------------

class RecordingHandler : public HttpHandler {
 public:
  HttpResponse Handle(const HttpRequest& request) override {
    const std::lock_guard lock(mu_);
    requests_.push_back(request);
    return response_;
  }
  std::optional<HttpResponse> Upgrade(const HttpRequest& request) override {
    const std::lock_guard lock(mu_);
    upgrades_.push_back(request);
    return refusal_;
  }
  void SetResponse(HttpResponse r) {
    const std::lock_guard lock(mu_);
    response_ = std::move(r);
  }
  void SetRefusal(std::optional<HttpResponse> r) {
    const std::lock_guard lock(mu_);
    refusal_ = std::move(r);
  }
  std::vector<HttpRequest> requests() {
    const std::lock_guard lock(mu_);
    return requests_;
  }
  std::vector<HttpRequest> upgrades() {
    const std::lock_guard lock(mu_);
    return upgrades_;
  }

 private:
  std::mutex mu_;
  HttpResponse response_ = HttpResponse::Json(200, R"({"ok":true})");
  std::optional<HttpResponse> refusal_;
  std::vector<HttpRequest> requests_;
  std::vector<HttpRequest> upgrades_;
};

std::vector<Channel> TestChannels() {
  return {
      {kStreamChannel, "amdtdc/plant_output", "json", "amdtdc::PlantOutput", "{}", "jsonschema"},
      {kStateChannel, "amdtdc/heartbeat", "json", "amdtdc::Heartbeat", "{}", "jsonschema"}};
}

ServerConfig TestConfig() {
  ServerConfig c;
  c.host = "127.0.0.1";
  c.port = 0;
  c.io_threads = 2;  // strands, not luck, must keep each connection's state consistent
  return c;
}

ServerInfo TestInfo() {
  ServerInfo info;
  info.name = "amdtdc test";
  info.session_id = "s1";
  return info;
}

/// Polls `done` until it holds or kTimeout passes (the server applies requests asynchronously).
template <class Pred>
bool WaitFor(Pred done) {
  const auto deadline = std::chrono::steady_clock::now() + kTimeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// ---- Client side -----------------------------------------------------------------------------

/// Runs one asynchronous operation to completion on `ioc`, or gives up after kTimeout.
template <class Start>
error_code Await(net::io_context& ioc, Start start) {
  auto result = std::make_shared<std::optional<error_code>>();
  start([result](error_code ec, auto&&...) { *result = ec; });
  ioc.restart();
  ioc.run_for(kTimeout);
  return result->value_or(net::error::timed_out);
}

template <class Stream>
Stream MakeStream(net::io_context& ioc, ssl::context* tls) {
  if constexpr (kIsTls<Stream>) {
    return Stream(ioc, *tls);
  } else {
    return Stream(ioc);
  }
}

template <class Stream>
error_code Connect(net::io_context& ioc, Stream& stream, std::uint16_t port) {
  const tcp::endpoint server(net::ip::make_address("127.0.0.1"), port);
  error_code ec = Await(
      ioc, [&](auto h) { beast::get_lowest_layer(stream).socket().async_connect(server, h); });
  if constexpr (kIsTls<Stream>) {
    if (!ec) ec = Await(ioc, [&](auto h) { stream.async_handshake(ssl::stream_base::client, h); });
  }
  return ec;
}

/// One keep-alive HTTP connection.
template <class Stream = PlainStream>
class HttpClient {
 public:
  explicit HttpClient(std::uint16_t port, ssl::context* tls = nullptr)
      : stream_(MakeStream<Stream>(ioc_, tls)) {
    connect_error_ = Connect(ioc_, stream_, port);
  }
  error_code connect_error() const { return connect_error_; }

  /// Sends `req` and reads the answer; `ec` says whether that worked.
  http::response<http::string_body> Send(http::request<http::string_body> req, error_code& ec) {
    req.set(http::field::host, "127.0.0.1");
    req.prepare_payload();
    http::response<http::string_body> res;
    ec = Await(ioc_, [&](auto h) { http::async_write(stream_, req, h); });
    if (!ec) ec = Await(ioc_, [&](auto h) { http::async_read(stream_, buffer_, res, h); });
    return res;
  }
  http::response<http::string_body> Get(const std::string& target, error_code& ec) {
    return Send({http::verb::get, target, 11}, ec);
  }

 private:
  net::io_context ioc_;
  Stream stream_;
  beast::flat_buffer buffer_;
  error_code connect_error_;
};

struct Message {
  bool text = false;
  std::string data;
};

/// One WebSocket client.
template <class Stream = PlainStream>
class WsClient {
 public:
  explicit WsClient(std::uint16_t port, ssl::context* tls = nullptr) : port_(port) {
    if constexpr (kIsTls<Stream>) {
      ws_.emplace(ioc_, *tls);
    } else {
      ws_.emplace(ioc_);
    }
  }

  /// Connects and asks for an upgrade offering `subprotocols` (none when empty). The server's
  /// answer is in response(); a refused upgrade is websocket::error::upgrade_declined.
  error_code Open(const std::string& subprotocols = std::string(kFoxgloveSubprotocol)) {
    if (error_code ec = Connect(ioc_, ws_->next_layer(), port_)) return ec;
    ws_->set_option(websocket::stream_base::decorator([subprotocols](websocket::request_type& r) {
      if (!subprotocols.empty()) r.set(http::field::sec_websocket_protocol, subprotocols);
    }));
    return Await(ioc_, [&](auto h) { ws_->async_handshake(response_, "127.0.0.1", "/ws", h); });
  }
  const websocket::response_type& response() const { return response_; }

  /// Opens with the Foxglove subprotocol and reads serverInfo and advertise.
  bool OpenFoxglove() {
    if (Open()) return false;
    const std::optional<Json> info = ReadJson();
    const std::optional<Json> advertise = ReadJson();
    return info && advertise && (*info)["op"] == "serverInfo" && (*advertise)["op"] == "advertise";
  }

  std::optional<Message> Read() {
    buffer_.consume(buffer_.size());
    last_error_ = Await(ioc_, [&](auto h) { ws_->async_read(buffer_, h); });
    if (last_error_) return std::nullopt;
    return Message{ws_->got_text(), beast::buffers_to_string(buffer_.data())};
  }
  /// The next message, which must be a JSON text frame.
  std::optional<Json> ReadJson() {
    const std::optional<Message> m = Read();
    if (!m || !m->text) return std::nullopt;
    return Json::parse(m->data, nullptr, /*allow_exceptions=*/false);
  }

  error_code Send(const std::string& data, bool text = true) {
    ws_->text(text);
    return Await(ioc_, [&](auto h) { ws_->async_write(net::buffer(data), h); });
  }
  error_code SendJson(const Json& j) { return Send(j.dump()); }
  error_code Close() {
    return Await(ioc_, [&](auto h) { ws_->async_close(websocket::close_code::normal, h); });
  }
  error_code last_error() const { return last_error_; }

 private:
  net::io_context ioc_;
  std::optional<websocket::stream<Stream>> ws_;
  std::uint16_t port_;
  websocket::response_type response_;
  beast::flat_buffer buffer_;
  error_code last_error_;
};

Json Subscribe(SubscriptionId id, ChannelId channel) {
  return {{"op", "subscribe"}, {"subscriptions", {{{"id", id}, {"channelId", channel}}}}};
}

struct MessageData {
  std::uint8_t opcode = 0;
  std::uint32_t subscription = 0;
  std::uint64_t timestamp_ns = 0;
  std::string payload;
};

std::uint64_t LittleEndian(const std::string& bytes, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

std::optional<MessageData> ParseMessageData(const Message& m) {
  if (m.text || m.data.size() < 13) return std::nullopt;
  return MessageData{static_cast<std::uint8_t>(m.data[0]),
                     static_cast<std::uint32_t>(LittleEndian(m.data, 1, 4)),
                     LittleEndian(m.data, 5, 8), m.data.substr(13)};
}

/// Reads until a status message arrives (data frames before it are an error) and returns it.
template <class Stream>
std::optional<Json> ReadStatus(WsClient<Stream>& ws) {
  std::optional<Json> j = ws.ReadJson();
  if (!j || (*j)["op"] != "status") return std::nullopt;
  return j;
}

// ---- HttpRequest -----------------------------------------------------------------------------

TEST(HttpRequest, HeaderPathAndCookies) {
  HttpRequest r;
  r.target = "/api/ctl?mode=hold";
  r.headers = {{"cookie", "theme=dark; amdtdc_session=\"abc=1\";  lang = en"}, {"x-a", "1"}};
  EXPECT_EQ(r.Path(), "/api/ctl");
  EXPECT_EQ(r.Header("x-a"), "1");
  EXPECT_EQ(r.Header("x-missing"), "");
  EXPECT_EQ(r.Cookie("theme"), "dark");
  EXPECT_EQ(r.Cookie("amdtdc_session"), "abc=1");
  EXPECT_EQ(r.Cookie("lang"), "en");
  EXPECT_EQ(r.Cookie("them"), std::nullopt);
  r.target = "/";
  EXPECT_EQ(r.Path(), "/");
}

TEST(HttpRequest, FromLoopbackKnowsTheLoopbackAddresses) {
  const auto from = [](const char* peer) {
    HttpRequest r;
    r.peer_address = peer;
    return r.FromLoopback();
  };
  EXPECT_TRUE(from("127.0.0.1"));
  EXPECT_TRUE(from("127.3.2.1"));
  EXPECT_TRUE(from("::1"));
  EXPECT_TRUE(from("::ffff:127.0.0.1"));
  EXPECT_FALSE(from("10.0.0.1"));
  EXPECT_FALSE(from("::ffff:10.0.0.1"));
  EXPECT_FALSE(from("fe80::1"));
  EXPECT_FALSE(from(""));
  EXPECT_FALSE(from("localhost"));
}

TEST(HttpResponse, ErrorIsAJsonObject) {
  const HttpResponse r = HttpResponse::Error(404, "no \"such\" page");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.content_type, "application/json");
  EXPECT_EQ(Json::parse(r.body)["error"], "no \"such\" page");
}

// ---- HTTP ------------------------------------------------------------------------------------

TEST(DashboardServer, GetReachesTheHandlerWithLowerCasedHeadersAndThePeer) {
  RecordingHandler handler;
  HttpResponse answer = HttpResponse::Json(201, R"({"ok":true})");
  answer.headers = {{"Cache-Control", "no-store"}, {"Set-Cookie", "a=1"}, {"Set-Cookie", "b=2"}};
  handler.SetResponse(answer);
  Server server(TestConfig(), handler, TestInfo(), TestChannels());
  server.Start();
  HttpClient client(server.port());
  ASSERT_FALSE(client.connect_error()) << client.connect_error().message();

  http::request<http::string_body> get{http::verb::get, "/api/status?x=1", 11};
  get.set("X-Custom-Header", "Value");
  get.insert(http::field::cookie, "a=1");
  get.insert(http::field::cookie, "b=2");
  error_code ec;
  const auto res = client.Send(get, ec);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(res.result_int(), 201u);
  EXPECT_EQ(Str(res[http::field::content_type]), "application/json");
  EXPECT_EQ(Str(res[http::field::server]), "amdtdc-dashboard");
  EXPECT_EQ(Str(res[http::field::cache_control]), "no-store");
  EXPECT_EQ(res.count(http::field::set_cookie), 2u);
  EXPECT_EQ(Json::parse(res.body())["ok"], true);

  const std::vector<HttpRequest> seen = handler.requests();
  ASSERT_EQ(seen.size(), 1u);
  const HttpRequest& r = seen[0];
  EXPECT_EQ(r.method, "GET");
  EXPECT_EQ(r.target, "/api/status?x=1");
  EXPECT_EQ(r.Path(), "/api/status");
  EXPECT_EQ(r.Header("x-custom-header"), "Value");
  EXPECT_EQ(r.Header("cookie"), "a=1; b=2");
  EXPECT_EQ(r.Cookie("b"), "2");
  EXPECT_EQ(r.peer_address, "127.0.0.1");
  EXPECT_TRUE(r.FromLoopback());
  EXPECT_FALSE(r.tls);
  EXPECT_FALSE(r.websocket_upgrade);

  // The same connection carries the next request.
  http::request<http::string_body> post{http::verb::post, "/api/ctl", 11};
  post.body() = R"({"mode":"hold"})";
  const auto res2 = client.Send(post, ec);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(res2.result_int(), 201u);
  ASSERT_EQ(handler.requests().size(), 2u);
  EXPECT_EQ(handler.requests()[1].method, "POST");
  EXPECT_EQ(handler.requests()[1].body, R"({"mode":"hold"})");
  EXPECT_EQ(server.stats().http_requests, 2u);
}

TEST(DashboardServer, BodyOverTheLimitGets413) {
  RecordingHandler handler;
  ServerConfig config = TestConfig();
  config.max_request_body_bytes = 1024;
  Server server(config, handler, TestInfo(), TestChannels());
  server.Start();
  HttpClient client(server.port());
  http::request<http::string_body> post{http::verb::post, "/api/ctl", 11};
  post.body() = std::string(4096, 'x');
  error_code ec;
  const auto res = client.Send(post, ec);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(res.result_int(), 413u);
  const Json body = Json::parse(res.body());
  EXPECT_NE(body["error"].get<std::string>().find("1024"), std::string::npos) << body;
  EXPECT_TRUE(handler.requests().empty());
}

// ---- Upgrades --------------------------------------------------------------------------------

TEST(DashboardServer, UpgradeWithoutTheFoxgloveSubprotocolGets400NamingIt) {
  RecordingHandler handler;
  Server server(TestConfig(), handler, TestInfo(), TestChannels());
  server.Start();
  for (const char* offered : {"", "other.v1"}) {
    WsClient ws(server.port());
    EXPECT_EQ(ws.Open(offered), websocket::error::upgrade_declined) << offered;
    EXPECT_EQ(ws.response().result_int(), 400u);
    const Json body = Json::parse(ws.response().body());
    EXPECT_NE(body["error"].get<std::string>().find(kFoxglove), std::string::npos) << body;
  }
  EXPECT_TRUE(handler.upgrades().empty());
  EXPECT_EQ(server.stats().connections, 0u);
}

TEST(DashboardServer, UpgradeRefusedByTheHandlerGetsItsResponse) {
  RecordingHandler handler;
  handler.SetRefusal(HttpResponse::Error(403, "origin not allowed"));
  Server server(TestConfig(), handler, TestInfo(), TestChannels());
  server.Start();
  WsClient ws(server.port());
  EXPECT_EQ(ws.Open(), websocket::error::upgrade_declined);
  EXPECT_EQ(ws.response().result_int(), 403u);
  EXPECT_EQ(Json::parse(ws.response().body())["error"], "origin not allowed");
  const std::vector<HttpRequest> seen = handler.upgrades();
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_TRUE(seen[0].websocket_upgrade);
  EXPECT_EQ(seen[0].Path(), "/ws");
  EXPECT_EQ(server.stats().clients, 0u);
}

TEST(DashboardServer, AcceptedUpgradeSelectsTheSubprotocolThenSendsServerInfoAndAdvertise) {
  RecordingHandler handler;
  Server server(TestConfig(), handler, TestInfo(), TestChannels());
  server.Start();
  WsClient ws(server.port());
  ASSERT_FALSE(ws.Open("other.v1, " + kFoxglove));
  EXPECT_EQ(Str(ws.response()[http::field::sec_websocket_protocol]), kFoxglove);

  const std::optional<Json> info = ws.ReadJson();
  ASSERT_TRUE(info);
  EXPECT_EQ((*info)["op"], "serverInfo");
  EXPECT_EQ((*info)["name"], "amdtdc test");
  EXPECT_EQ((*info)["sessionId"], "s1");
  const std::optional<Json> advertise = ws.ReadJson();
  ASSERT_TRUE(advertise);
  EXPECT_EQ((*advertise)["op"], "advertise");
  const Json& channels = (*advertise)["channels"];
  ASSERT_EQ(channels.size(), 2u);
  EXPECT_EQ(channels[0]["id"], kStreamChannel);
  EXPECT_EQ(channels[0]["topic"], "amdtdc/plant_output");
  EXPECT_EQ(channels[1]["id"], kStateChannel);
  EXPECT_EQ(channels[1]["topic"], "amdtdc/heartbeat");
  EXPECT_EQ(server.stats().clients, 1u);
  EXPECT_EQ(server.stats().connections, 1u);
  ASSERT_EQ(handler.upgrades().size(), 1u);
  EXPECT_EQ(handler.upgrades()[0].peer_address, "127.0.0.1");
}

TEST(DashboardServer, MaxClientsRefusesTheNextUpgradeWith503) {
  RecordingHandler handler;
  ServerConfig config = TestConfig();
  config.max_clients = 1;
  Server server(config, handler, TestInfo(), TestChannels());
  server.Start();
  WsClient first(server.port());
  ASSERT_TRUE(first.OpenFoxglove());
  WsClient second(server.port());
  EXPECT_EQ(second.Open(), websocket::error::upgrade_declined);
  EXPECT_EQ(second.response().result_int(), 503u);
  EXPECT_NE(Json::parse(second.response().body())["error"].get<std::string>().find("max_clients"),
            std::string::npos);

  EXPECT_FALSE(first.Close());
  ASSERT_TRUE(WaitFor([&] { return server.stats().clients == 0; }));
  WsClient third(server.port());
  EXPECT_TRUE(third.OpenFoxglove());
}

// ---- Streaming -------------------------------------------------------------------------------

TEST(DashboardServer, SubscribedClientGetsMessageDataWithItsSubscriptionId) {
  RecordingHandler handler;
  Server server(TestConfig(), handler, TestInfo(), TestChannels());
  server.Start();
  WsClient ws(server.port());
  ASSERT_TRUE(ws.OpenFoxglove());
  EXPECT_FALSE(server.Subscribed(kStreamChannel));
  ASSERT_FALSE(ws.SendJson(Subscribe(7, kStreamChannel)));
  ASSERT_TRUE(WaitFor([&] { return server.Subscribed(kStreamChannel); }));
  EXPECT_FALSE(server.Subscribed(kStateChannel));

  constexpr std::uint64_t kTimestampNs = 1'700'000'000'123'456'789ull;
  server.Publish(kStreamChannel, FrameClass::kStream, 0, kTimestampNs, R"({"x":1.5})");
  const std::optional<Message> m = ws.Read();
  ASSERT_TRUE(m) << ws.last_error().message();
  const std::optional<MessageData> data = ParseMessageData(*m);
  ASSERT_TRUE(data);
  EXPECT_EQ(data->opcode, kMessageDataOpcode);
  EXPECT_EQ(data->subscription, 7u);
  EXPECT_EQ(data->timestamp_ns, kTimestampNs);
  EXPECT_EQ(Json::parse(data->payload)["x"], 1.5);
  EXPECT_TRUE(WaitFor([&] { return server.stats().frames_sent == 3; }));  // with the hello two
  EXPECT_GT(server.stats().bytes_sent, data->payload.size());
}

TEST(DashboardServer, PublishReachesOnlySubscribedChannelsAndStopsOnUnsubscribe) {
  RecordingHandler handler;
  Server server(TestConfig(), handler, TestInfo(), TestChannels());
  server.Start();
  WsClient ws(server.port());
  ASSERT_TRUE(ws.OpenFoxglove());
  ASSERT_FALSE(ws.SendJson(Subscribe(7, kStreamChannel)));
  ASSERT_TRUE(WaitFor([&] { return server.Subscribed(kStreamChannel); }));

  // A broadcast after the publish marks where its frame would have been.
  server.Publish(kStateChannel, FrameClass::kState, 0, 1, "{}");
  server.Broadcast({StatusLevel::kInfo, "marker 1", {}});
  std::optional<Json> next = ws.ReadJson();
  ASSERT_TRUE(next);
  EXPECT_EQ((*next)["message"], "marker 1");

  ASSERT_FALSE(ws.SendJson({{"op", "unsubscribe"}, {"subscriptionIds", {7}}}));
  ASSERT_TRUE(WaitFor([&] { return !server.Subscribed(kStreamChannel); }));
  server.Publish(kStreamChannel, FrameClass::kStream, 0, 2, "{}");
  server.Broadcast({StatusLevel::kInfo, "marker 2", {}});
  next = ws.ReadJson();
  ASSERT_TRUE(next);
  EXPECT_EQ((*next)["op"], "status");
  EXPECT_EQ((*next)["level"], 0);
  EXPECT_EQ((*next)["message"], "marker 2");
}

TEST(DashboardServer, BadClientMessagesGetAStatusErrorAndTheConnectionStays) {
  RecordingHandler handler;
  Server server(TestConfig(), handler, TestInfo(), TestChannels());
  server.Start();
  WsClient ws(server.port());
  ASSERT_TRUE(ws.OpenFoxglove());

  ASSERT_FALSE(ws.Send("{not json"));
  std::optional<Json> status = ReadStatus(ws);
  ASSERT_TRUE(status);
  EXPECT_EQ((*status)["level"], 2);
  EXPECT_NE((*status)["message"].get<std::string>().find("malformed JSON"), std::string::npos);

  ASSERT_FALSE(ws.SendJson(Subscribe(1, 99)));
  status = ReadStatus(ws);
  ASSERT_TRUE(status);
  EXPECT_NE((*status)["message"].get<std::string>().find("not an advertised channel"),
            std::string::npos);

  ASSERT_FALSE(ws.Send(std::string("\x01\x02", 2), /*text=*/false));
  status = ReadStatus(ws);
  ASSERT_TRUE(status);
  EXPECT_EQ((*status)["level"], 2);
  EXPECT_NE(
      (*status)["message"].get<std::string>().find("binary client messages are not supported"),
      std::string::npos);
  EXPECT_EQ(server.stats().client_errors, 3u);

  ASSERT_FALSE(ws.SendJson(Subscribe(4, kStreamChannel)));
  ASSERT_TRUE(WaitFor([&] { return server.Subscribed(kStreamChannel); }));
  server.Publish(kStreamChannel, FrameClass::kStream, 0, 5, "{}");
  const std::optional<Message> m = ws.Read();
  ASSERT_TRUE(m);
  const std::optional<MessageData> data = ParseMessageData(*m);
  ASSERT_TRUE(data);
  EXPECT_EQ(data->subscription, 4u);
  EXPECT_EQ(data->timestamp_ns, 5u);
}

TEST(DashboardServer, OversizeClientMessageClosesOnlyThatConnection) {
  RecordingHandler handler;
  Server server(TestConfig(), handler, TestInfo(), TestChannels());
  server.Start();
  WsClient big(server.port());
  WsClient other(server.port());
  ASSERT_TRUE(big.OpenFoxglove());
  ASSERT_TRUE(other.OpenFoxglove());
  ASSERT_FALSE(other.SendJson(Subscribe(1, kStreamChannel)));

  ASSERT_FALSE(big.Send(std::string(kMaxClientMessageBytes + 1, ' ')));
  EXPECT_FALSE(big.Read());
  EXPECT_NE(big.last_error(), net::error::timed_out);
  ASSERT_TRUE(WaitFor([&] { return server.stats().clients == 1; }));

  ASSERT_TRUE(WaitFor([&] { return server.Subscribed(kStreamChannel); }));
  server.Publish(kStreamChannel, FrameClass::kStream, 0, 9, "{}");
  const std::optional<Message> m = other.Read();
  ASSERT_TRUE(m);
  EXPECT_EQ(ParseMessageData(*m)->timestamp_ns, 9u);
}

// A client that never reads fills its TCP buffers and then its queue: it loses frames, counted,
// while another client on the same channel receives every one. When it reads again, it finds a
// warning and, of a state channel, the newest value.
TEST(DashboardServer, ClientThatNeverReadsLosesFramesAndOthersKeepReceiving) {
  RecordingHandler handler;
  ServerConfig config = TestConfig();
  config.queue = {1024 * 1024, 64 * 1024};  // 983040 bytes for data frames
  Server server(config, handler, TestInfo(), TestChannels());
  server.Start();
  WsClient stalled(server.port());
  WsClient reader(server.port());
  ASSERT_TRUE(stalled.OpenFoxglove());
  ASSERT_TRUE(reader.OpenFoxglove());
  ASSERT_FALSE(stalled.SendJson(Subscribe(1, kStreamChannel)));
  ASSERT_FALSE(stalled.SendJson(Subscribe(2, kStateChannel)));
  ASSERT_FALSE(reader.SendJson(Subscribe(3, kStreamChannel)));
  ASSERT_TRUE(WaitFor([&] { return server.Subscribed(kStateChannel); }));
  ASSERT_TRUE(WaitFor([&] { return server.stats().frames_sent == 4; }));  // both hellos

  // 100000-byte payloads: 9 frames fill the stalled client's data budget, leaving 82923 bytes
  // (983040 - 9 * 100013) that state frames can use.
  const std::string big(100'000, 'x');
  constexpr int kMaxFrames = 3000;
  constexpr int kAfterFirstDrop = 20;
  int published = 0;
  int after_drop = -1;
  while (published < kMaxFrames && after_drop < kAfterFirstDrop) {
    server.Publish(kStreamChannel, FrameClass::kStream, 0, published, big);
    const std::optional<Message> m = reader.Read();
    ASSERT_TRUE(m) << "frame " << published << ": " << reader.last_error().message();
    const std::optional<MessageData> data = ParseMessageData(*m);
    ASSERT_TRUE(data);
    ASSERT_EQ(data->timestamp_ns, static_cast<std::uint64_t>(published));
    ASSERT_EQ(data->subscription, 3u);
    ++published;
    if (after_drop >= 0) {
      ++after_drop;
    } else if (server.stats().frames_dropped > 0) {
      after_drop = 0;
    }
  }
  ASSERT_GE(after_drop, 0) << "no frame dropped for the stalled client after " << published;

  // The newest state wins: most of these replace the queued one, none is ever out of order.
  constexpr int kStates = 1000;
  for (int v = 0; v < kStates; ++v) {
    server.Publish(kStateChannel, FrameClass::kState, /*state_key=*/5, 1'000'000 + v,
                   Json({{"v", v}, {"pad", std::string(500, 'p')}}).dump());
  }

  int stream_frames = 0;
  int state_frames = 0;
  std::int64_t last_state = -1;
  bool warned = false;
  while (last_state != kStates - 1) {
    const std::optional<Message> m = stalled.Read();
    ASSERT_TRUE(m) << stalled.last_error().message() << " after " << state_frames << " states";
    if (m->text) {
      const Json j = Json::parse(m->data);
      if (j["op"] == "status" && j["level"] == 1) {
        warned = true;
        EXPECT_NE(j["message"].get<std::string>().find("not keeping up"), std::string::npos);
        EXPECT_NE(j["message"].get<std::string>().find("amdtdc/plant_output"), std::string::npos)
            << j;
      }
      continue;
    }
    const std::optional<MessageData> data = ParseMessageData(*m);
    ASSERT_TRUE(data);
    if (data->subscription == 1) {
      ++stream_frames;
      continue;
    }
    ASSERT_EQ(data->subscription, 2u);
    const std::int64_t v = Json::parse(data->payload)["v"].get<std::int64_t>();
    EXPECT_GT(v, last_state);
    last_state = v;
    ++state_frames;
  }
  EXPECT_TRUE(warned);
  EXPECT_LT(stream_frames, published);
  EXPECT_GT(state_frames, 0);
  EXPECT_LT(state_frames, kStates);
  const ServerStats stats = server.stats();
  EXPECT_GE(stats.frames_dropped, static_cast<std::uint64_t>(published - stream_frames) +
                                      static_cast<std::uint64_t>(kStates - state_frames));
}

// ---- Life cycle ------------------------------------------------------------------------------

TEST(DashboardServer, StopWithConnectedClientsReturnsPromptly) {
  RecordingHandler handler;
  auto server = std::make_unique<Server>(TestConfig(), handler, TestInfo(), TestChannels());
  server->Start();
  WsClient stalled(server->port());
  WsClient reader(server->port());
  ASSERT_TRUE(stalled.OpenFoxglove());
  ASSERT_TRUE(reader.OpenFoxglove());
  ASSERT_FALSE(stalled.SendJson(Subscribe(1, kStreamChannel)));
  ASSERT_TRUE(WaitFor([&] { return server->Subscribed(kStreamChannel); }));
  const std::string big(100'000, 'x');
  for (int i = 0; i < 200; ++i) server->Publish(kStreamChannel, FrameClass::kStream, 0, i, big);
  HttpClient idle(server->port());  // an idle keep-alive connection
  ASSERT_FALSE(idle.connect_error());

  const auto start = std::chrono::steady_clock::now();
  server->Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  server->Stop();  // idempotent
  EXPECT_FALSE(server->Subscribed(kStreamChannel));
  server->Publish(kStreamChannel, FrameClass::kStream, 0, 0, big);  // ignored
  EXPECT_FALSE(reader.Read());
  EXPECT_NE(reader.last_error(), net::error::timed_out);
  server.reset();
}

TEST(DashboardServer, StartNamesAnAddressInUse) {
  RecordingHandler handler;
  Server first(TestConfig(), handler, TestInfo(), TestChannels());
  first.Start();
  ServerConfig config = TestConfig();
  config.port = first.port();
  Server second(config, handler, TestInfo(), TestChannels());
  try {
    second.Start();
    FAIL() << "bound a port in use";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("127.0.0.1:" + std::to_string(first.port())), std::string::npos) << what;
    EXPECT_NE(what.find("address in use"), std::string::npos) << what;
  }
}

std::string ConstructionError(ServerConfig config) {
  RecordingHandler handler;
  try {
    Server server(std::move(config), handler, TestInfo(), TestChannels());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DashboardServer, BadConfigIsRefusedNamingTheField) {
  ServerConfig c = TestConfig();
  c.tls_cert = "cert.pem";
  EXPECT_NE(ConstructionError(c).find("tls_key"), std::string::npos) << ConstructionError(c);
  c = TestConfig();
  c.tls_key = "key.pem";
  EXPECT_NE(ConstructionError(c).find("tls_cert"), std::string::npos) << ConstructionError(c);
  c = TestConfig();
  c.io_threads = 0;
  EXPECT_NE(ConstructionError(c).find("io_threads = 0"), std::string::npos);
  c = TestConfig();
  c.host = "dashboard.local";
  EXPECT_NE(ConstructionError(c).find("host = \"dashboard.local\""), std::string::npos);
  c = TestConfig();
  c.queue.control_reserve_bytes = c.queue.max_bytes;
  EXPECT_NE(ConstructionError(c).find("control_reserve_bytes"), std::string::npos);
}

// ---- TLS -------------------------------------------------------------------------------------

class TempDir {
 public:
  TempDir()
      : path_(std::filesystem::temp_directory_path() /
              ("amdtdc_server_test_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

bool HaveOpenssl() { return std::system("which openssl > /dev/null 2>&1") == 0; }

TEST(DashboardServer, TlsFilesThatCannotBeLoadedAreNamed) {
  TempDir dir;
  const std::filesystem::path garbage = dir.path() / "garbage.pem";
  std::ofstream(garbage) << "not a certificate\n";
  RecordingHandler handler;
  const auto start_error = [&](const std::filesystem::path& cert,
                               const std::filesystem::path& key) {
    ServerConfig c = TestConfig();
    c.tls_cert = cert;
    c.tls_key = key;
    Server server(c, handler, TestInfo(), TestChannels());
    try {
      server.Start();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string missing = start_error(dir.path() / "none.pem", garbage);
  EXPECT_NE(missing.find("tls_cert = " + (dir.path() / "none.pem").string()), std::string::npos)
      << missing;
  const std::string bad = start_error(garbage, garbage);
  EXPECT_NE(bad.find("tls_cert = " + garbage.string()), std::string::npos) << bad;
  EXPECT_NE(bad.find("not a PEM certificate"), std::string::npos) << bad;
}

TEST(DashboardServer, TlsServesHttpsAndWss) {
  if (!HaveOpenssl()) GTEST_SKIP() << "no openssl command to make a throwaway certificate";
  TempDir dir;
  const std::filesystem::path cert = dir.path() / "cert.pem";
  const std::filesystem::path key = dir.path() / "key.pem";
  const std::string make_cert =
      "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 1 "
      "-subj /CN=localhost -keyout '" +
      key.string() + "' -out '" + cert.string() + "' > /dev/null 2>&1";
  ASSERT_EQ(std::system(make_cert.c_str()), 0) << make_cert;

  RecordingHandler handler;
  ServerConfig config = TestConfig();
  config.tls_cert = cert;
  config.tls_key = key;
  Server server(config, handler, TestInfo(), TestChannels());
  server.Start();

  ssl::context client_tls(ssl::context::tls_client);
  client_tls.load_verify_file(cert.string());  // the throwaway certificate is its own CA
  client_tls.set_verify_mode(ssl::verify_peer);

  HttpClient<TlsStream> https(server.port(), &client_tls);
  ASSERT_FALSE(https.connect_error()) << https.connect_error().message();
  error_code ec;
  const auto res = https.Get("/healthz", ec);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(res.result_int(), 200u);
  ASSERT_EQ(handler.requests().size(), 1u);
  EXPECT_TRUE(handler.requests()[0].tls);
  EXPECT_EQ(handler.requests()[0].Path(), "/healthz");

  WsClient<TlsStream> wss(server.port(), &client_tls);
  ASSERT_TRUE(wss.OpenFoxglove()) << wss.last_error().message();
  EXPECT_EQ(Str(wss.response()[http::field::sec_websocket_protocol]), kFoxglove);
  ASSERT_TRUE(handler.upgrades().size() == 1 && handler.upgrades()[0].tls);
  ASSERT_FALSE(wss.SendJson(Subscribe(8, kStreamChannel)));
  ASSERT_TRUE(WaitFor([&] { return server.Subscribed(kStreamChannel); }));
  server.Publish(kStreamChannel, FrameClass::kStream, 0, 42, R"({"tls":true})");
  const std::optional<Message> m = wss.Read();
  ASSERT_TRUE(m);
  const std::optional<MessageData> data = ParseMessageData(*m);
  ASSERT_TRUE(data);
  EXPECT_EQ(data->subscription, 8u);
  EXPECT_EQ(data->timestamp_ns, 42u);
}

}  // namespace
}  // namespace amdtdc::dashboard
