// The dashboard's Boost.Beast side (server.hpp).
//
// Threads: `io_threads` run one io_context; every connection lives on its own strand (the
// executor of its socket), so its SendQueue, subscriptions and streams are touched only there.
// HttpHandler calls run on a separate thread pool and post their answer back to the strand.
// Publish() and Broadcast() come from other threads: they post to the clients' strands under the
// registry mutex, which Stop() takes to shut that door before the io_context goes away.
#include "amdtdc/dashboard/server.hpp"

#include <openssl/err.h>
#include <openssl/ssl.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <utility>
#include <variant>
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
using beast::error_code;

using PlainStream = beast::tcp_stream;
using TlsStream = beast::ssl_stream<beast::tcp_stream>;
using Request = http::request<http::string_body>;

template <class Stream>
inline constexpr bool kIsTls = std::is_same_v<Stream, TlsStream>;

constexpr const char* kServerName = "amdtdc-dashboard";
constexpr auto kTlsHandshakeTimeout = std::chrono::seconds(10);
constexpr auto kHttpIdleTimeout = std::chrono::seconds(30);  // keep-alive and slow requests
constexpr auto kLingerTimeout = std::chrono::seconds(2);
constexpr std::size_t kLingerMaxBytes = 1024 * 1024;
constexpr std::uint32_t kHeaderLimitBytes = 16 * 1024;
constexpr auto kWsHandshakeTimeout = std::chrono::seconds(10);
// Pings at half of it; a peer that answers nothing for this long is gone and frees its slot.
constexpr auto kWsIdleTimeout = std::chrono::seconds(30);
constexpr auto kAcceptRetry = std::chrono::milliseconds(100);

// Ends of a connection that need no log line: the peer left, timed out, or we closed it.
bool NormalClose(const error_code& ec) {
  return ec == websocket::error::closed || ec == net::error::eof ||
         ec == http::error::end_of_stream || ec == http::error::partial_message ||
         ec == net::error::operation_aborted || ec == net::error::connection_reset ||
         ec == net::error::broken_pipe || ec == net::error::not_connected ||
         ec == net::error::bad_descriptor || ec == beast::error::timeout ||
         ec == ssl::error::stream_truncated;
}

std::string ListenName(const ServerConfig& c) {
  const bool v6 = c.host.find(':') != std::string::npos;
  return "dashboard --listen " + (v6 ? "[" + c.host + "]" : c.host) + ":" + std::to_string(c.port);
}

std::string_view Std(beast::string_view s) { return {s.data(), s.size()}; }

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& ch : out) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return out;
}

class ClientBase;

/// What every connection shares: config, the handler, counters and the client registry.
struct Hub {
  struct Subscriber {
    std::weak_ptr<ClientBase> client;
    const ClientBase* raw = nullptr;
    SubscriptionId id = 0;
  };
  struct ChannelEntry {
    std::string topic;
    std::atomic<std::size_t> count{0};  ///< subscriptions, read without the mutex
    std::vector<Subscriber> subscribers;
  };

  Hub(ServerConfig c, HttpHandler& h) : config(std::move(c)), handler(h) {}

  bool ReserveClientSlot();
  void AddSubscriber(ChannelId channel, std::weak_ptr<ClientBase> client, const ClientBase* raw,
                     SubscriptionId id);
  void RemoveSubscriber(ChannelId channel, const ClientBase* raw);
  void AddClient(std::weak_ptr<ClientBase> client, const ClientBase* raw);
  void RemoveClient(const ClientBase* raw);
  void Publish(ChannelId channel_id, FrameClass kind, std::uint64_t state_key,
               std::uint64_t timestamp_ns, const std::string& payload);
  void Broadcast(const std::string& control_text);
  void MarkStopped();

  const ServerConfig config;
  HttpHandler& handler;
  std::string server_info_text;
  std::string advertise_text;
  std::set<ChannelId> advertised;
  ssl::context* tls = nullptr;
  net::thread_pool* pool = nullptr;

  std::atomic<std::size_t> clients{0};
  std::atomic<std::uint64_t> connections{0};
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> bytes_sent{0};
  std::atomic<std::uint64_t> frames_dropped{0};
  std::atomic<std::uint64_t> client_errors{0};

  std::mutex mu;
  bool stopped = false;                                                   // guarded by mu
  std::map<const ClientBase*, std::weak_ptr<ClientBase>> clients_by_ptr;  // guarded by mu
  std::map<ChannelId, ChannelEntry> channels;  // keys fixed at construction; lists guarded by mu
};

// ---- WebSocket clients -----------------------------------------------------------------------

