#include "amdtdc/dashboard/http_api.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr std::int64_t kS = 1'000'000'000;
constexpr const char* kRemote = "192.0.2.7";  // TEST-NET-1: never loopback

class FakeControl : public ControlPort {
 public:
  CtlReply Request(const std::string& action, const std::string& user) override {
    std::lock_guard lock(mutex);
    calls.emplace_back(action, user);
    return reply;
  }
  std::mutex mutex;
  std::vector<std::pair<std::string, std::string>> calls;
  CtlReply reply{CtlReply::Outcome::kDone, "ARMED", "armed by the dashboard"};
};

class FakeHealth : public HealthSource {
 public:
  std::string HealthJson() const override {
    return R"({"ok": true, "services": {"plant": "running"}})";
  }
};

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// The value of response header `name` (first occurrence), "" if absent.
std::string HeaderOf(const HttpResponse& r, const std::string& name) {
  for (const auto& [k, v] : r.headers) {
    if (k.size() == name.size() && std::equal(k.begin(), k.end(), name.begin(), [](char a, char b) {
          return std::tolower(static_cast<unsigned char>(a)) ==
                 std::tolower(static_cast<unsigned char>(b));
        })) {
      return v;
    }
  }
  return "";
}

Json Body(const HttpResponse& r) { return Json::parse(r.body); }
std::string ErrorOf(const HttpResponse& r) { return Body(r).at("error").get<std::string>(); }

class HttpApiTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / "amdtdc_tests" /
           ("http_api_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    Write(dir_ / "web/index.html", "<!doctype html><title>amdtdc</title>");
    Write(dir_ / "web/app.js", "console.log('amdtdc');");
    Write(dir_ / "web/style.css", "body{}");
    Write(dir_ / "web/channels.json", "{}");
    Write(dir_ / "web/icon.png", "\x89PNG");
    Write(dir_ / "web/logo.svg", "<svg/>");
    Write(dir_ / "web/app.js.map", "{}");
    Write(dir_ / "web/favicon.ico", "ico");
    Write(dir_ / "web/notes.bin", "bin");
    Write(dir_ / "web/.hidden", "hidden");
    Write(dir_ / "web/sub/page.html", "<p>sub</p>");
    Write(dir_ / "vendor/uPlot.iife.min.js", "var uPlot;");
    Write(dir_ / "outside/secret.txt", "SECRET");
    fs::create_symlink(dir_ / "outside/secret.txt", dir_ / "web/escape.txt");
    fs::create_directory_symlink(dir_ / "outside", dir_ / "web/escape");

    config_.web_root = dir_ / "web";
    config_.vendor_root = dir_ / "vendor";
    config_.users.Set({"alice", Role::kOperator, HashPassword("alice-pass", MinimumLimits())});
    config_.users.Set({"bob", Role::kViewer, HashPassword("bob-pass", MinimumLimits())});
  }

  HttpApi& Api() {
    if (!api_)
      api_ = std::make_unique<HttpApi>(config_, control_, health_, [this] { return now_; });
    return *api_;
  }

  static HttpRequest Request(std::string method, std::string target,
                             std::string peer = "127.0.0.1") {
    HttpRequest r;
    r.method = std::move(method);
    r.target = std::move(target);
    r.peer_address = std::move(peer);
    r.headers["host"] = "dash.example:8080";
    return r;
  }
  static HttpRequest Get(std::string target, std::string peer = "127.0.0.1") {
    return Request("GET", std::move(target), std::move(peer));
  }
  static HttpRequest Post(std::string target, std::string body, std::string peer = "127.0.0.1") {
    HttpRequest r = Request("POST", std::move(target), std::move(peer));
    r.headers["content-type"] = "application/json";
    r.body = std::move(body);
    return r;
  }
  static HttpRequest WithCookie(HttpRequest r, const std::string& token) {
    r.headers["cookie"] = "theme=dark; amdtdc_session=" + token;
    return r;
  }
  static HttpRequest LoginRequest(const std::string& user, const std::string& password,
                                  std::string peer = "127.0.0.1") {
    return Post("/api/login", Json{{"user", user}, {"password", password}}.dump(), std::move(peer));
  }

  // Logs in and returns the session token from the cookie.
  std::string LogIn(const std::string& user, const std::string& password,
                    std::string peer = "127.0.0.1") {
    const HttpResponse r = Api().Handle(LoginRequest(user, password, std::move(peer)));
    EXPECT_EQ(r.status, 200) << r.body;
    const std::string cookie = HeaderOf(r, "Set-Cookie");
    const std::string prefix = "amdtdc_session=";
    EXPECT_EQ(cookie.rfind(prefix, 0), 0u) << cookie;
    return cookie.substr(prefix.size(), cookie.find(';') - prefix.size());
  }

  HttpResponse Ctl(const std::string& token, const std::string& action) {
    return Api().Handle(WithCookie(Post("/api/ctl", Json{{"action", action}}.dump()), token));
  }

  fs::path dir_;
  HttpApiConfig config_;
  FakeControl control_;
  FakeHealth health_;
  std::int64_t now_ = 1000 * kS;
  std::unique_ptr<HttpApi> api_;
};

