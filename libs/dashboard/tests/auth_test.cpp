#include "amdtdc/dashboard/auth.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kHour = 3600 * kS;

// Hashes at the cheapest cost, so that the tests stay fast; verifying reads the cost from the
// hash, so everything else is as in production.
std::string CheapHash(const std::string& password) {
  return HashPassword(password, MinimumLimits());
}

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "amdtdc_tests" / ("auth_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ParseError(const std::string& text) {
  try {
    UsersFile::Parse(text, "users.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Role, NamesRoundTripAndUnknownIsRefused) {
  for (Role r : {Role::kViewer, Role::kOperator}) EXPECT_EQ(ParseRole(RoleName(r)), r);
  EXPECT_STREQ(RoleName(Role::kOperator), "operator");
  EXPECT_STREQ(RoleName(Role::kViewer), "viewer");
  EXPECT_FALSE(ParseRole("admin"));
  EXPECT_FALSE(ParseRole("Operator"));
  EXPECT_FALSE(ParseRole(""));
}

TEST(Password, DefaultCostIsInteractiveArgon2id) {
  const std::string hash = HashPassword("correct horse");
  EXPECT_EQ(hash.rfind("$argon2id$v=19$m=65536,t=2,p=1$", 0), 0u) << hash;
  EXPECT_TRUE(VerifyPassword(hash, "correct horse"));
  EXPECT_EQ(InteractiveLimits().opslimit, 2u);
  EXPECT_EQ(InteractiveLimits().memlimit_bytes, 64u * 1024 * 1024);
}

TEST(Password, RoundTripsAndRefusesAWrongOne) {
  const std::string hash = CheapHash("s3cret pass");
  EXPECT_EQ(hash.rfind("$argon2id$", 0), 0u);
  EXPECT_TRUE(VerifyPassword(hash, "s3cret pass"));
  EXPECT_FALSE(VerifyPassword(hash, "s3cret pasS"));
  EXPECT_FALSE(VerifyPassword(hash, ""));
  EXPECT_FALSE(VerifyPassword(hash, std::string("s3cret pass\0", 12)));
  EXPECT_NE(CheapHash("s3cret pass"), hash) << "every hash has its own salt";
}

TEST(Password, MalformedHashVerifiesNothing) {
  EXPECT_FALSE(VerifyPassword("", "x"));
  EXPECT_FALSE(VerifyPassword("$argon2id$garbage", "x"));
  EXPECT_FALSE(VerifyPassword(std::string(500, 'a'), "x"));
}

TEST(UserName, AcceptsTheDocumentedCharactersOnly) {
  EXPECT_FALSE(UserNameError("alice"));
  EXPECT_FALSE(UserNameError("A.b_c-9"));
  EXPECT_FALSE(UserNameError(std::string(64, 'x')));
  EXPECT_EQ(*UserNameError(""),
            "the user name is empty: use 1 to 64 characters of A-Z a-z 0-9 . _ -");
  EXPECT_EQ(*UserNameError(std::string(65, 'x')),
            "the user name \"" + std::string(40, 'x') +
                "...\" has 65 characters: use 1 to 64 characters of A-Z a-z 0-9 . _ -");
  EXPECT_EQ(*UserNameError("a b"),
            "the user name \"a b\" has the character \" \": use 1 to 64 characters of A-Z a-z "
            "0-9 . _ -");
  EXPECT_TRUE(UserNameError("ü"));
  EXPECT_TRUE(UserNameError("a/b"));
}

TEST(UsersFile, ParsesUsersSkippingCommentsAndBlankLines) {
  const std::string a = CheapHash("alice-pass"), b = CheapHash("bob-pass");
  const UsersFile users = UsersFile::Parse(
      "# users\n\n  alice operator " + a + "\r\n\tbob\tviewer\t" + b + "\n   # indented comment\n",
      "users.txt");
  ASSERT_EQ(users.users().size(), 2u);
  EXPECT_EQ(users.users()[0].name, "alice");
  EXPECT_EQ(users.users()[0].role, Role::kOperator);
  EXPECT_EQ(users.users()[0].hash, a);
  EXPECT_EQ(users.users()[1].name, "bob");
  EXPECT_EQ(users.users()[1].role, Role::kViewer);
  EXPECT_EQ(users.Verify("alice", "alice-pass"), Role::kOperator);
  EXPECT_EQ(users.Verify("bob", "bob-pass"), Role::kViewer);
}

TEST(UsersFile, ErrorsNameFileLineAndFix) {
  const std::string h = CheapHash("pw");
  EXPECT_EQ(ParseError("# c\nalice operator\n"),
            "users.txt:2: expected NAME ROLE HASH (3 fields), found 2: write one user per line, "
            "e.g. with amdtdc dashboard-user add");
  EXPECT_EQ(ParseError("al!ce operator " + h + "\n"),
            "users.txt:1: the user name \"al!ce\" has the character \"!\": use 1 to 64 "
            "characters of A-Z a-z 0-9 . _ -");
  EXPECT_EQ(ParseError("\nalice admin " + h + "\n"),
            "users.txt:2: the role of alice is \"admin\": expected operator or viewer");
  EXPECT_EQ(ParseError("alice operator $2y$10$bcrypthash\n"),
            "users.txt:1: the hash of alice is not an argon2id hash (it must start with "
            "$argon2id$): delete the line and add the user again with amdtdc dashboard-user add "
            "alice --role operator");
  EXPECT_EQ(ParseError("alice operator " + h + "\nbob viewer " + h + "\nalice viewer " + h),
            "users.txt:3: user alice appears again (first on line 1): keep one of the lines");
}

TEST(UsersFile, LoadOfAMissingFileSaysHowToCreateIt) {
  const fs::path dir = TempDir("missing");
  try {
    UsersFile::Load(dir / "nope.txt");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "nope.txt").string() +
                  ": cannot read the users file: No such file or directory (create it with "
                  "amdtdc dashboard-user add NAME --role ROLE --users " +
                  (dir / "nope.txt").string() + ")");
  }
}

