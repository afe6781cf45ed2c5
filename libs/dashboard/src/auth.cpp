// Roles, argon2id hashes, the users file, sessions and the login rate limit (auth.hpp).
#include "amdtdc/dashboard/auth.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "amdtdc/common/error.hpp"

namespace amdtdc::dashboard {
namespace {

constexpr std::size_t kMaxUserNameChars = 64;
constexpr std::size_t kTokenBytes = 32;
constexpr std::string_view kArgon2idPrefix = crypto_pwhash_argon2id_STRPREFIX;

void EnsureSodium() {
  static const int rc = sodium_init();  // once, thread-safe; 1 means already initialised
  if (rc < 0) throw std::runtime_error("libsodium could not initialise (sodium_init failed)");
}

// A hash of the default cost that no password is expected to match, for verifications that
// must take as long as a real one when there is no real hash to use.
const std::string& DummyHash() {
  static const std::string hash = HashPassword("amdtdc: no such user", InteractiveLimits());
  return hash;
}

// A name as an error message may show it: printable ASCII, others as \xNN, cut short.
std::string Printable(std::string_view s) {
  constexpr std::size_t kMaxShown = 40;
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '"' && c != '\\') {
      out += static_cast<char>(c);
    } else {
      std::array<char, 5> buf{};
      std::snprintf(buf.data(), buf.size(), "\\x%02x", c);
      out += buf.data();
    }
  }
  if (s.size() > kMaxShown) out += "...";
  return out;
}

bool NameChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
         c == '_' || c == '-';
}

std::optional<std::string> HashError(const User& u) {
  if (u.hash.compare(0, kArgon2idPrefix.size(), kArgon2idPrefix) != 0 ||
      u.hash.size() >= crypto_pwhash_STRBYTES) {
    return "the hash of " + u.name + " is not an argon2id hash (it must start with " +
           std::string(kArgon2idPrefix) + ")";
  }
  return std::nullopt;
}

std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string SystemError(const std::string& what, const std::filesystem::path& path) {
  return what + " " + path.string() + ": " + std::strerror(errno);
}

}  // namespace

const char* RoleName(Role role) {
  switch (role) {
    case Role::kViewer:
      return "viewer";
    case Role::kOperator:
      return "operator";
  }
  return "?";
}

std::optional<Role> ParseRole(std::string_view text) {
  if (text == "viewer") return Role::kViewer;
  if (text == "operator") return Role::kOperator;
  return std::nullopt;
}

PwhashLimits InteractiveLimits() {
  return {crypto_pwhash_argon2id_OPSLIMIT_INTERACTIVE, crypto_pwhash_argon2id_MEMLIMIT_INTERACTIVE};
}

PwhashLimits MinimumLimits() {
  return {crypto_pwhash_argon2id_OPSLIMIT_MIN, crypto_pwhash_argon2id_MEMLIMIT_MIN};
}

std::string HashPassword(std::string_view password, PwhashLimits limits) {
  EnsureSodium();
  std::array<char, crypto_pwhash_STRBYTES> out{};
  if (crypto_pwhash_str_alg(out.data(), password.data(), password.size(), limits.opslimit,
                            limits.memlimit_bytes, crypto_pwhash_ALG_ARGON2ID13) != 0) {
    throw std::runtime_error("argon2id hashing failed (out of memory, or costs opslimit " +
                             std::to_string(limits.opslimit) + ", memlimit " +
                             std::to_string(limits.memlimit_bytes) + " B out of range)");
  }
  return std::string(out.data());
}

bool VerifyPassword(std::string_view hash, std::string_view password) {
  EnsureSodium();
  if (hash.size() >= crypto_pwhash_STRBYTES) return false;
  std::array<char, crypto_pwhash_STRBYTES> str{};  // NUL-terminated, as libsodium reads it
  std::copy(hash.begin(), hash.end(), str.begin());
  return crypto_pwhash_str_verify(str.data(), password.data(), password.size()) == 0;
}