// ---- Health and static files ------------------------------------------------------------------

TEST_F(HttpApiTest, HealthzServesTheHealthSourceAsItIs) {
  const HttpResponse r = Api().Handle(Get("/healthz?verbose=1", kRemote));
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "application/json");
  EXPECT_EQ(Body(r), Json::parse(health_.HealthJson()));
}

TEST_F(HttpApiTest, RootIsIndexHtmlWithNoCache) {
  const HttpResponse r = Api().Handle(Get("/", kRemote));
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(r.body, "<!doctype html><title>amdtdc</title>");
  EXPECT_EQ(HeaderOf(r, "Cache-Control"), "no-cache");
}

TEST_F(HttpApiTest, ContentTypesFollowTheExtension) {
  const std::pair<const char*, const char*> cases[] = {
      {"/index.html", "text/html; charset=utf-8"},
      {"/app.js", "text/javascript; charset=utf-8"},
      {"/style.css", "text/css; charset=utf-8"},
      {"/channels.json", "application/json"},
      {"/icon.png", "image/png"},
      {"/logo.svg", "image/svg+xml"},
      {"/app.js.map", "application/json"},
      {"/favicon.ico", "image/x-icon"},
      {"/notes.bin", "application/octet-stream"},
      {"/sub/page.html", "text/html; charset=utf-8"},
      {"/vendor/uPlot.iife.min.js", "text/javascript; charset=utf-8"},
  };
  for (const auto& [path, type] : cases) {
    const HttpResponse r = Api().Handle(Get(path));
    EXPECT_EQ(r.status, 200) << path;
    EXPECT_EQ(r.content_type, type) << path;
    EXPECT_EQ(HeaderOf(r, "Cache-Control"), "no-cache") << path;
  }
  EXPECT_EQ(Api().Handle(Get("/vendor/uPlot.iife.min.js")).body, "var uPlot;");
  EXPECT_EQ(Api().Handle(Get("/app.js?v=3")).body, "console.log('amdtdc');");
}

TEST_F(HttpApiTest, MissingFileIsJson404) {
  for (const char* path :
       {"/nope.js", "/sub", "/sub/", "/vendor/", "/vendor/nope.js", "/.hidden"}) {
    const HttpResponse r = Api().Handle(Get(path));
    EXPECT_TRUE(r.status == 404 || r.status == 400) << path << " " << r.status;
    EXPECT_EQ(r.content_type, "application/json") << path;
    EXPECT_TRUE(Body(r).at("error").is_string()) << path;
  }
  EXPECT_EQ(ErrorOf(Api().Handle(Get("/nope.js"))), "no file /nope.js on this dashboard");
}

TEST_F(HttpApiTest, NoVendorRootMeansNoVendorFiles) {
  config_.vendor_root.clear();
  EXPECT_EQ(Api().Handle(Get("/vendor/uPlot.iife.min.js")).status, 404);
}

