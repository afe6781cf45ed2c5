// HttpApi (http_api.hpp): routing, sessions, the operator's actions and static files.
#include "amdtdc/dashboard/http_api.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>
#include <utility>
#include <variant>

#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr std::string_view kVendorPrefix = "/vendor/";
constexpr const char* kActions[] = {"arm", "safe", "resume"};

char Lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                            [](char x, char y) { return Lower(x) == Lower(y); });
}

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// Client text as an error message may echo it: printable ASCII only, cut short.
std::string Echo(std::string_view s) {
  constexpr std::size_t kMaxShown = 80;
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    out += c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMaxShown) out += "...";
  return out;
}

std::string Dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

HttpResponse JsonResponse(int status, const Json& body) {
  HttpResponse r = HttpResponse::Json(status, Dump(body));
  r.headers.emplace_back("Cache-Control", "no-store");
  return r;
}

HttpResponse ErrorResponse(int status, const std::string& message) {
  HttpResponse r = HttpResponse::Error(status, message);
  r.headers.emplace_back("Cache-Control", "no-store");
  return r;
}

HttpResponse MethodNotAllowed(const HttpRequest& request, const std::string& path,
                              const char* allow) {
  HttpResponse r =
      ErrorResponse(405, Echo(request.method) + " " + Echo(path) + " is not allowed: use " + allow);
  r.headers.emplace_back("Allow", allow);
  return r;
}

bool IsJsonContent(const HttpRequest& request) {
  std::string_view type = request.Header("content-type");
  type = type.substr(0, type.find(';'));
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.remove_suffix(1);
  return EqualsIgnoreCase(type, "application/json");
}

std::string ActionList() {
  std::string out;
  for (const char* a : kActions) out += (out.empty() ? "" : ", ") + std::string(a);
  return out;
}

// The JSON object of a body, or the 400/415 answer. `example` shows the expected body.
std::variant<Json, HttpResponse> ParseBody(const HttpRequest& request, std::size_t max_bytes,
                                           const std::string& example) {
  if (!IsJsonContent(request)) {
    return ErrorResponse(415, "Content-Type is \"" + Echo(request.Header("content-type")) +
                                  "\": send application/json, e.g. " + example);
  }
  if (request.body.size() > max_bytes) {
    return ErrorResponse(400, "the body has " + std::to_string(request.body.size()) +
                                  " bytes: at most " + std::to_string(max_bytes) + ", e.g. " +
                                  example);
  }
  Json body;
  try {
    body = Json::parse(request.body);
  } catch (const Json::parse_error& e) {
    return ErrorResponse(400, "the body is not JSON (error at byte " + std::to_string(e.byte) +
                                  "): send " + example);
  }
  if (!body.is_object()) {
    return ErrorResponse(400, std::string("the body is a JSON ") + body.type_name() +
                                  ": send an object, " + example);
  }
  return body;
}

// The string member `field` of `body`, or the 400 answer.
std::variant<std::string, HttpResponse> StringField(const Json& body, const char* field,
                                                    const std::string& example) {
  const auto it = body.find(field);
  if (it == body.end()) {
    return ErrorResponse(400, std::string("the body has no \"") + field + "\": send " + example);
  }
  if (!it->is_string()) {
    return ErrorResponse(400, std::string("\"") + field + "\" must be a string, not " +
                                  it->type_name() + ", e.g. " + example);
  }
  return it->get<std::string>();
}

const char* ContentType(const fs::path& file) {
  static constexpr std::pair<std::string_view, const char*> kTypes[] = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".png", "image/png"},
      {".svg", "image/svg+xml"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
  };
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), Lower);
  for (const auto& [e, type] : kTypes) {
    if (ext == e) return type;
  }
  return "application/octet-stream";
}

// Percent-decodes a URL path; nullopt for a malformed escape.
std::optional<std::string> PercentDecode(std::string_view s) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    c = Lower(c);
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  };
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size()) return std::nullopt;
    const int hi = hex(s[i + 1]), lo = hex(s[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return out;
}

// Why `relative` (decoded, under a root) is no file path the dashboard serves, or nullopt.
std::optional<std::string> PathError(std::string_view relative) {
  if (relative.find('\0') != std::string_view::npos) return "a NUL character";
  if (relative.find('\\') != std::string_view::npos) return "a backslash";
  if (StartsWith(relative, "/")) return "an absolute path";
  std::size_t pos = 0;
  while (pos <= relative.size()) {
    const std::size_t end = std::min(relative.find('/', pos), relative.size());
    const std::string_view segment = relative.substr(pos, end - pos);
    if (segment == "..") return "a \"..\" segment";
    if (segment == ".") return "a \".\" segment";
    if (segment.empty()) return "an empty segment";
    pos = end + 1;
  }
  return std::nullopt;
}

bool HiddenSegment(std::string_view relative) {
  return StartsWith(relative, ".") || relative.find("/.") != std::string_view::npos;
}

fs::path CanonicalFolder(const fs::path& folder, const char* field) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(std::string(field) + " = " + folder.string() +
                     ": not a folder (give the folder of the dashboard's files)");
  }
  return fs::canonical(folder);
}