/// The stream-independent half of a WebSocket client: its queue, subscriptions and protocol.
/// Everything but the two atomics runs on the client's strand.
class ClientBase : public std::enable_shared_from_this<ClientBase> {
 public:
  ClientBase(Hub& hub, net::any_io_executor executor, std::string peer)
      : hub_(hub),
        executor_(std::move(executor)),
        peer_(std::move(peer)),
        queue_(hub.config.queue) {}
  // The slot was reserved before construction; a client torn down by Stop() never reached
  // Closed(). Touches only atomics: the last owner may be any thread.
  virtual ~ClientBase() {
    if (slot_held_) hub_.clients.fetch_sub(1);
  }
  ClientBase(const ClientBase&) = delete;
  ClientBase& operator=(const ClientBase&) = delete;

  const net::any_io_executor& executor() const { return executor_; }

  void Enqueue(Frame frame);
  void DeliverData(ChannelId channel, SubscriptionId subscription, FrameClass kind,
                   std::uint64_t state_key, std::uint64_t timestamp_ns,
                   const std::shared_ptr<const std::string>& payload);

  /// Bytes posted by Publish() and not yet queued: bounds what a busy strand can pile up.
  std::atomic<std::size_t> backlog_bytes{0};
  /// Frames Publish() dropped because the backlog was full; folded into the warning.
  std::atomic<std::uint64_t> backlog_drops{0};

 protected:
  void Opened();
  void OnMessage(bool text, std::string_view data);
  void WriteDone(const error_code& ec, std::size_t bytes);
  void Closed(const error_code& ec, const char* what);
  void LogOnce(const error_code& ec, const char* what);
  void ReleaseSlot() {
    if (std::exchange(slot_held_, false)) hub_.clients.fetch_sub(1);
  }

  virtual void StartWrite(const Frame& frame) = 0;
  virtual void Shutdown() = 0;

  Hub& hub_;
  Frame writing_frame_;  ///< owned here while its async write is in flight

 private:
  void Pump();
  void PushCounted(Frame frame);
  void WarnIfDropping();
  std::string LagMessage() const;
  void SendError(std::string message);

  net::any_io_executor executor_;
  std::string peer_;
  SendQueue queue_;
  std::map<SubscriptionId, ChannelId> subscriptions_;
  std::uint64_t backlog_lost_ = 0;
  bool backlog_episode_ = false;
  bool open_ = false;
  bool writing_ = false;
  bool logged_ = false;
  bool slot_held_ = true;
};

void ClientBase::Opened() {
  open_ = true;
  hub_.connections.fetch_add(1);
  hub_.AddClient(weak_from_this(), this);
  Enqueue(Frame::Control(hub_.server_info_text));
  Enqueue(Frame::Control(hub_.advertise_text));
}

void ClientBase::Enqueue(Frame frame) {
  if (!open_) return;
  PushCounted(std::move(frame));
  WarnIfDropping();
  Pump();
}

void ClientBase::PushCounted(Frame frame) {
  const std::uint64_t lost_before = queue_.total_dropped().frames;
  queue_.Push(std::move(frame));
  hub_.frames_dropped.fetch_add(queue_.total_dropped().frames - lost_before);
}

void ClientBase::WarnIfDropping() {
  bool warn = queue_.TakeWarning();
  if (const std::uint64_t n = backlog_drops.exchange(0); n > 0) {
    backlog_lost_ += n;
    warn = warn || !std::exchange(backlog_episode_, true);
  }
  if (warn) PushCounted(Frame::Control(EncodeStatus({StatusLevel::kWarning, LagMessage(), {}})));
}

std::string ClientBase::LagMessage() const {
  const DropStats total = queue_.total_dropped();
  std::string out =
      "this client is not keeping up: " + std::to_string(total.frames + backlog_lost_) +
      " frames dropped since it connected (";
  bool first = true;
  for (const auto& [channel, stats] : queue_.dropped_by_channel()) {
    const auto it = hub_.channels.find(channel);
    const std::string name = channel == kControlChannel  ? "status messages"
                             : it == hub_.channels.end() ? "channel " + std::to_string(channel)
                                                         : it->second.topic;
    out += (first ? "" : ", ") + name + ": " + std::to_string(stats.frames);
    if (stats.replaced > 0) out += " of which " + std::to_string(stats.replaced) + " superseded";
    first = false;
  }
  if (backlog_lost_ > 0) {
    out += std::string(first ? "" : ", ") + "before queueing: " + std::to_string(backlog_lost_);
  }
  return out + "); state channels keep their newest value; subscribe to fewer channels or " +
         "close other dashboards on a slow link";
}