class Traversal : public HttpApiTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(Traversal, NeverServesAFileOutsideTheRoots) {
  const HttpResponse r = Api().Handle(Get(GetParam()));
  EXPECT_TRUE(r.status == 400 || r.status == 404) << r.status;
  EXPECT_EQ(r.content_type, "application/json");
  EXPECT_TRUE(Body(r).at("error").is_string());
  EXPECT_EQ(r.body.find("SECRET"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Paths, Traversal,
    ::testing::Values("/../outside/secret.txt", "/sub/../../outside/secret.txt",
                      "/%2e%2e/outside/secret.txt", "/%2E%2E/outside/secret.txt",
                      "/..%2foutside%2fsecret.txt", "/.%2e/outside/secret.txt",
                      "/vendor/../outside/secret.txt", "/vendor/%2e%2e/outside/secret.txt",
                      "/sub\\..\\..\\outside\\secret.txt", "/%5c..%5coutside%5csecret.txt",
                      "//etc/passwd", "/%2fetc/passwd", "/app.js%00.png",
                      std::string("/app.js\0.png", 12), "/escape.txt", "/escape/secret.txt", "/%",
                      "/%zz", "/./app.js", "/sub//page.html"));

TEST_F(HttpApiTest, TraversalErrorsSayWhatWasWrong) {
  EXPECT_EQ(ErrorOf(Api().Handle(Get("/%2e%2e/outside/secret.txt"))),
            "the path /%2e%2e/outside/secret.txt has a \"..\" segment: ask for a file of the "
            "dashboard, e.g. /app.js");
  EXPECT_EQ(Api().Handle(Get("/%2e%2e/outside/secret.txt")).status, 400);
  EXPECT_EQ(ErrorOf(Api().Handle(Get("/a\\b"))),
            "the path /a\\b has a backslash: ask for a file of the dashboard, e.g. /app.js");
  EXPECT_EQ(ErrorOf(Api().Handle(Get("//etc/passwd"))),
            "the path //etc/passwd has an absolute path: ask for a file of the dashboard, e.g. "
            "/app.js");
  EXPECT_EQ(Api().Handle(Get("/escape.txt")).status, 404) << "a symlink out of the root";
}

TEST_F(HttpApiTest, StaticFilesOnlyAnswerGet) {
  const HttpResponse r = Api().Handle(Request("POST", "/app.js"));
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(HeaderOf(r, "Allow"), "GET");
  EXPECT_EQ(Api().Handle(Request("DELETE", "/healthz")).status, 405);
}

// ---- Session and login ---------------------------------------------------------------------

TEST_F(HttpApiTest, SessionWithoutLoginReportsTheViewPolicy) {
  Json loopback = Body(Api().Handle(Get("/api/session")));
  EXPECT_EQ(loopback, Json::parse(R"({"user": null, "role": null, "view": true,
                                      "view_policy": "localhost"})"));
  Json remote = Body(Api().Handle(Get("/api/session", kRemote)));
  EXPECT_EQ(remote, Json::parse(R"({"user": null, "role": null, "view": false,
                                    "view_policy": "localhost"})"));
}

TEST_F(HttpApiTest, LoginSetsAStrictHttpOnlyCookie) {
  const HttpResponse r = Api().Handle(LoginRequest("alice", "alice-pass"));
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r), Json::parse(R"({"user": "alice", "role": "operator"})"));
  const std::string cookie = HeaderOf(r, "Set-Cookie");
  const std::string token = cookie.substr(15, 64);
  EXPECT_EQ(cookie, "amdtdc_session=" + token + "; HttpOnly; SameSite=Strict; Path=/");

  const Json session = Body(Api().Handle(WithCookie(Get("/api/session", kRemote), token)));
  EXPECT_EQ(session, Json::parse(R"({"user": "alice", "role": "operator", "view": true,
                                     "view_policy": "localhost"})"));
}

TEST_F(HttpApiTest, LoginOverTlsAddsSecure) {
  HttpRequest request = LoginRequest("bob", "bob-pass");
  request.tls = true;
  const HttpResponse r = Api().Handle(request);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r).at("role"), "viewer");
  const std::string cookie = HeaderOf(r, "Set-Cookie");
  EXPECT_EQ(cookie, "amdtdc_session=" + cookie.substr(15, 64) +
                        "; HttpOnly; SameSite=Strict; Path=/; Secure");
}

TEST_F(HttpApiTest, WrongPasswordAndUnknownUserGetTheSameAnswer) {
  const HttpResponse wrong = Api().Handle(LoginRequest("alice", "bob-pass"));
  const HttpResponse unknown = Api().Handle(LoginRequest("mallory", "alice-pass"));
  EXPECT_EQ(wrong.status, 401);
  EXPECT_EQ(unknown.status, 401);
  EXPECT_EQ(wrong.body, unknown.body);
  EXPECT_EQ(ErrorOf(wrong), "wrong user name or password");
  EXPECT_EQ(HeaderOf(wrong, "Set-Cookie"), "");
}

