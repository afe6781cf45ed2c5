#pragma once

// The dashboard's request logic behind the server (server.hpp): static files, health, login
// sessions and the operator's actions. Pure: no sockets, no DDS, and no clock reads — the clock
// is injected, so tests run in simulated time.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amdtdc/dashboard/auth.hpp"
#include "amdtdc/dashboard/http.hpp"

namespace amdtdc::dashboard {

/// The supervisor's answer to an operator's request.
struct CtlReply {
  enum class Outcome {
    kDone,          ///< carried out: `mode` is the mode now
    kRefused,       ///< the supervisor said no: `detail` says why
    kTimeout,       ///< no answer in time
    kNoSupervisor,  ///< no supervisor on the domain
  } outcome = Outcome::kNoSupervisor;
  std::string mode;    ///< e.g. "ARMED"
  std::string detail;  ///< free text for the operator
};

/// The path to the supervisor, as `amdtdc ctl` takes it.
class ControlPort {
 public:
  virtual ~ControlPort() = default;
  /// Asks the supervisor to `action` ("arm", "safe" or "resume") on behalf of `user`. Blocks
  /// until the supervisor answers or the timeout. Called from several threads at once.
  virtual CtlReply Request(const std::string& action, const std::string& user) = 0;
};

/// What `GET /healthz` answers.
class HealthSource {
 public:
  virtual ~HealthSource() = default;
  /// A complete JSON object text, served as it is. Called from several threads at once.
  virtual std::string HealthJson() const = 0;
};

/// Who may receive data (the WebSocket) without logging in. The page itself, its files and
/// /healthz are always served.
enum class ViewPolicy : std::uint8_t {
  kOpen,       ///< anyone
  kLocalhost,  ///< clients on this host (loopback); any other client needs a session
  kLogin,      ///< only logged-in clients
};
/// "open", "localhost" or "login".
const char* ViewPolicyName(ViewPolicy policy);
std::optional<ViewPolicy> ParseViewPolicy(std::string_view text);

struct HttpApiConfig {
  ViewPolicy view = ViewPolicy::kLocalhost;
  /// Folder of index.html, app.js, style.css ...: `GET /` is index.html, `GET /F` is web_root/F.
  std::filesystem::path web_root;
  /// Folder served under /vendor/ (e.g. node_modules/uplot/dist); empty: /vendor/ is 404.
  std::filesystem::path vendor_root;
  /// Origins (scheme://host[:port], e.g. "https://dash.example:8443") whose pages may POST and
  /// open the WebSocket. Empty: only the request's own Host, as http://HOST or https://HOST.
  std::vector<std::string> allowed_origins;
  SessionConfig sessions;
  RateLimitConfig rate_limit;              ///< applied per peer address and per user name
  UsersFile users;                         ///< empty: no one can log in
  std::size_t max_json_body_bytes = 4096;  ///< larger login / ctl bodies: 400
};

/// The routes (every error body is `{"error": "..."}` naming the field and the fix):
///
/// | route                | answer                                                            |
/// |----------------------|-------------------------------------------------------------------|
/// | `GET /healthz`       | 200, HealthSource::HealthJson()                                   |
/// | `GET /`, `GET /F`    | web_root/index.html, web_root/F; 404 if missing; 400 for `..`,    |
/// | `GET /vendor/F`      | vendor_root/F; `%2e%2e`, `\`, NUL, absolute paths; never a file   |
/// |                      | outside the roots (symlinks resolved). `Cache-Control: no-cache`. |
/// | `GET /api/session`   | `{"user", "role", "view", "view_policy"}` (user, role null if not |
/// |                      | logged in; view: may this client receive data now)                |
/// | `POST /api/login`    | body `{"user", "password"}` (application/json, else 415): 200     |
/// |                      | `{"user", "role"}` + session cookie; 401 wrong user or password;  |
/// |                      | 429 + Retry-After when rate-limited; 400 bad body                 |
/// | `POST /api/logout`   | 200 `{"ok": true}`, session ended, cookie cleared                 |
/// | `POST /api/ctl`      | body `{"action": "arm"|"safe"|"resume"}`: 401 no session, 403     |
/// |                      | viewer, 400 bad action; ControlPort::Request → 200 `{"ok",        |
/// |                      | "action", "mode", "detail"}`, 409 refused, 504 timeout, 503 none  |
///
/// The cookie is `amdtdc_session=TOKEN; HttpOnly; SameSite=Strict; Path=/` (`; Secure` over
/// TLS). Every POST and every WebSocket upgrade carrying an `Origin` must come from an allowed
/// origin (else 403); requests without one (curl) pass. A known route with another method: 405
/// with `Allow`; an unknown /api/ route: 404.
///
/// Thread-safe: Handle() and Upgrade() may be called from several threads at once.
class HttpApi : public HttpHandler {
 public:
  /// `control` and `health` must outlive the API. `now_ns` is the clock (steady, ns), called
  /// once per request. Throws amdtdc::InputError naming the field when web_root (or a non-empty
  /// vendor_root) is not a folder or an allowed origin is not scheme://host[:port].
  HttpApi(HttpApiConfig config, ControlPort& control, const HealthSource& health,
          std::function<std::int64_t()> now_ns);

  HttpResponse Handle(const HttpRequest& request) override;
  /// nullopt accepts; 403 for a foreign Origin; 401 when the view policy wants a login.
  std::optional<HttpResponse> Upgrade(const HttpRequest& request) override;

  /// The name of the session cookie.
  static constexpr std::string_view kSessionCookie = "amdtdc_session";

 private:
  std::optional<Session> SessionOf(const HttpRequest& request, std::int64_t now_ns);
  bool MayView(const HttpRequest& request, const std::optional<Session>& session) const;
  std::optional<HttpResponse> CheckOrigin(const HttpRequest& request) const;
  std::string SessionCookie(const std::string& token, bool tls, bool clear) const;

  HttpResponse Api(const HttpRequest& request, const std::string& path, std::int64_t now_ns);
  HttpResponse GetSession(const HttpRequest& request, std::int64_t now_ns);
  HttpResponse Login(const HttpRequest& request, std::int64_t now_ns);
  HttpResponse Logout(const HttpRequest& request, std::int64_t now_ns);
  HttpResponse Ctl(const HttpRequest& request, std::int64_t now_ns);
  HttpResponse Static(const HttpRequest& request, const std::string& path) const;

  HttpApiConfig config_;
  std::filesystem::path web_root_;     // canonical
  std::filesystem::path vendor_root_;  // canonical, or empty
  ControlPort& control_;
  const HealthSource& health_;
  std::function<std::int64_t()> now_ns_;
  SessionStore sessions_;
  LoginRateLimiter peer_limit_;
  LoginRateLimiter user_limit_;
};

}  // namespace amdtdc::dashboard