void ClientBase::DeliverData(ChannelId channel, SubscriptionId subscription, FrameClass kind,
                             std::uint64_t state_key, std::uint64_t timestamp_ns,
                             const std::shared_ptr<const std::string>& payload) {
  backlog_bytes.fetch_sub(payload->size());
  if (!open_) return;
  // An unsubscribe may have overtaken this frame on the strand.
  const auto it = subscriptions_.find(subscription);
  if (it == subscriptions_.end() || it->second != channel) return;
  std::string bytes = EncodeMessageData(subscription, timestamp_ns, *payload);
  Enqueue(kind == FrameClass::kState ? Frame::State(channel, state_key, std::move(bytes))
                                     : Frame::Stream(channel, std::move(bytes)));
}

void ClientBase::Pump() {
  if (writing_ || !open_) return;
  std::optional<Frame> next = queue_.Pop();
  if (!next) {
    backlog_episode_ = false;
    return;
  }
  writing_ = true;
  writing_frame_ = std::move(*next);
  StartWrite(writing_frame_);
}

void ClientBase::WriteDone(const error_code& ec, std::size_t bytes) {
  writing_ = false;
  if (ec) {
    Closed(ec, "write");
    return;
  }
  hub_.frames_sent.fetch_add(1);
  hub_.bytes_sent.fetch_add(bytes);
  Pump();
}

void ClientBase::SendError(std::string message) {
  hub_.client_errors.fetch_add(1);
  Enqueue(Frame::Control(EncodeStatus({StatusLevel::kError, std::move(message), {}})));
}

void ClientBase::OnMessage(bool text, std::string_view data) {
  if (!open_) return;
  if (!text) {
    SendError(
        "binary client messages are not supported (this server declares no clientPublish "
        "capability); send subscribe / unsubscribe as JSON text");
    return;
  }
  ParseResult parsed = ParseClientMessage(data, hub_.advertised, subscriptions_);
  if (!parsed.ok()) {
    SendError(std::move(parsed.error));
    return;
  }
  if (const auto* sub = std::get_if<SubscribeRequest>(&*parsed.request)) {
    for (const Subscription& s : sub->subscriptions) {
      subscriptions_.emplace(s.id, s.channel_id);
      hub_.AddSubscriber(s.channel_id, weak_from_this(), this, s.id);
    }
  } else if (const auto* unsub = std::get_if<UnsubscribeRequest>(&*parsed.request)) {
    for (SubscriptionId id : unsub->subscription_ids) {
      const auto it = subscriptions_.find(id);
      if (it == subscriptions_.end()) continue;
      hub_.RemoveSubscriber(it->second, this);
      subscriptions_.erase(it);
    }
  }
}

void ClientBase::Closed(const error_code& ec, const char* what) {
  LogOnce(ec, what);
  Shutdown();  // cancels the other direction's pending operation
  if (!std::exchange(open_, false)) {
    ReleaseSlot();
    return;
  }
  for (const auto& [id, channel] : subscriptions_) hub_.RemoveSubscriber(channel, this);
  subscriptions_.clear();
  hub_.RemoveClient(this);
  ReleaseSlot();
}

void ClientBase::LogOnce(const error_code& ec, const char* what) {
  if (NormalClose(ec) || std::exchange(logged_, true)) return;
  spdlog::warn("dashboard: WebSocket client {}: {} failed: {}; closing it", peer_, what,
               ec.message());
}

template <class Stream>
class WsSession final : public ClientBase {
 public:
  WsSession(Hub& hub, Stream&& stream, std::string peer)
      : ClientBase(hub, stream.get_executor(), std::move(peer)), ws_(std::move(stream)) {}

  void Run(Request request) {
    ws_.set_option(websocket::stream_base::timeout{kWsHandshakeTimeout, kWsIdleTimeout, true});
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::server, kServerName);
      res.set(http::field::sec_websocket_protocol, std::string(kFoxgloveSubprotocol));
    }));
    ws_.read_message_max(kMaxClientMessageBytes);
    ws_.async_accept(request, [self = Self()](const error_code& ec) { self->OnAccept(ec); });
  }

 private:
  std::shared_ptr<WsSession> Self() {
    return std::static_pointer_cast<WsSession>(shared_from_this());
  }

  void OnAccept(const error_code& ec) {
    if (ec) {
      Closed(ec, "handshake");
      return;
    }
    Opened();
    Read();
  }

  void Read() {
    ws_.async_read(in_, [self = Self()](const error_code& ec, std::size_t) { self->OnRead(ec); });
  }

  void OnRead(const error_code& ec) {
    if (ec) {
      Closed(ec, "read");
      return;
    }
    const std::string data = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    OnMessage(ws_.got_text(), data);
    Read();
  }

  void StartWrite(const Frame& frame) override {
    ws_.binary(frame.binary);
    ws_.async_write(net::buffer(frame.bytes), [self = Self()](const error_code& ec, std::size_t n) {
      self->WriteDone(ec, n);
    });
  }

  void Shutdown() override { beast::get_lowest_layer(ws_).close(); }

  websocket::stream<Stream> ws_;
  beast::flat_buffer in_;
};