TEST_F(HttpApiTest, NoUsersMeansNoOneLogsIn) {
  config_.users = UsersFile{};
  EXPECT_EQ(Api().Handle(LoginRequest("alice", "alice-pass")).status, 401);
}

TEST_F(HttpApiTest, LoginNeedsJsonContent) {
  HttpRequest none = LoginRequest("alice", "alice-pass");
  none.headers.erase("content-type");
  EXPECT_EQ(Api().Handle(none).status, 415);
  HttpRequest form = LoginRequest("alice", "alice-pass");
  form.headers["content-type"] = "application/x-www-form-urlencoded";
  const HttpResponse r = Api().Handle(form);
  EXPECT_EQ(r.status, 415);
  EXPECT_EQ(ErrorOf(r),
            "Content-Type is \"application/x-www-form-urlencoded\": send "
            "application/json, e.g. {\"user\": \"NAME\", \"password\": \"PASSWORD\"}");
  HttpRequest charset = LoginRequest("alice", "alice-pass");
  charset.headers["content-type"] = "Application/JSON; charset=utf-8";
  EXPECT_EQ(Api().Handle(charset).status, 200);
}

TEST_F(HttpApiTest, MalformedLoginBodiesAre400NamingTheField) {
  const std::string ex = R"({"user": "NAME", "password": "PASSWORD"})";
  const std::pair<std::string, std::string> cases[] = {
      {"{\"user\": ", "the body is not JSON (error at byte 10): send " + ex},
      {"[1, 2]", "the body is a JSON array: send an object, " + ex},
      {R"({"password": "x"})", "the body has no \"user\": send " + ex},
      {R"({"user": "alice"})", "the body has no \"password\": send " + ex},
      {R"({"user": 7, "password": "x"})", "\"user\" must be a string, not number, e.g. " + ex},
      {R"({"user": "alice", "password": null})",
       "\"password\" must be a string, not null, e.g. " + ex},
      {R"({"user": "a b", "password": "x"})",
       "\"user\": the user name \"a b\" has the character \" \": use 1 to 64 characters of "
       "A-Z a-z 0-9 . _ -"},
      {Json{{"user", "alice"}, {"password", std::string(4000, 'x')}}.dump(),
       "\"password\" has 4000 bytes: at most 1024"},
      {Json{{"user", "alice"}, {"password", std::string(5000, 'x')}}.dump(),
       "the body has 5030 bytes: at most 4096, e.g. " + ex},
  };
  for (const auto& [body, message] : cases) {
    const HttpResponse r = Api().Handle(Post("/api/login", body));
    EXPECT_EQ(r.status, 400) << body.substr(0, 60);
    EXPECT_EQ(ErrorOf(r), message) << body.substr(0, 60);
  }
}

TEST_F(HttpApiTest, RepeatedFailuresFromAPeerAreRateLimited) {
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(Api().Handle(LoginRequest("alice", "guess" + std::to_string(i), kRemote)).status,
              401);
    now_ += kS;
  }
  HttpResponse r = Api().Handle(LoginRequest("alice", "alice-pass", kRemote));
  EXPECT_EQ(r.status, 429) << "refused even with the right password";
  EXPECT_EQ(HeaderOf(r, "Retry-After"), "59");
  EXPECT_EQ(ErrorOf(r), "too many failed logins: try again in 59 s");
  // Another user from that peer is locked out too (per peer).
  EXPECT_EQ(Api().Handle(LoginRequest("bob", "bob-pass", kRemote)).status, 429);

  now_ += 59 * kS;
  EXPECT_EQ(Api().Handle(LoginRequest("alice", "alice-pass", kRemote)).status, 200);
}

TEST_F(HttpApiTest, RepeatedFailuresOnANameAreRateLimitedFromAnyPeer) {
  for (int i = 0; i < 5; ++i) {
    const std::string peer = "198.51.100." + std::to_string(i + 1);
    EXPECT_EQ(Api().Handle(LoginRequest("alice", "guess", peer)).status, 401);
  }
  const HttpResponse r = Api().Handle(LoginRequest("alice", "alice-pass", "203.0.113.9"));
  EXPECT_EQ(r.status, 429);
  EXPECT_EQ(HeaderOf(r, "Retry-After"), "60");
  EXPECT_EQ(Api().Handle(LoginRequest("bob", "bob-pass", "203.0.113.9")).status, 200);
}

