#pragma once

// The plain HTTP request and response the dashboard's server (Boost.Beast, server.hpp) hands to
// its request logic (http_api.hpp) and back. No networking here, so the logic is tested without
// sockets.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace amdtdc::dashboard {

struct HttpRequest {
  std::string method;  ///< "GET", "POST", ... as received
  std::string target;  ///< path and query as received, e.g. "/api/ctl" or "/healthz?x=1"
  /// Header fields, names lower-cased; a repeated field's values joined by ", " (cookies: "; ").
  std::map<std::string, std::string> headers;
  std::string body;
  std::string peer_address;  ///< the client's IP address, e.g. "127.0.0.1" or "::1"
  bool tls = false;          ///< received over TLS
  bool websocket_upgrade = false;  ///< a WebSocket upgrade request (see HttpHandler::Upgrade)

  /// The header's value, or "" when absent. `name` lower-case.
  const std::string& Header(const std::string& name) const;
  /// The path of the target without its query.
  std::string Path() const;
  /// The value of cookie `name`, if the request carries it.
  std::optional<std::string> Cookie(const std::string& name) const;
  /// The peer is this host (127.0.0.0/8, ::1, or IPv4-mapped loopback).
  bool FromLoopback() const;
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  /// Extra header fields (e.g. Set-Cookie, Retry-After, Cache-Control), in order.
  std::vector<std::pair<std::string, std::string>> headers;

  /// A JSON error body `{"error": message}` with this status.
  static HttpResponse Error(int status, const std::string& message);
  /// A JSON body (already serialised) with this status.
  static HttpResponse Json(int status, std::string json_text);
};

/// What the server asks of the request logic. Handle() may block (e.g. /api/ctl waits for the
/// supervisor for up to a few seconds): the server calls it off its I/O threads. Both methods are
/// called from several threads at once and must be thread-safe.
class HttpHandler {
 public:
  virtual ~HttpHandler() = default;
  /// Answers a request that is not a WebSocket upgrade.
  virtual HttpResponse Handle(const HttpRequest& request) = 0;
  /// Decides a WebSocket upgrade (Origin, whether viewing needs a session): nullopt accepts it,
  /// a response refuses it and is sent instead (403, 401).
  virtual std::optional<HttpResponse> Upgrade(const HttpRequest& request) = 0;
};

}  // namespace amdtdc::dashboard