// ---- HTTP ------------------------------------------------------------------------------------

HttpRequest ToRequest(const Request& req, const std::string& peer, bool tls) {
  HttpRequest r;
  r.method = std::string(Std(req.method_string()));
  r.target = std::string(Std(req.target()));
  for (const auto& field : req) {
    const std::string name = Lower(Std(field.name_string()));
    const std::string value(Std(field.value()));
    if (auto [it, added] = r.headers.try_emplace(name, value); !added) {
      it->second += (name == "cookie" ? "; " : ", ") + value;
    }
  }
  r.body = req.body();
  r.peer_address = peer;
  r.tls = tls;
  r.websocket_upgrade = websocket::is_upgrade(req);
  return r;
}

bool OffersFoxglove(const Request& req) {
  const auto [first, last] = req.equal_range(http::field::sec_websocket_protocol);
  for (auto field = first; field != last; ++field) {
    std::string_view rest = Std(field->value());
    while (!rest.empty()) {
      const auto comma = rest.find(',');
      std::string_view token = rest.substr(0, comma);
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
      while (!token.empty() && (token.front() == ' ' || token.front() == '\t'))
        token.remove_prefix(1);
      while (!token.empty() && (token.back() == ' ' || token.back() == '\t'))
        token.remove_suffix(1);
      if (token == kFoxgloveSubprotocol) return true;
    }
  }
  return false;
}

// Header fields the server owns: the handler's copies would break the message framing.
bool ServerOwned(const std::string& name) {
  const std::string n = Lower(name);
  return n == "content-length" || n == "transfer-encoding" || n == "connection" ||
         n == "content-type" || n == "server";
}

bool SafeHeader(const std::string& name, const std::string& value) {
  const auto bad = [](char c) { return c == '\r' || c == '\n' || c == '\0'; };
  return !name.empty() && std::none_of(name.begin(), name.end(), bad) &&
         std::none_of(value.begin(), value.end(), bad);
}

HttpResponse CallHandle(HttpHandler& handler, const HttpRequest& request) {
  try {
    return handler.Handle(request);
  } catch (const std::exception& e) {
    spdlog::error("dashboard: handler failed on {} {}: {}", request.method, request.target,
                  e.what());
  } catch (...) {
    spdlog::error("dashboard: handler failed on {} {}", request.method, request.target);
  }
  return HttpResponse::Error(500, "internal error in the dashboard's request handler");
}

std::optional<HttpResponse> CallUpgrade(HttpHandler& handler, const HttpRequest& request) {
  try {
    return handler.Upgrade(request);
  } catch (const std::exception& e) {
    spdlog::error("dashboard: upgrade check failed on {}: {}", request.target, e.what());
  } catch (...) {
    spdlog::error("dashboard: upgrade check failed on {}", request.target);
  }
  return HttpResponse::Error(500, "internal error in the dashboard's upgrade check");
}