TEST(UsersFile, LoadErrorsCarryThePath) {
  const fs::path dir = TempDir("bad");
  std::ofstream(dir / "users.txt") << "# ok\nalice root x\n";
  try {
    UsersFile::Load(dir / "users.txt");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "users.txt").string() +
                                         ":2: the role of alice is \"root\": expected operator "
                                         "or viewer");
  }
}

TEST(UsersFile, SavesAtomicallyWithMode0600AndLoadsBack) {
  const fs::path dir = TempDir("save");
  const fs::path path = dir / "users.txt";
  UsersFile users;
  EXPECT_FALSE(users.Set({"alice", Role::kOperator, CheapHash("alice-pass")}));
  EXPECT_FALSE(users.Set({"bob", Role::kViewer, CheapHash("bob-pass")}));
  users.Save(path);
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);

  // Saving again replaces the file and leaves no temporary file behind.
  EXPECT_TRUE(users.Set({"bob", Role::kOperator, CheapHash("bob-new")}));
  users.Save(path);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);

  const UsersFile loaded = UsersFile::Load(path);
  ASSERT_EQ(loaded.users().size(), 2u);
  EXPECT_EQ(loaded.Text(), users.Text());
  EXPECT_EQ(loaded.Verify("bob", "bob-new"), Role::kOperator);
  EXPECT_FALSE(loaded.Verify("bob", "bob-pass"));
  EXPECT_EQ(ReadAll(path), users.Text());
}

TEST(UsersFile, SaveIntoAMissingFolderNamesIt) {
  const fs::path dir = TempDir("nofolder");
  UsersFile users;
  EXPECT_THROW(users.Save(dir / "absent" / "users.txt"), std::runtime_error);
}

TEST(UsersFile, SetValidatesRemoveAndFind) {
  UsersFile users;
  EXPECT_THROW(users.Set({"bad name", Role::kViewer, CheapHash("x")}), InputError);
  EXPECT_THROW(users.Set({"carol", Role::kViewer, "plaintext"}), InputError);
  EXPECT_TRUE(users.empty());
  users.Set({"carol", Role::kViewer, CheapHash("x")});
  ASSERT_NE(users.Find("carol"), nullptr);
  EXPECT_EQ(users.Find("carol")->role, Role::kViewer);
  EXPECT_EQ(users.Find("dave"), nullptr);
  EXPECT_FALSE(users.Remove("dave"));
  EXPECT_TRUE(users.Remove("carol"));
  EXPECT_TRUE(users.empty());
}

TEST(UsersFile, VerifyRefusesUnknownNamesAndWrongPasswords) {
  UsersFile users;
  EXPECT_FALSE(users.Verify("alice", "anything")) << "no users: the dummy hash answers";
  users.Set({"alice", Role::kOperator, CheapHash("alice-pass")});
  EXPECT_EQ(users.Verify("alice", "alice-pass"), Role::kOperator);
  EXPECT_FALSE(users.Verify("alice", "wrong"));
  EXPECT_FALSE(users.Verify("mallory", "alice-pass")) << "another user's password is no key";
  EXPECT_FALSE(users.Verify("Alice", "alice-pass"));
}

// ---- Sessions --------------------------------------------------------------------------------

TEST(SessionStore, TokensAre64HexCharactersAndDistinct) {
  SessionStore store;
  std::set<std::string> tokens;
  for (int i = 0; i < 50; ++i) {
    const std::string t = store.Create("alice", Role::kOperator, 0);
    ASSERT_EQ(t.size(), 64u);
    EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos) << t;
    tokens.insert(t);
  }
  EXPECT_EQ(tokens.size(), 50u);
  EXPECT_EQ(store.size(), 50u);
}