std::optional<std::string> UserNameError(std::string_view name) {
  constexpr const char* kExpected = "use 1 to 64 characters of A-Z a-z 0-9 . _ -";
  if (name.empty()) return std::string("the user name is empty: ") + kExpected;
  if (name.size() > kMaxUserNameChars) {
    return "the user name \"" + Printable(name) + "\" has " + std::to_string(name.size()) +
           " characters: " + kExpected;
  }
  for (char c : name) {
    if (!NameChar(c)) {
      return "the user name \"" + Printable(name) + "\" has the character \"" +
             Printable(std::string_view(&c, 1)) + "\": " + kExpected;
    }
  }
  return std::nullopt;
}

// ---- UsersFile ------------------------------------------------------------------------------

UsersFile UsersFile::Load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string() + ": cannot read the users file: " + std::strerror(errno) +
                     " (create it with amdtdc dashboard-user add NAME --role ROLE --users " +
                     path.string() + ")");
  }
  std::stringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path.string());
}

UsersFile UsersFile::Parse(std::string_view text, const std::string& file) {
  UsersFile out;
  std::map<std::string, int, std::less<>> first_line;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> fields = Fields(line);
    if (fields.empty() || fields[0].front() == '#') continue;
    const std::string where = Where(file, line_no);
    if (fields.size() != 3) {
      throw InputError(where + "expected NAME ROLE HASH (3 fields), found " +
                       std::to_string(fields.size()) +
                       ": write one user per line, e.g. with amdtdc dashboard-user add");
    }
    User user{std::string(fields[0]), Role::kViewer, std::string(fields[2])};
    if (auto error = UserNameError(user.name)) throw InputError(where + *error);
    const std::optional<Role> role = ParseRole(fields[1]);
    if (!role) {
      throw InputError(where + "the role of " + user.name + " is \"" + Printable(fields[1]) +
                       "\": expected operator or viewer");
    }
    user.role = *role;
    if (auto error = HashError(user)) {
      throw InputError(where + *error +
                       ": delete the line and add the user again with amdtdc "
                       "dashboard-user add " +
                       user.name + " --role " + RoleName(user.role));
    }
    if (auto it = first_line.find(user.name); it != first_line.end()) {
      throw InputError(where + "user " + user.name + " appears again (first on line " +
                       std::to_string(it->second) + "): keep one of the lines");
    }
    first_line.emplace(user.name, line_no);
    out.users_.push_back(std::move(user));
  }
  return out;
}

std::string UsersFile::Text() const {
  std::string out =
      "# amdtdc dashboard users: NAME ROLE ARGON2ID-HASH, one per line "
      "(amdtdc dashboard-user add|list|remove)\n";
  for (const User& u : users_) out += u.name + " " + RoleName(u.role) + " " + u.hash + "\n";
  return out;
}

void UsersFile::Save(const std::filesystem::path& path) const {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  std::string temp = (dir / ("." + path.filename().string() + ".XXXXXX")).string();
  const int fd = mkstemp(temp.data());  // creates with mode 0600
  if (fd < 0) throw std::runtime_error(SystemError("cannot create a temporary file for", path));
  auto fail = [&](const std::string& what) {
    const std::string message = SystemError(what, temp);
    close(fd);
    unlink(temp.c_str());
    throw std::runtime_error(message);
  };
  if (fchmod(fd, S_IRUSR | S_IWUSR) != 0) fail("cannot set mode 0600 on");
  const std::string text = Text();
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("cannot write");
    written += static_cast<std::size_t>(n);
  }
  if (fsync(fd) != 0) fail("cannot flush");
  if (close(fd) != 0) {
    const std::string message = SystemError("cannot close", temp);
    unlink(temp.c_str());
    throw std::runtime_error(message);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string message = SystemError("cannot replace", path);
    unlink(temp.c_str());
    throw std::runtime_error(message);
  }
  // The rename survives a power loss only once the folder is on disk too; best effort.
  if (const int dir_fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY); dir_fd >= 0) {
    fsync(dir_fd);
    close(dir_fd);
  }
}