/// One HTTP connection: reads requests, hands them to the handler pool, writes the answers, and
/// turns into a WsSession on an accepted upgrade.
template <class Stream>
class HttpSession : public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  HttpSession(Hub& hub, Stream&& stream, std::string peer)
      : hub_(hub), stream_(std::move(stream)), peer_(std::move(peer)) {}

  void Run() {
    if constexpr (kIsTls<Stream>) {
      beast::get_lowest_layer(stream_).expires_after(kTlsHandshakeTimeout);
      stream_.async_handshake(ssl::stream_base::server,
                              [self = this->shared_from_this()](const error_code& ec) {
                                if (ec) return self->LogOnce(ec, "TLS handshake");
                                self->ReadRequest();
                              });
    } else {
      ReadRequest();
    }
  }

 private:
  void ReadRequest() {
    parser_.emplace();
    parser_->body_limit(hub_.config.max_request_body_bytes);
    parser_->header_limit(kHeaderLimitBytes);
    beast::get_lowest_layer(stream_).expires_after(kHttpIdleTimeout);
    http::async_read(
        stream_, buffer_, *parser_,
        [self = this->shared_from_this()](const error_code& ec, std::size_t) { self->OnRead(ec); });
  }

  void OnRead(const error_code& ec) {
    if (ec == http::error::end_of_stream) return Close();
    const unsigned version = parser_->get().version();
    if (ec == http::error::body_limit) {
      return Respond(
          HttpResponse::Error(413, "request body larger than " +
                                       std::to_string(hub_.config.max_request_body_bytes) +
                                       " bytes (max_request_body_bytes)"),
          version, false);
    }
    if (ec == http::error::header_limit) {
      return Respond(HttpResponse::Error(431, "request header larger than " +
                                                  std::to_string(kHeaderLimitBytes) + " bytes"),
                     version, false);
    }
    if (ec && ec.category() == http::make_error_code(http::error::bad_target).category() &&
        ec != http::error::partial_message) {
      return Respond(HttpResponse::Error(400, "malformed HTTP request: " + ec.message()), version,
                     false);
    }
    if (ec) return LogOnce(ec, "read");

    Request req = parser_->release();
    hub_.http_requests.fetch_add(1);
    HttpRequest request = ToRequest(req, peer_, kIsTls<Stream>);
    if (request.websocket_upgrade) return StartUpgrade(std::move(req), std::move(request));
    const bool keep_alive = req.keep_alive();
    net::post(*hub_.pool, [self = this->shared_from_this(), ex = stream_.get_executor(),
                           request = std::move(request), version = req.version(), keep_alive] {
      HttpResponse response = CallHandle(self->hub_.handler, request);
      net::post(ex, [self, response = std::move(response), version, keep_alive] {
        self->Respond(response, version, keep_alive);
      });
    });
  }

  void StartUpgrade(Request req, HttpRequest request) {
    if (!OffersFoxglove(req)) {
      return Respond(HttpResponse::Error(400, "a WebSocket upgrade must offer the subprotocol " +
                                                  std::string(kFoxgloveSubprotocol) +
                                                  " in Sec-WebSocket-Protocol"),
                     req.version(), false);
    }
    auto shared_req = std::make_shared<Request>(std::move(req));
    net::post(*hub_.pool, [self = this->shared_from_this(), ex = stream_.get_executor(), shared_req,
                           request = std::move(request)] {
      std::optional<HttpResponse> refusal = CallUpgrade(self->hub_.handler, request);
      net::post(ex, [self, shared_req, refusal = std::move(refusal)] {
        self->FinishUpgrade(std::move(*shared_req), refusal);
      });
    });
  }

  void FinishUpgrade(Request req, const std::optional<HttpResponse>& refusal) {
    if (refusal) return Respond(*refusal, req.version(), false);
    if (!hub_.ReserveClientSlot()) {
      HttpResponse busy = HttpResponse::Error(
          503,
          "too many dashboard clients (max_clients = " + std::to_string(hub_.config.max_clients) +
              "); close another dashboard or raise max_clients");
      busy.headers.emplace_back("Retry-After", "5");
      return Respond(busy, req.version(), false);
    }
    // The WebSocket stream runs its own timeouts.
    beast::get_lowest_layer(stream_).expires_never();
    std::make_shared<WsSession<Stream>>(hub_, std::move(stream_), peer_)->Run(std::move(req));
  }

  void Respond(const HttpResponse& r, unsigned version, bool keep_alive) {
    res_ = {};
    res_.version(version);
    res_.result(r.status >= 100 && r.status <= 999 ? static_cast<unsigned>(r.status) : 500u);
    res_.set(http::field::server, kServerName);
    if (!r.content_type.empty()) res_.set(http::field::content_type, r.content_type);
    for (const auto& [name, value] : r.headers) {
      if (SafeHeader(name, value) && !ServerOwned(name)) res_.insert(name, value);
    }
    res_.keep_alive(keep_alive);
    res_.body() = r.body;
    res_.prepare_payload();
    beast::get_lowest_layer(stream_).expires_after(kHttpIdleTimeout);
    http::async_write(
        stream_, res_,
        [self = this->shared_from_this(), keep_alive](const error_code& ec, std::size_t) {
          if (ec) return self->LogOnce(ec, "write");
          if (keep_alive) return self->ReadRequest();
          self->Close();
        });
  }

  // Closing right after a response with unread request bytes would make the kernel send a
  // reset, which can destroy the response before the client reads it (a 413 above all). So:
  // stop sending, read what the client still sends for a short while, then close.
  void Close() {
    auto& lowest = beast::get_lowest_layer(stream_);
    lowest.expires_after(kLingerTimeout);
    if constexpr (kIsTls<Stream>) {
      stream_.async_shutdown([self = this->shared_from_this()](const error_code&) {
        beast::get_lowest_layer(self->stream_).close();
      });
    } else {
      error_code ignored;
      lowest.socket().shutdown(tcp::socket::shutdown_send, ignored);
      Drain();
    }
  }

  void Drain() {
    beast::get_lowest_layer(stream_).async_read_some(
        net::buffer(scratch_),
        [self = this->shared_from_this()](const error_code& ec, std::size_t n) {
          self->drained_ += n;
          if (ec || self->drained_ > kLingerMaxBytes) {
            beast::get_lowest_layer(self->stream_).close();
            return;
          }
          self->Drain();
        });
  }

  void LogOnce(const error_code& ec, const char* what) {
    if (NormalClose(ec) || std::exchange(logged_, true)) return;
    spdlog::warn("dashboard: HTTP client {}: {} failed: {}", peer_, what, ec.message());
  }

  Hub& hub_;
  Stream stream_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  http::response<http::string_body> res_;
  std::array<char, 4096> scratch_{};
  std::size_t drained_ = 0;
  bool logged_ = false;
};