TEST(SessionStore, FindsALiveSessionAndMarksItSeen) {
  SessionStore store;
  const std::string t = store.Create("alice", Role::kOperator, 5 * kS);
  const auto s = store.Find(t, 7 * kS);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->user, "alice");
  EXPECT_EQ(s->role, Role::kOperator);
  EXPECT_EQ(s->created_ns, 5 * kS);
  EXPECT_EQ(s->last_seen_ns, 7 * kS);
  EXPECT_FALSE(store.Find("nope", 7 * kS));
  EXPECT_FALSE(store.Find("", 7 * kS));
}

TEST(SessionStore, ExpiresAfterTheIdleTimeout) {
  SessionStore store;  // 8 h idle
  const std::string t = store.Create("alice", Role::kViewer, 0);
  EXPECT_TRUE(store.Find(t, 8 * kHour - 1)) << "seen just before the timeout";
  EXPECT_TRUE(store.Find(t, 16 * kHour - 2)) << "the idle time counts from the last request";
  EXPECT_FALSE(store.Find(t, 24 * kHour - 2));
  EXPECT_EQ(store.size(), 0u) << "an expired session is removed";
  EXPECT_FALSE(store.Find(t, 16 * kHour - 2));
}

TEST(SessionStore, ExpiresAfterTheLifetimeHoweverBusy) {
  SessionStore store({.idle_timeout_ns = 8 * kHour, .lifetime_ns = 24 * kHour, .max_sessions = 8});
  const std::string t = store.Create("alice", Role::kOperator, 0);
  for (std::int64_t h = 1; h < 24; ++h) ASSERT_TRUE(store.Find(t, h * kHour)) << h;
  EXPECT_TRUE(store.Find(t, 24 * kHour - 1));
  EXPECT_FALSE(store.Find(t, 24 * kHour));
}

TEST(SessionStore, BoundDropsTheLeastRecentlySeen) {
  SessionStore store({.idle_timeout_ns = kHour, .lifetime_ns = 2 * kHour, .max_sessions = 3});
  const std::string a = store.Create("a", Role::kViewer, 1);
  const std::string b = store.Create("b", Role::kViewer, 2);
  const std::string c = store.Create("c", Role::kViewer, 3);
  ASSERT_TRUE(store.Find(a, 4));  // a is now the most recently seen
  const std::string d = store.Create("d", Role::kViewer, 5);
  EXPECT_EQ(store.size(), 3u);
  EXPECT_TRUE(store.Find(a, 6));
  EXPECT_FALSE(store.Find(b, 6));
  EXPECT_TRUE(store.Find(c, 6));
  EXPECT_TRUE(store.Find(d, 6));
}

TEST(SessionStore, CreateDropsExpiredSessionsFirst) {
  SessionStore store({.idle_timeout_ns = kHour, .lifetime_ns = 2 * kHour, .max_sessions = 2});
  const std::string a = store.Create("a", Role::kViewer, 0);
  const std::string b = store.Create("b", Role::kViewer, 30 * 60 * kS);
  store.Create("c", Role::kViewer, kHour + 1);  // a expired: b stays
  EXPECT_TRUE(store.Find(b, kHour + 2));
  EXPECT_EQ(store.size(), 2u);
}

TEST(SessionStore, RemoveAndRemoveUser) {
  SessionStore store;
  const std::string a1 = store.Create("alice", Role::kOperator, 0);
  store.Create("alice", Role::kOperator, 0);
  const std::string b = store.Create("bob", Role::kViewer, 0);
  EXPECT_TRUE(store.Remove(a1));
  EXPECT_FALSE(store.Remove(a1));
  store.Create("alice", Role::kOperator, 0);
  EXPECT_EQ(store.RemoveUser("alice"), 2u);
  EXPECT_EQ(store.size(), 1u);
  EXPECT_TRUE(store.Find(b, 1));
}

TEST(SessionStore, RefusesNonPositiveTimeouts) {
  EXPECT_THROW(SessionStore({.idle_timeout_ns = 0}), InputError);
  EXPECT_THROW(SessionStore({.idle_timeout_ns = kS, .lifetime_ns = -1}), InputError);
  EXPECT_THROW(SessionStore({.idle_timeout_ns = kS, .lifetime_ns = kS, .max_sessions = 0}),
               InputError);
}

// ---- Rate limit -----------------------------------------------------------------------------

// Fails `key` max_failures times at `t_ns` and returns the lockout it earned, s.
std::int64_t LockOut(LoginRateLimiter& limiter, const std::string& key, std::int64_t t_ns) {
  std::int64_t retry = 0;
  for (int i = 0; i < 5; ++i) retry = limiter.Failure(key, t_ns);
  return retry;
}