TEST_F(HttpApiTest, LogoutEndsTheSessionAndClearsTheCookie) {
  const std::string token = LogIn("alice", "alice-pass");
  const HttpResponse r = Api().Handle(WithCookie(Post("/api/logout", ""), token));
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(Body(r), Json::parse(R"({"ok": true})"));
  EXPECT_EQ(HeaderOf(r, "Set-Cookie"),
            "amdtdc_session=; HttpOnly; SameSite=Strict; Path=/; Max-Age=0");
  EXPECT_EQ(Ctl(token, "arm").status, 401);
  EXPECT_TRUE(Body(Api().Handle(WithCookie(Get("/api/session"), token))).at("user").is_null());
}

// ---- Operator's actions ------------------------------------------------------------------------

TEST_F(HttpApiTest, CtlWithoutASessionIs401) {
  const HttpResponse r = Api().Handle(Post("/api/ctl", R"({"action": "arm"})"));
  EXPECT_EQ(r.status, 401);
  EXPECT_EQ(ErrorOf(r),
            "log in first (POST /api/login): arm, safe and resume need an operator's "
            "session");
  EXPECT_EQ(Ctl("0000", "arm").status, 401);
  EXPECT_TRUE(control_.calls.empty());
}

TEST_F(HttpApiTest, CtlByAViewerIs403) {
  const HttpResponse r = Ctl(LogIn("bob", "bob-pass"), "safe");
  EXPECT_EQ(r.status, 403);
  EXPECT_EQ(ErrorOf(r),
            "user bob is a viewer: arm, safe and resume need the operator role "
            "(amdtdc dashboard-user add bob --role operator --replace)");
  EXPECT_TRUE(control_.calls.empty());
}

TEST_F(HttpApiTest, CtlByAnOperatorAsksTheSupervisorInTheirName) {
  const std::string token = LogIn("alice", "alice-pass");
  for (const char* action : {"arm", "safe", "resume"}) {
    const HttpResponse r = Ctl(token, action);
    EXPECT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(Body(r), (Json{{"ok", true},
                             {"action", action},
                             {"mode", "ARMED"},
                             {"detail", "armed by the dashboard"}}));
  }
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"arm", "alice"}, {"safe", "alice"}, {"resume", "alice"}};
  EXPECT_EQ(control_.calls, expected);
}

TEST_F(HttpApiTest, CtlUnknownActionListsTheValidOnes) {
  const std::string token = LogIn("alice", "alice-pass");
  const HttpResponse r = Ctl(token, "launch");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(ErrorOf(r), "\"action\" = \"launch\": expected one of arm, safe, resume");
  const HttpResponse missing = Api().Handle(WithCookie(Post("/api/ctl", "{}"), token));
  EXPECT_EQ(missing.status, 400);
  EXPECT_EQ(ErrorOf(missing), "the body has no \"action\": send {\"action\": \"arm\"}");
  HttpRequest text = WithCookie(Post("/api/ctl", R"({"action": "arm"})"), token);
  text.headers["content-type"] = "text/plain";
  EXPECT_EQ(Api().Handle(text).status, 415);
  EXPECT_TRUE(control_.calls.empty());
}

TEST_F(HttpApiTest, CtlMapsTheSupervisorsOutcome) {
  const std::string token = LogIn("alice", "alice-pass");
  control_.reply = {CtlReply::Outcome::kRefused, "SAFE",
                    "resume refused: alarm sensor_stale active"};
  HttpResponse r = Ctl(token, "resume");
  EXPECT_EQ(r.status, 409);
  EXPECT_EQ(ErrorOf(r), "resume refused: alarm sensor_stale active");

  control_.reply = {CtlReply::Outcome::kTimeout, "", "no reply in 3 s"};
  r = Ctl(token, "arm");
  EXPECT_EQ(r.status, 504);
  EXPECT_EQ(ErrorOf(r), "the supervisor did not answer arm in time: no reply in 3 s");

  control_.reply = {CtlReply::Outcome::kNoSupervisor, "", ""};
  r = Ctl(token, "safe");
  EXPECT_EQ(r.status, 503);
  EXPECT_EQ(ErrorOf(r),
            "no supervisor answers: is the system running on the dashboard's DDS "
            "domain?");
}