// ---- Hub -------------------------------------------------------------------------------------

bool Hub::ReserveClientSlot() {
  std::size_t n = clients.load();
  do {
    if (n >= config.max_clients) return false;
  } while (!clients.compare_exchange_weak(n, n + 1));
  return true;
}

void Hub::AddSubscriber(ChannelId channel, std::weak_ptr<ClientBase> client, const ClientBase* raw,
                        SubscriptionId id) {
  const std::lock_guard lock(mu);
  if (stopped) return;
  ChannelEntry& entry = channels.at(channel);  // ParseClientMessage checked it is advertised
  entry.subscribers.push_back({std::move(client), raw, id});
  entry.count.fetch_add(1);
}

void Hub::RemoveSubscriber(ChannelId channel, const ClientBase* raw) {
  const std::lock_guard lock(mu);
  if (stopped) return;
  ChannelEntry& entry = channels.at(channel);
  const std::size_t removed =
      std::erase_if(entry.subscribers, [raw](const Subscriber& s) { return s.raw == raw; });
  entry.count.fetch_sub(removed);
}

void Hub::AddClient(std::weak_ptr<ClientBase> client, const ClientBase* raw) {
  const std::lock_guard lock(mu);
  if (!stopped) clients_by_ptr.emplace(raw, std::move(client));
}

void Hub::RemoveClient(const ClientBase* raw) {
  const std::lock_guard lock(mu);
  clients_by_ptr.erase(raw);
}

void Hub::Publish(ChannelId channel_id, FrameClass kind, std::uint64_t state_key,
                  std::uint64_t timestamp_ns, const std::string& payload) {
  const auto entry = channels.find(channel_id);
  if (entry == channels.end() || entry->second.count.load() == 0) return;
  const auto shared = std::make_shared<const std::string>(payload);
  const std::size_t limit = config.queue.max_bytes;
  const std::lock_guard lock(mu);
  if (stopped) return;
  for (const Subscriber& s : entry->second.subscribers) {
    std::shared_ptr<ClientBase> client = s.client.lock();
    if (!client) continue;
    if (client->backlog_bytes.fetch_add(payload.size()) + payload.size() > limit) {
      client->backlog_bytes.fetch_sub(payload.size());
      client->backlog_drops.fetch_add(1);
      frames_dropped.fetch_add(1);
      continue;
    }
    net::post(client->executor(),
              [client, channel_id, id = s.id, kind, state_key, timestamp_ns, shared] {
                client->DeliverData(channel_id, id, kind, state_key, timestamp_ns, shared);
              });
  }
}

void Hub::Broadcast(const std::string& control_text) {
  const std::lock_guard lock(mu);
  if (stopped) return;
  for (const auto& [raw, weak] : clients_by_ptr) {
    if (std::shared_ptr<ClientBase> client = weak.lock()) {
      net::post(client->executor(),
                [client, control_text] { client->Enqueue(Frame::Control(control_text)); });
    }
  }
}

void Hub::MarkStopped() {
  const std::lock_guard lock(mu);
  stopped = true;
  clients_by_ptr.clear();
  for (auto& [id, entry] : channels) {
    entry.subscribers.clear();
    entry.count.store(0);
  }
}

// ---- Start-up --------------------------------------------------------------------------------

void CheckReadable(const std::filesystem::path& path, const char* field) {
  std::ifstream in(path);
  if (!in) {
    throw InputError("dashboard " + std::string(field) + " = " + path.string() +
                     ": cannot be read (" + std::strerror(errno) + ")");
  }
}