bool UsersFile::Set(User user) {
  if (auto error = UserNameError(user.name)) throw InputError(*error);
  if (auto error = HashError(user)) throw InputError(*error + ": make it with HashPassword()");
  for (User& u : users_) {
    if (u.name == user.name) {
      u = std::move(user);
      return true;
    }
  }
  users_.push_back(std::move(user));
  return false;
}

bool UsersFile::Remove(std::string_view name) {
  const auto it =
      std::find_if(users_.begin(), users_.end(), [&](const User& u) { return u.name == name; });
  if (it == users_.end()) return false;
  users_.erase(it);
  return true;
}

const User* UsersFile::Find(std::string_view name) const {
  for (const User& u : users_) {
    if (u.name == name) return &u;
  }
  return nullptr;
}

std::optional<Role> UsersFile::Verify(std::string_view name, std::string_view password) const {
  const User* user = Find(name);
  if (user == nullptr) {
    // As long as a real verification: against a real hash (its result ignored), which has the
    // costs the other users' hashes have.
    VerifyPassword(users_.empty() ? DummyHash() : users_.front().hash, password);
    return std::nullopt;
  }
  if (!VerifyPassword(user->hash, password)) return std::nullopt;
  return user->role;
}

// ---- SessionStore ---------------------------------------------------------------------------

SessionStore::SessionStore(SessionConfig config) : config_(config) {
  if (config_.idle_timeout_ns <= 0) {
    throw InputError("session idle timeout = " + std::to_string(config_.idle_timeout_ns) +
                     " ns: must be > 0");
  }
  if (config_.lifetime_ns <= 0) {
    throw InputError("session lifetime = " + std::to_string(config_.lifetime_ns) +
                     " ns: must be > 0");
  }
  if (config_.max_sessions == 0) throw InputError("max_sessions = 0: must be > 0");
  EnsureSodium();
}

bool SessionStore::Expired(const Session& s, std::int64_t now_ns) const {
  return now_ns - s.last_seen_ns >= config_.idle_timeout_ns ||
         now_ns - s.created_ns >= config_.lifetime_ns;
}

std::string SessionStore::Create(const std::string& user, Role role, std::int64_t now_ns) {
  std::array<unsigned char, kTokenBytes> bytes{};
  std::array<char, 2 * kTokenBytes + 1> hex{};
  std::lock_guard lock(mutex_);
  std::erase_if(sessions_, [&](const auto& kv) { return Expired(kv.second, now_ns); });
  if (sessions_.size() >= config_.max_sessions) {
    const auto oldest = std::min_element(sessions_.begin(), sessions_.end(), [](auto& a, auto& b) {
      return a.second.last_seen_ns < b.second.last_seen_ns;
    });
    sessions_.erase(oldest);
  }
  std::string token;
  do {
    randombytes_buf(bytes.data(), bytes.size());
    sodium_bin2hex(hex.data(), hex.size(), bytes.data(), bytes.size());
    token = hex.data();
  } while (sessions_.count(token) != 0);
  sessions_.emplace(token, Session{user, role, now_ns, now_ns});
  return token;
}

std::optional<Session> SessionStore::Find(const std::string& token, std::int64_t now_ns) {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(token);
  if (it == sessions_.end()) return std::nullopt;
  if (Expired(it->second, now_ns)) {
    sessions_.erase(it);
    return std::nullopt;
  }
  it->second.last_seen_ns = std::max(it->second.last_seen_ns, now_ns);
  return it->second;
}

bool SessionStore::Remove(const std::string& token) {
  std::lock_guard lock(mutex_);
  return sessions_.erase(token) != 0;
}

std::size_t SessionStore::RemoveUser(const std::string& user) {
  std::lock_guard lock(mutex_);
  return std::erase_if(sessions_, [&](const auto& kv) { return kv.second.user == user; });
}