bool ValidOrigin(std::string_view origin) {
  std::string_view rest;
  if (StartsWith(origin, "http://")) {
    rest = origin.substr(7);
  } else if (StartsWith(origin, "https://")) {
    rest = origin.substr(8);
  } else {
    return false;
  }
  return !rest.empty() && std::none_of(rest.begin(), rest.end(), [](char c) {
    return c == '/' || c == '?' || c == '#' || c == '@' || static_cast<unsigned char>(c) <= 0x20 ||
           static_cast<unsigned char>(c) >= 0x7f;
  });
}

}  // namespace

const char* ViewPolicyName(ViewPolicy policy) {
  switch (policy) {
    case ViewPolicy::kOpen:
      return "open";
    case ViewPolicy::kLocalhost:
      return "localhost";
    case ViewPolicy::kLogin:
      return "login";
  }
  return "?";
}

std::optional<ViewPolicy> ParseViewPolicy(std::string_view text) {
  for (ViewPolicy p : {ViewPolicy::kOpen, ViewPolicy::kLocalhost, ViewPolicy::kLogin}) {
    if (text == ViewPolicyName(p)) return p;
  }
  return std::nullopt;
}

HttpApi::HttpApi(HttpApiConfig config, ControlPort& control, const HealthSource& health,
                 std::function<std::int64_t()> now_ns)
    : config_(std::move(config)),
      control_(control),
      health_(health),
      now_ns_(std::move(now_ns)),
      sessions_(config_.sessions),
      peer_limit_(config_.rate_limit),
      user_limit_(config_.rate_limit) {
  web_root_ = CanonicalFolder(config_.web_root, "web_root");
  if (!config_.vendor_root.empty()) {
    vendor_root_ = CanonicalFolder(config_.vendor_root, "vendor_root");
  }
  for (const std::string& origin : config_.allowed_origins) {
    if (!ValidOrigin(origin)) {
      throw InputError("allowed origin \"" + Echo(origin) +
                       "\": expected scheme://host[:port] without a path, e.g. "
                       "--allow-origin https://dash.example:8443");
    }
  }
  if (!now_ns_) throw InputError("HttpApi: now_ns is empty: give it a clock");
}

HttpResponse HttpApi::Handle(const HttpRequest& request) {
  try {
    const std::int64_t now_ns = now_ns_();
    const std::string path = request.Path();
    if (path == "/healthz") {
      if (request.method != "GET") return MethodNotAllowed(request, path, "GET");
      HttpResponse r = HttpResponse::Json(200, health_.HealthJson());
      r.headers.emplace_back("Cache-Control", "no-store");
      return r;
    }
    if (path == "/api" || StartsWith(path, "/api/")) return Api(request, path, now_ns);
    if (request.method != "GET") return MethodNotAllowed(request, path, "GET");
    return Static(request, path);
  } catch (const std::exception& e) {
    return ErrorResponse(500, std::string("internal error: ") + e.what());
  }
}

std::optional<HttpResponse> HttpApi::Upgrade(const HttpRequest& request) {
  if (auto refused = CheckOrigin(request)) return refused;
  const std::optional<Session> session = SessionOf(request, now_ns_());
  if (MayView(request, session)) return std::nullopt;
  return ErrorResponse(401, std::string("log in to view (the dashboard's view policy is ") +
                                ViewPolicyName(config_.view) + ")");
}

std::optional<Session> HttpApi::SessionOf(const HttpRequest& request, std::int64_t now_ns) {
  const std::optional<std::string> token = request.Cookie(std::string(kSessionCookie));
  if (!token || token->empty()) return std::nullopt;
  return sessions_.Find(*token, now_ns);
}

bool HttpApi::MayView(const HttpRequest& request, const std::optional<Session>& session) const {
  switch (config_.view) {
    case ViewPolicy::kOpen:
      return true;
    case ViewPolicy::kLocalhost:
      return session.has_value() || request.FromLoopback();
    case ViewPolicy::kLogin:
      return session.has_value();
  }
  return false;
}