void LoadTls(ssl::context& ctx, const std::filesystem::path& cert,
             const std::filesystem::path& key) {
  CheckReadable(cert, "tls_cert");
  CheckReadable(key, "tls_key");
  ctx.set_options(ssl::context::default_workarounds | ssl::context::no_sslv2 |
                  ssl::context::no_sslv3 | ssl::context::no_tlsv1 | ssl::context::no_tlsv1_1 |
                  ssl::context::single_dh_use);
  error_code ec;
  ctx.use_certificate_chain_file(cert.string(), ec);
  if (ec) {
    ERR_clear_error();
    throw InputError("dashboard tls_cert = " + cert.string() + ": not a PEM certificate chain (" +
                     ec.message() + ")");
  }
  ctx.use_private_key_file(key.string(), ssl::context::pem, ec);
  if (ec) {
    ERR_clear_error();
    throw InputError("dashboard tls_key = " + key.string() + ": not a PEM private key (" +
                     ec.message() + ")");
  }
  if (SSL_CTX_check_private_key(ctx.native_handle()) != 1) {
    ERR_clear_error();
    throw InputError("dashboard tls_key = " + key.string() +
                     " does not belong to the certificate in tls_cert = " + cert.string());
  }
}

std::string BindError(const ServerConfig& c, const error_code& ec) {
  const std::string where = ListenName(c);
  if (ec == net::error::address_in_use) {
    return where +
           ": address in use (another dashboard? pick another port with --listen HOST:PORT)";
  }
  if (ec == boost::system::errc::address_not_available) {
    return where +
           ": not an address of this host (use 127.0.0.1, 0.0.0.0 or an address of one "
           "of its interfaces)";
  }
  if (ec == net::error::access_denied) {
    return where + ": permission denied (ports below 1024 need privileges; pick one above 1023)";
  }
  return where + ": cannot listen (" + ec.message() + ")";
}

std::string PeerOf(const tcp::socket& socket) {
  error_code ec;
  const tcp::endpoint ep = socket.remote_endpoint(ec);
  return ec ? std::string("unknown peer") : ep.address().to_string();
}

}  // namespace

struct Server::Impl {
  Impl(ServerConfig config, HttpHandler& handler) : hub(std::move(config), handler) {}

  void Accept();
  void OnAccept(const error_code& ec, tcp::socket socket);
  void RunIo();

  // Declaration order is destruction order reversed: sessions die with the io_context and still
  // use the hub and the TLS context then.
  Hub hub;
  net::ip::address address;
  std::optional<ssl::context> tls;
  std::optional<net::io_context> ioc;
  std::optional<tcp::acceptor> acceptor;
  std::optional<net::steady_timer> accept_retry;
  std::unique_ptr<net::thread_pool> pool;
  std::vector<std::thread> io_threads;
  std::uint16_t port = 0;
  bool accept_error_logged = false;
  std::mutex life_mu;  // Start / Stop
  bool started = false;
  bool stopped = false;
};

void Server::Impl::Accept() {
  acceptor->async_accept(net::make_strand(*ioc), [this](const error_code& ec, tcp::socket s) {
    OnAccept(ec, std::move(s));
  });
}

void Server::Impl::OnAccept(const error_code& ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted) return;
  if (ec) {
    // Out of file descriptors and the like: retry shortly instead of spinning.
    if (!std::exchange(accept_error_logged, true)) {
      spdlog::warn("dashboard: accepting a connection failed: {}; retrying", ec.message());
    }
    accept_retry->expires_after(kAcceptRetry);
    accept_retry->async_wait([this](const error_code& wait_ec) {
      if (!wait_ec) Accept();
    });
    return;
  }
  accept_error_logged = false;
  std::string peer = PeerOf(socket);
  if (tls) {
    std::make_shared<HttpSession<TlsStream>>(hub, TlsStream(std::move(socket), *tls),
                                             std::move(peer))
        ->Run();
  } else {
    std::make_shared<HttpSession<PlainStream>>(hub, PlainStream(std::move(socket)), std::move(peer))
        ->Run();
  }
  Accept();
}

void Server::Impl::RunIo() {
  for (;;) {
    try {
      ioc->run();
      return;
    } catch (const std::exception& e) {
      spdlog::error("dashboard: I/O thread caught: {}", e.what());
    } catch (...) {
      spdlog::error("dashboard: I/O thread caught an unknown exception");
    }
  }
}