std::size_t SessionStore::size() const {
  std::lock_guard lock(mutex_);
  return sessions_.size();
}

// ---- LoginRateLimiter -----------------------------------------------------------------------

LoginRateLimiter::LoginRateLimiter(RateLimitConfig config) : config_(config) {
  auto positive = [](const char* field, std::int64_t v) {
    if (v <= 0) throw InputError(std::string(field) + " = " + std::to_string(v) + ": must be > 0");
  };
  positive("rate_limit.max_failures", config_.max_failures);
  positive("rate_limit.window_ns", config_.window_ns);
  positive("rate_limit.first_lockout_ns", config_.first_lockout_ns);
  positive("rate_limit.max_lockout_ns", config_.max_lockout_ns);
  positive("rate_limit.max_entries", static_cast<std::int64_t>(config_.max_entries));
  if (config_.first_lockout_ns > config_.max_lockout_ns) {
    throw InputError("rate_limit.first_lockout_ns = " + std::to_string(config_.first_lockout_ns) +
                     " must be <= max_lockout_ns = " + std::to_string(config_.max_lockout_ns));
  }
}

bool LoginRateLimiter::Forgotten(const Entry& e, std::int64_t now_ns) const {
  return now_ns >= e.locked_until_ns &&
         now_ns - e.last_ns >= std::max(config_.max_lockout_ns, config_.window_ns);
}

void LoginRateLimiter::MakeRoom(std::int64_t now_ns) {
  if (entries_.size() < config_.max_entries) return;
  std::erase_if(entries_, [&](const auto& kv) { return Forgotten(kv.second, now_ns); });
  if (entries_.size() < config_.max_entries) return;
  // Unlocked keys go before locked ones; among unlocked the stalest, among locked the one freed
  // soonest, so that a flood of new keys frees a real lockout last.
  auto rank = [&](const Entry& e) {
    const bool locked = now_ns < e.locked_until_ns;
    return std::pair(locked, locked ? e.locked_until_ns : e.last_ns);
  };
  const auto victim = std::min_element(entries_.begin(), entries_.end(), [&](auto& a, auto& b) {
    return rank(a.second) < rank(b.second);
  });
  entries_.erase(victim);
}

std::int64_t LoginRateLimiter::RetryAfterS(const std::string& key, std::int64_t now_ns) const {
  constexpr std::int64_t kNsPerS = 1'000'000'000;
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(key);
  if (it == entries_.end() || now_ns >= it->second.locked_until_ns) return 0;
  return (it->second.locked_until_ns - now_ns + kNsPerS - 1) / kNsPerS;
}

std::int64_t LoginRateLimiter::Failure(const std::string& key, std::int64_t now_ns) {
  {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end()) {
      MakeRoom(now_ns);
      it = entries_.emplace(key, Entry{}).first;
    }
    Entry& e = it->second;
    if (Forgotten(e, now_ns)) e = Entry{};
    // A failure while locked was refused before it was tried: it neither counts nor extends.
    if (now_ns >= e.locked_until_ns) {
      std::erase_if(e.failures_ns, [&](std::int64_t t) { return now_ns - t >= config_.window_ns; });
      e.failures_ns.push_back(now_ns);
      e.last_ns = now_ns;
      if (static_cast<int>(e.failures_ns.size()) >= config_.max_failures) {
        const std::int64_t lockout =
            e.next_lockout_ns > 0 ? e.next_lockout_ns : config_.first_lockout_ns;
        e.locked_until_ns = now_ns + lockout;
        e.next_lockout_ns =
            lockout > config_.max_lockout_ns / 2 ? config_.max_lockout_ns : 2 * lockout;
        e.failures_ns.clear();
        e.last_ns = e.locked_until_ns;
      }
    }
  }
  return RetryAfterS(key, now_ns);
}

void LoginRateLimiter::Success(const std::string& key) {
  std::lock_guard lock(mutex_);
  entries_.erase(key);
}

std::size_t LoginRateLimiter::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

}  // namespace amdtdc::dashboard