TEST(LoginRateLimiter, LocksAfterFiveFailuresWithinAMinute) {
  LoginRateLimiter limiter;
  for (int i = 0; i < 4; ++i) EXPECT_EQ(limiter.Failure("1.2.3.4", i * 10 * kS), 0) << i;
  EXPECT_EQ(limiter.RetryAfterS("1.2.3.4", 40 * kS), 0);
  EXPECT_EQ(limiter.Failure("1.2.3.4", 50 * kS), 60);
  EXPECT_EQ(limiter.RetryAfterS("1.2.3.4", 80 * kS), 30);
  EXPECT_EQ(limiter.RetryAfterS("1.2.3.4", 80 * kS + kS / 2), 30) << "rounded up";
  EXPECT_EQ(limiter.RetryAfterS("1.2.3.4", 110 * kS - 1), 1);
  EXPECT_EQ(limiter.RetryAfterS("1.2.3.4", 110 * kS), 0);
  EXPECT_EQ(limiter.RetryAfterS("5.6.7.8", 80 * kS), 0) << "keys are separate";
}

TEST(LoginRateLimiter, FailuresOutsideTheWindowDoNotAddUp) {
  LoginRateLimiter limiter;
  for (int i = 0; i < 20; ++i) EXPECT_EQ(limiter.Failure("k", i * 15 * kS), 0) << i;
}

TEST(LoginRateLimiter, FailuresWhileLockedNeitherCountNorExtend) {
  LoginRateLimiter limiter;
  ASSERT_EQ(LockOut(limiter, "k", 0), 60);
  for (int i = 0; i < 10; ++i) limiter.Failure("k", 30 * kS);
  EXPECT_EQ(limiter.RetryAfterS("k", 30 * kS), 30);
  EXPECT_EQ(limiter.RetryAfterS("k", 60 * kS), 0);
}

TEST(LoginRateLimiter, LockoutDoublesUpToFifteenMinutes) {
  LoginRateLimiter limiter;
  std::int64_t t = 0;
  for (std::int64_t expected : {60, 120, 240, 480, 900, 900}) {
    EXPECT_EQ(LockOut(limiter, "k", t), expected);
    t += expected * kS;
    EXPECT_EQ(limiter.RetryAfterS("k", t), 0);
  }
}

TEST(LoginRateLimiter, SuccessResetsTheDoubling) {
  LoginRateLimiter limiter;
  ASSERT_EQ(LockOut(limiter, "k", 0), 60);
  ASSERT_EQ(LockOut(limiter, "k", 60 * kS), 120);
  limiter.Success("k");
  EXPECT_EQ(limiter.RetryAfterS("k", 61 * kS), 0) << "a success also lifts the lock";
  EXPECT_EQ(LockOut(limiter, "k", 200 * kS), 60);
}

TEST(LoginRateLimiter, AQuietKeyIsForgotten) {
  LoginRateLimiter limiter;
  ASSERT_EQ(LockOut(limiter, "k", 0), 60);
  // Quiet for 15 min after the lock ended: the doubling starts again.
  EXPECT_EQ(LockOut(limiter, "k", 60 * kS + 15 * 60 * kS), 60);
}

TEST(LoginRateLimiter, MemoryIsBoundedAndLockedKeysAreEvictedLast) {
  LoginRateLimiter limiter({.max_entries = 3});
  ASSERT_EQ(LockOut(limiter, "locked", 0), 60);
  limiter.Failure("a", kS);
  limiter.Failure("b", 2 * kS);
  limiter.Failure("c", 3 * kS);  // evicts a: unlocked and stalest
  limiter.Failure("d", 4 * kS);  // evicts b
  EXPECT_EQ(limiter.size(), 3u);
  EXPECT_EQ(limiter.RetryAfterS("locked", 5 * kS), 55);
  for (int i = 0; i < 100; ++i) limiter.Failure("flood" + std::to_string(i), 6 * kS);
  EXPECT_EQ(limiter.size(), 3u);
  EXPECT_EQ(limiter.RetryAfterS("locked", 7 * kS), 53) << "a flood of new keys frees no lock";
}

TEST(LoginRateLimiter, RefusesABadConfig) {
  EXPECT_THROW(LoginRateLimiter({.max_failures = 0}), InputError);
  EXPECT_THROW(LoginRateLimiter({.window_ns = 0}), InputError);
  EXPECT_THROW(LoginRateLimiter({.first_lockout_ns = 20 * 60 * kS}), InputError);
  EXPECT_THROW(LoginRateLimiter({.max_entries = 0}), InputError);
}

}  // namespace
}  // namespace amdtdc::dashboard