Server::Server(ServerConfig config, HttpHandler& handler, ServerInfo info,
               std::vector<Channel> channels) {
  if (config.tls_cert.empty() != config.tls_key.empty()) {
    const bool cert = !config.tls_cert.empty();
    throw InputError(std::string("dashboard: ") + (cert ? "tls_cert" : "tls_key") + " = " +
                     (cert ? config.tls_cert : config.tls_key).string() + " is set but " +
                     (cert ? "tls_key" : "tls_cert") +
                     " is empty; give both PEM files (HTTPS and WSS) or neither");
  }
  for (const auto& [name, value] : {std::pair{"io_threads", config.io_threads},
                                    std::pair{"handler_threads", config.handler_threads}}) {
    if (value < 1) {
      throw InputError("dashboard: " + std::string(name) + " = " + std::to_string(value) +
                       " must be >= 1");
    }
  }
  if (config.max_clients < 1) {
    throw InputError("dashboard: max_clients = 0 must be >= 1");
  }
  SendQueue check(config.queue);  // throws InputError naming the queue's field
  error_code ec;
  const net::ip::address address = net::ip::make_address(config.host, ec);
  if (ec) {
    throw InputError("dashboard: host = \"" + config.host +
                     "\" is not an IPv4 or IPv6 address (e.g. 127.0.0.1, 0.0.0.0, ::1)");
  }

  impl_ = std::make_unique<Impl>(std::move(config), handler);
  impl_->address = address;
  Hub& hub = impl_->hub;
  for (const Channel& c : channels) {
    if (c.id == kControlChannel) {
      throw InputError("dashboard: channel \"" + c.topic + "\" has id " + std::to_string(c.id) +
                       ", which is reserved; pick a smaller id");
    }
    const auto [it, added] = hub.channels.try_emplace(c.id);
    if (!added) {
      throw InputError("dashboard: channel id " + std::to_string(c.id) + " is used by both \"" +
                       it->second.topic + "\" and \"" + c.topic +
                       "\"; every channel needs its own id");
    }
    it->second.topic = c.topic;
    hub.advertised.insert(c.id);
  }
  hub.server_info_text = EncodeServerInfo(info);
  hub.advertise_text = EncodeAdvertise(channels);
}

Server::~Server() { Stop(); }

void Server::Start() {
  Impl& m = *impl_;
  const std::lock_guard lock(m.life_mu);
  if (m.started || m.stopped) {
    throw std::logic_error("dashboard: Server::Start() after Start() or Stop(); make a new Server");
  }
  m.started = true;
  const ServerConfig& c = m.hub.config;
  if (!c.tls_cert.empty()) {
    m.tls.emplace(ssl::context::tls_server);
    LoadTls(*m.tls, c.tls_cert, c.tls_key);
    m.hub.tls = &*m.tls;
  }
  m.ioc.emplace(c.io_threads);
  m.acceptor.emplace(net::make_strand(*m.ioc));
  const tcp::endpoint endpoint(m.address, c.port);
  error_code ec;
  m.acceptor->open(endpoint.protocol(), ec);
  if (!ec) m.acceptor->set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) m.acceptor->bind(endpoint, ec);
  if (!ec) m.acceptor->listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    m.acceptor.reset();
    m.ioc.reset();
    throw InputError(BindError(c, ec));
  }
  m.port = m.acceptor->local_endpoint().port();
  m.accept_retry.emplace(m.acceptor->get_executor());
  m.pool = std::make_unique<net::thread_pool>(static_cast<std::size_t>(c.handler_threads));
  m.hub.pool = m.pool.get();
  m.Accept();
  for (int i = 0; i < c.io_threads; ++i) m.io_threads.emplace_back([&m] { m.RunIo(); });
}

void Server::Stop() {
  Impl& m = *impl_;
  const std::lock_guard lock(m.life_mu);
  if (std::exchange(m.stopped, true)) return;
  m.hub.MarkStopped();  // from here on Publish and Broadcast post nothing
  if (m.ioc) m.ioc->stop();
  for (std::thread& t : m.io_threads) t.join();
  m.io_threads.clear();
  // Handle() calls running now finish (they may take seconds); queued ones are dropped.
  if (m.pool) {
    m.pool->stop();
    m.pool->join();
    m.pool.reset();
  }
  m.hub.pool = nullptr;
  m.accept_retry.reset();
  m.acceptor.reset();
  m.ioc.reset();  // destroys the pending handlers, hence the sessions, closing their sockets
}

std::uint16_t Server::port() const { return impl_->port; }

void Server::Publish(ChannelId channel_id, FrameClass kind, std::uint64_t state_key,
                     std::uint64_t timestamp_ns, const std::string& payload) {
  impl_->hub.Publish(channel_id, kind, state_key, timestamp_ns, payload);
}

void Server::Broadcast(const Status& status) { impl_->hub.Broadcast(EncodeStatus(status)); }

bool Server::Subscribed(ChannelId channel_id) const {
  const auto it = impl_->hub.channels.find(channel_id);
  return it != impl_->hub.channels.end() && it->second.count.load() > 0;
}

ServerStats Server::stats() const {
  const Hub& hub = impl_->hub;
  ServerStats s;
  s.clients = hub.clients.load();
  s.connections = hub.connections.load();
  s.http_requests = hub.http_requests.load();
  s.frames_sent = hub.frames_sent.load();
  s.bytes_sent = hub.bytes_sent.load();
  s.frames_dropped = hub.frames_dropped.load();
  s.client_errors = hub.client_errors.load();
  return s;
}

}  // namespace amdtdc::dashboard