TEST_F(HttpApiTest, SessionsExpireInTheInjectedTime) {
  config_.sessions = {.idle_timeout_ns = 600 * kS, .lifetime_ns = 3600 * kS, .max_sessions = 16};
  const std::string token = LogIn("alice", "alice-pass");
  now_ += 599 * kS;
  EXPECT_EQ(Ctl(token, "arm").status, 200);
  now_ += 600 * kS;
  EXPECT_EQ(Ctl(token, "arm").status, 401) << "idle for the timeout";

  const std::string second = LogIn("alice", "alice-pass");
  for (int i = 0; i < 6; ++i) {
    now_ += 590 * kS;
    EXPECT_EQ(Ctl(second, "safe").status, 200) << i;
  }
  now_ += 60 * kS;  // 3600 s since the login
  EXPECT_EQ(Ctl(second, "safe").status, 401) << "past the lifetime";
}

// ---- Origin and methods -----------------------------------------------------------------------

TEST_F(HttpApiTest, ForeignOriginIsRefusedOnPostsAndUpgrades) {
  HttpRequest login = LoginRequest("alice", "alice-pass");
  login.headers["origin"] = "https://evil.example";
  const HttpResponse r = Api().Handle(login);
  EXPECT_EQ(r.status, 403);
  EXPECT_EQ(ErrorOf(r),
            "origin https://evil.example is not allowed: open the dashboard at its "
            "own address, or start it with --allow-origin https://evil.example");

  const std::string token = LogIn("alice", "alice-pass");
  HttpRequest ctl = WithCookie(Post("/api/ctl", R"({"action": "arm"})"), token);
  ctl.headers["origin"] = "http://dash.example:8081";
  EXPECT_EQ(Api().Handle(ctl).status, 403) << "another port is another origin";
  HttpRequest logout = WithCookie(Post("/api/logout", ""), token);
  logout.headers["origin"] = "null";
  EXPECT_EQ(Api().Handle(logout).status, 403);
  EXPECT_TRUE(control_.calls.empty());

  HttpRequest upgrade = Get("/", kRemote);
  upgrade.websocket_upgrade = true;
  upgrade.headers["origin"] = "https://evil.example";
  config_.view = ViewPolicy::kOpen;
  api_.reset();
  const auto refused = Api().Upgrade(upgrade);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 403);
}

TEST_F(HttpApiTest, OwnHostOriginAndNoOriginPass) {
  for (const char* origin :
       {"http://dash.example:8080", "https://dash.example:8080", "HTTP://DASH.EXAMPLE:8080"}) {
    HttpRequest login = LoginRequest("alice", "alice-pass");
    login.headers["origin"] = origin;
    EXPECT_EQ(Api().Handle(login).status, 200) << origin;
  }
  EXPECT_EQ(Api().Handle(LoginRequest("alice", "alice-pass")).status, 200) << "no Origin: curl";
  HttpRequest get = Get("/api/session");
  get.headers["origin"] = "https://evil.example";
  EXPECT_EQ(Api().Handle(get).status, 200) << "a GET changes nothing";
}

TEST_F(HttpApiTest, AllowedOriginsReplaceTheOwnHost) {
  config_.allowed_origins = {"https://ops.example"};
  HttpRequest login = LoginRequest("alice", "alice-pass");
  login.headers["origin"] = "https://ops.example";
  EXPECT_EQ(Api().Handle(login).status, 200);
  login.headers["origin"] = "http://dash.example:8080";
  EXPECT_EQ(Api().Handle(login).status, 403);
}

TEST_F(HttpApiTest, WrongMethodIs405WithAllowAndUnknownApiIs404) {
  const std::pair<HttpRequest, const char*> cases[] = {
      {Get("/api/login"), "POST"},     {Get("/api/logout"), "POST"},
      {Get("/api/ctl"), "POST"},       {Post("/api/session", "{}"), "GET"},
      {Post("/healthz", "{}"), "GET"},
  };
  for (const auto& [request, allow] : cases) {
    const HttpResponse r = Api().Handle(request);
    EXPECT_EQ(r.status, 405) << request.target;
    EXPECT_EQ(HeaderOf(r, "Allow"), allow) << request.target;
  }
  const HttpResponse r = Api().Handle(Get("/api/nope"));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(ErrorOf(r),
            "no API route /api/nope: the routes are GET /api/session, POST "
            "/api/login, POST /api/logout, POST /api/ctl");
  EXPECT_EQ(Api().Handle(Post("/api", "{}")).status, 404);
}

// ---- View policy -------------------------------------------------------------------------------