std::optional<HttpResponse> HttpApi::CheckOrigin(const HttpRequest& request) const {
  const std::string& origin = request.Header("origin");
  if (origin.empty()) return std::nullopt;  // not a browser: nothing to forge
  if (config_.allowed_origins.empty()) {
    const std::string& host = request.Header("host");
    if (!host.empty() && (EqualsIgnoreCase(origin, "http://" + host) ||
                          EqualsIgnoreCase(origin, "https://" + host))) {
      return std::nullopt;
    }
  } else {
    for (const std::string& allowed : config_.allowed_origins) {
      if (EqualsIgnoreCase(origin, allowed)) return std::nullopt;
    }
  }
  const std::string shown = Echo(origin);
  return ErrorResponse(403, "origin " + shown +
                                " is not allowed: open the dashboard at its own address, or "
                                "start it with --allow-origin " +
                                shown);
}

std::string HttpApi::SessionCookie(const std::string& token, bool tls, bool clear) const {
  std::string cookie =
      std::string(kSessionCookie) + "=" + token + "; HttpOnly; SameSite=Strict; Path=/";
  if (clear) cookie += "; Max-Age=0";
  if (tls) cookie += "; Secure";
  return cookie;
}

HttpResponse HttpApi::Api(const HttpRequest& request, const std::string& path,
                          std::int64_t now_ns) {
  struct Route {
    const char* path;
    const char* method;
    HttpResponse (HttpApi::*handle)(const HttpRequest&, std::int64_t);
  };
  static constexpr Route kRoutes[] = {
      {"/api/session", "GET", &HttpApi::GetSession},
      {"/api/login", "POST", &HttpApi::Login},
      {"/api/logout", "POST", &HttpApi::Logout},
      {"/api/ctl", "POST", &HttpApi::Ctl},
  };
  for (const Route& route : kRoutes) {
    if (path != route.path) continue;
    if (request.method != route.method) return MethodNotAllowed(request, path, route.method);
    if (request.method == "POST") {
      if (auto refused = CheckOrigin(request)) return *refused;
    }
    return (this->*route.handle)(request, now_ns);
  }
  std::string routes;
  for (const Route& route : kRoutes) {
    routes += (routes.empty() ? "" : ", ") + std::string(route.method) + " " + route.path;
  }
  return ErrorResponse(404, "no API route " + Echo(path) + ": the routes are " + routes);
}

HttpResponse HttpApi::GetSession(const HttpRequest& request, std::int64_t now_ns) {
  const std::optional<Session> session = SessionOf(request, now_ns);
  Json body = {{"user", nullptr},
               {"role", nullptr},
               {"view", MayView(request, session)},
               {"view_policy", ViewPolicyName(config_.view)}};
  if (session) {
    body["user"] = session->user;
    body["role"] = RoleName(session->role);
  }
  return JsonResponse(200, body);
}

HttpResponse HttpApi::Login(const HttpRequest& request, std::int64_t now_ns) {
  const std::string example = R"({"user": "NAME", "password": "PASSWORD"})";
  auto body = ParseBody(request, config_.max_json_body_bytes, example);
  if (auto* refused = std::get_if<HttpResponse>(&body)) return std::move(*refused);
  const Json& json = std::get<Json>(body);
  auto user_field = StringField(json, "user", example);
  if (auto* refused = std::get_if<HttpResponse>(&user_field)) return std::move(*refused);
  auto password_field = StringField(json, "password", example);
  if (auto* refused = std::get_if<HttpResponse>(&password_field)) return std::move(*refused);
  const std::string& user = std::get<std::string>(user_field);
  const std::string& password = std::get<std::string>(password_field);
  // No user has such a name, so saying so reveals nothing; it also bounds the limiter's keys.
  if (auto error = UserNameError(user)) return ErrorResponse(400, "\"user\": " + *error);
  if (password.size() > kMaxPasswordBytes) {
    return ErrorResponse(400, "\"password\" has " + std::to_string(password.size()) +
                                  " bytes: at most " + std::to_string(kMaxPasswordBytes));
  }

  const std::int64_t retry_s = std::max(peer_limit_.RetryAfterS(request.peer_address, now_ns),
                                        user_limit_.RetryAfterS(user, now_ns));
  if (retry_s > 0) {
    HttpResponse r = ErrorResponse(
        429, "too many failed logins: try again in " + std::to_string(retry_s) + " s");
    r.headers.emplace_back("Retry-After", std::to_string(retry_s));
    return r;
  }
  const std::optional<Role> role = config_.users.Verify(user, password);
  if (!role) {
    peer_limit_.Failure(request.peer_address, now_ns);
    user_limit_.Failure(user, now_ns);
    return ErrorResponse(401, "wrong user name or password");
  }
  peer_limit_.Success(request.peer_address);
  user_limit_.Success(user);
  if (auto old = request.Cookie(std::string(kSessionCookie))) sessions_.Remove(*old);
  const std::string token = sessions_.Create(user, *role, now_ns);
  HttpResponse r = JsonResponse(200, {{"user", user}, {"role", RoleName(*role)}});
  r.headers.emplace_back("Set-Cookie", SessionCookie(token, request.tls, false));
  return r;
}

