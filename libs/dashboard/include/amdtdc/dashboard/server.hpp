#pragma once

// The dashboard's network side: HTTP and WebSocket on one port (Boost.Beast, optionally TLS),
// speaking the Foxglove WebSocket protocol (foxglove.hpp) to every client. Beast stays inside
// src/server.cpp; this header shows none of it.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "amdtdc/dashboard/foxglove.hpp"
#include "amdtdc/dashboard/http.hpp"
#include "amdtdc/dashboard/send_queue.hpp"

namespace amdtdc::dashboard {

struct ServerConfig {
  std::string host = "127.0.0.1";  ///< address to listen on (IPv4 or IPv6 literal)
  std::uint16_t port = 8080;       ///< 0: any free port (see Server::port())
  /// TLS: both paths (PEM) or neither. Set: every connection is HTTPS / WSS.
  std::filesystem::path tls_cert;
  std::filesystem::path tls_key;
  SendQueueConfig queue;  ///< per client
  /// Threads running Beast's I/O (accept, read, write): never blocked by a handler.
  int io_threads = 1;
  /// Threads running HttpHandler::Handle (which may block).
  int handler_threads = 2;
  std::size_t max_clients = 64;  ///< WebSocket clients beyond this are refused (503)
  std::size_t max_request_body_bytes = 16 * 1024;  ///< larger HTTP bodies: 413
};

/// Counters of the server since Start(), for /healthz and the load benchmark.
struct ServerStats {
  std::size_t clients = 0;           ///< WebSocket clients connected now
  std::uint64_t connections = 0;     ///< WebSocket clients accepted in all
  std::uint64_t http_requests = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t frames_dropped = 0;  ///< lost to full client queues (all clients)
  std::uint64_t client_errors = 0;   ///< bad client messages answered with a status error
};

/// Serves one dashboard. Life cycle: construct → Start() → Publish/Broadcast from any thread →
/// Stop() (or the destructor).
///
/// - `GET` of any path without an upgrade, and every other HTTP request, goes to the handler.
/// - A WebSocket upgrade on any path that offers the subprotocol `foxglove.websocket.v1` is put
///   to HttpHandler::Upgrade; accepted, the server selects that subprotocol, sends serverInfo
///   and advertise (every channel), and then the client's subscribe / unsubscribe requests
///   (ParseClientMessage) decide which Publish() calls reach it. An upgrade not offering the
///   subprotocol gets 400 naming it.
/// - A bad client message, and any binary client frame (no clientPublish capability), gets a
///   status error naming what was wrong; the connection stays. Frames above
///   kMaxClientMessageBytes and protocol errors close only that connection. Nothing a client
///   does (not reading, disconnecting mid-frame) affects the others or blocks Publish().
class Server {
 public:
  /// `handler` must outlive the server. `channels` are advertised to every client.
  /// Throws amdtdc::InputError for a bad config (naming the field).
  Server(ServerConfig config, HttpHandler& handler, ServerInfo info,
         std::vector<Channel> channels);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds and starts serving. Throws amdtdc::InputError when the address cannot be bound
  /// (in use, not an address of this host) or the TLS files cannot be loaded, naming them.
  void Start();
  /// Closes every connection and joins the threads. Idempotent.
  void Stop();
  /// The port bound (after Start()).
  std::uint16_t port() const;

  /// Offers one message of `channel_id` to every client subscribed to it: a Message Data frame
  /// with that client's subscription id, `timestamp_ns` and `payload` (JSON text), queued as
  /// `kind` (stream or state, with `state_key`) in each client's SendQueue. Thread-safe, never
  /// blocks on a client. Unknown channel ids are ignored.
  void Publish(ChannelId channel_id, FrameClass kind, std::uint64_t state_key,
               std::uint64_t timestamp_ns, const std::string& payload);
  /// Sends a status message to every client (a control frame). Thread-safe.
  void Broadcast(const Status& status);
  /// True when at least one client is subscribed to the channel (lets the caller skip encoding).
  bool Subscribed(ChannelId channel_id) const;

  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amdtdc::dashboard