HttpRequest UpgradeFrom(const std::string& peer) {
  HttpRequest r;
  r.method = "GET";
  r.target = "/";
  r.peer_address = peer;
  r.websocket_upgrade = true;
  r.headers["host"] = "dash.example:8080";
  r.headers["origin"] = "http://dash.example:8080";
  return r;
}

TEST_F(HttpApiTest, LocalhostPolicyLetsLoopbackViewAndOthersLogIn) {
  EXPECT_FALSE(Api().Upgrade(UpgradeFrom("127.0.0.1")));
  EXPECT_FALSE(Api().Upgrade(UpgradeFrom("::1")));
  const auto refused = Api().Upgrade(UpgradeFrom(kRemote));
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 401);
  EXPECT_EQ(ErrorOf(*refused), "log in to view (the dashboard's view policy is localhost)");
  const std::string token = LogIn("bob", "bob-pass", kRemote);
  EXPECT_FALSE(Api().Upgrade(WithCookie(UpgradeFrom(kRemote), token)));
}

TEST_F(HttpApiTest, LoginPolicyWantsASessionEvenOnLoopback) {
  config_.view = ViewPolicy::kLogin;
  const auto refused = Api().Upgrade(UpgradeFrom("127.0.0.1"));
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 401);
  EXPECT_EQ(ErrorOf(*refused), "log in to view (the dashboard's view policy is login)");
  EXPECT_EQ(Body(Api().Handle(Get("/api/session"))),
            Json::parse(R"({"user": null, "role": null, "view": false, "view_policy": "login"})"));
  EXPECT_EQ(Api().Handle(Get("/")).status, 200) << "the page itself is always served";
  const std::string token = LogIn("bob", "bob-pass");
  EXPECT_FALSE(Api().Upgrade(WithCookie(UpgradeFrom("127.0.0.1"), token)));
  EXPECT_EQ(Body(Api().Handle(WithCookie(Get("/api/session"), token))).at("view"), true);
}

TEST_F(HttpApiTest, OpenPolicyLetsAnyoneView) {
  config_.view = ViewPolicy::kOpen;
  EXPECT_FALSE(Api().Upgrade(UpgradeFrom(kRemote)));
  HttpRequest no_origin = UpgradeFrom(kRemote);
  no_origin.headers.erase("origin");
  EXPECT_FALSE(Api().Upgrade(no_origin));
  EXPECT_EQ(Body(Api().Handle(Get("/api/session", kRemote))).at("view"), true);
}

TEST(ViewPolicy, NamesRoundTrip) {
  for (ViewPolicy p : {ViewPolicy::kOpen, ViewPolicy::kLocalhost, ViewPolicy::kLogin}) {
    EXPECT_EQ(ParseViewPolicy(ViewPolicyName(p)), p);
  }
  EXPECT_FALSE(ParseViewPolicy("public"));
}

// ---- Construction and threads -----------------------------------------------------------------

TEST_F(HttpApiTest, BadConfigIsRefusedNamingTheField) {
  FakeControl control;
  FakeHealth health;
  auto clock = [] { return std::int64_t{0}; };
  HttpApiConfig c = config_;
  c.web_root = dir_ / "absent";
  try {
    HttpApi api(c, control, health, clock);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "web_root = " + (dir_ / "absent").string() +
                                         ": not a folder (give the folder of the dashboard's "
                                         "files)");
  }
  c = config_;
  c.allowed_origins = {"https://ops.example/"};
  try {
    HttpApi api(c, control, health, clock);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "allowed origin \"https://ops.example/\": expected "
              "scheme://host[:port] without a path, e.g. --allow-origin "
              "https://dash.example:8443");
  }
  c = config_;
  c.vendor_root = dir_ / "web/app.js";
  EXPECT_THROW(HttpApi(c, control, health, clock), InputError);
}

TEST_F(HttpApiTest, ServesSeveralThreadsAtOnce) {
  const std::string token = LogIn("alice", "alice-pass");
  std::atomic<int> ok{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        ok += Api().Handle(WithCookie(Get("/api/session"), token)).status == 200;
        ok += Ctl(token, "safe").status == 200;
        ok += Api()
                  .Handle(LoginRequest(t % 2 ? "alice" : "bob", t % 2 ? "alice-pass" : "bob-pass"))
                  .status == 200;
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(ok.load(), 4 * 50 * 3);
  EXPECT_EQ(control_.calls.size(), 200u);
}

}  // namespace
}  // namespace amdtdc::dashboard