HttpResponse HttpApi::Logout(const HttpRequest& request, std::int64_t /*now_ns*/) {
  if (auto token = request.Cookie(std::string(kSessionCookie))) sessions_.Remove(*token);
  HttpResponse r = JsonResponse(200, {{"ok", true}});
  r.headers.emplace_back("Set-Cookie", SessionCookie("", request.tls, true));
  return r;
}

HttpResponse HttpApi::Ctl(const HttpRequest& request, std::int64_t now_ns) {
  const std::optional<Session> session = SessionOf(request, now_ns);
  if (!session) {
    return ErrorResponse(401,
                         "log in first (POST /api/login): arm, safe and resume need an "
                         "operator's session");
  }
  if (session->role != Role::kOperator) {
    return ErrorResponse(403, "user " + session->user +
                                  " is a viewer: arm, safe and resume need "
                                  "the operator role (amdtdc dashboard-user add " +
                                  session->user + " --role operator --replace)");
  }
  const std::string example = R"({"action": "arm"})";
  auto body = ParseBody(request, config_.max_json_body_bytes, example);
  if (auto* refused = std::get_if<HttpResponse>(&body)) return std::move(*refused);
  auto action_field = StringField(std::get<Json>(body), "action", example);
  if (auto* refused = std::get_if<HttpResponse>(&action_field)) return std::move(*refused);
  const std::string& action = std::get<std::string>(action_field);
  if (std::none_of(std::begin(kActions), std::end(kActions),
                   [&](const char* a) { return action == a; })) {
    return ErrorResponse(400,
                         "\"action\" = \"" + Echo(action) + "\": expected one of " + ActionList());
  }

  const CtlReply reply = control_.Request(action, session->user);
  const std::string said = reply.detail.empty() ? "" : ": " + reply.detail;
  switch (reply.outcome) {
    case CtlReply::Outcome::kDone:
      return JsonResponse(
          200, {{"ok", true}, {"action", action}, {"mode", reply.mode}, {"detail", reply.detail}});
    case CtlReply::Outcome::kRefused:
      return ErrorResponse(
          409, reply.detail.empty() ? "the supervisor refused to " + action : reply.detail);
    case CtlReply::Outcome::kTimeout:
      return ErrorResponse(504, "the supervisor did not answer " + action + " in time" + said);
    case CtlReply::Outcome::kNoSupervisor:
      break;
  }
  return ErrorResponse(503,
                       "no supervisor answers: is the system running on the dashboard's "
                       "DDS domain?" +
                           said);
}

HttpResponse HttpApi::Static(const HttpRequest& /*request*/, const std::string& path) const {
  const fs::path* root = &web_root_;
  std::string_view relative = path;
  if (StartsWith(path, kVendorPrefix)) {
    root = &vendor_root_;
    relative.remove_prefix(kVendorPrefix.size());
  } else if (StartsWith(path, "/")) {
    relative.remove_prefix(1);
    if (relative.empty()) relative = "index.html";
  } else {
    return ErrorResponse(400, "the path " + Echo(path) + " does not start with /");
  }
  const std::optional<std::string> decoded = PercentDecode(relative);
  if (!decoded) return ErrorResponse(400, "the path " + Echo(path) + " has a bad % escape");
  if (auto error = PathError(*decoded)) {
    return ErrorResponse(400, "the path " + Echo(path) + " has " + *error +
                                  ": ask for a file of the dashboard, e.g. /app.js");
  }
  const HttpResponse missing = ErrorResponse(404, "no file " + Echo(path) + " on this dashboard");
  if (root->empty() || HiddenSegment(*decoded)) return missing;

  std::error_code ec;
  const fs::path file = fs::weakly_canonical(*root / *decoded, ec);
  if (ec) return missing;
  const fs::path inside = file.lexically_relative(*root);
  if (inside.empty() || *inside.begin() == ".." || !fs::is_regular_file(file, ec)) return missing;

  std::ifstream in(file, std::ios::binary);
  if (!in.is_open()) return missing;
  std::stringstream text;
  text << in.rdbuf();
  HttpResponse r;
  r.status = 200;
  r.content_type = ContentType(file);
  r.body = text.str();
  r.headers.emplace_back("Cache-Control", "no-cache");
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  return r;
}

}  // namespace amdtdc::dashboard
