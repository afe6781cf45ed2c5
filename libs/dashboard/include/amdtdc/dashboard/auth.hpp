#pragma once

// The dashboard's operators: roles, argon2id password hashes (libsodium), the users file, login
// sessions and the login rate limit. Pure logic: no sockets, and no clock reads — every time is
// an int64 in nanoseconds passed in by the caller, so tests run in simulated time.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace amdtdc::dashboard {

/// What a logged-in user may do: a viewer watches; an operator also arms, safes and resumes.
enum class Role : std::uint8_t { kViewer, kOperator };

/// "viewer" or "operator".
const char* RoleName(Role role);
/// The role named `text` (as RoleName writes it), nullopt for anything else.
std::optional<Role> ParseRole(std::string_view text);

// ---- Password hashes ------------------------------------------------------------------------

/// Costs of argon2id (libsodium's crypto_pwhash). A hash records its own costs, so verifying
/// never needs these.
struct PwhashLimits {
  std::uint64_t opslimit = 0;
  std::size_t memlimit_bytes = 0;
};
/// libsodium's OPSLIMIT_INTERACTIVE / MEMLIMIT_INTERACTIVE (2 passes, 64 MiB): the default.
PwhashLimits InteractiveLimits();
/// The cheapest costs libsodium accepts (1 pass, 8 KiB). For tests only: never for real users.
PwhashLimits MinimumLimits();

/// Longest password accepted anywhere (login body, CLI), bytes.
inline constexpr std::size_t kMaxPasswordBytes = 1024;
/// Shortest password the CLI accepts, characters (UTF-8 code points).
inline constexpr std::size_t kMinPasswordChars = 8;

/// The argon2id hash string of `password` ("$argon2id$v=19$m=...,t=...,p=1$salt$hash") with a
/// fresh random salt. Throws std::runtime_error if libsodium cannot initialise or runs out of
/// memory.
std::string HashPassword(std::string_view password, PwhashLimits limits = InteractiveLimits());
/// True when `password` matches `hash` (a HashPassword() string); false for a wrong password or
/// a malformed hash. Takes as long as the hash's costs say, whatever the answer.
bool VerifyPassword(std::string_view hash, std::string_view password);

// ---- Users file -----------------------------------------------------------------------------

struct User {
  std::string name;  ///< 1–64 characters of [A-Za-z0-9._-]
  Role role = Role::kViewer;
  std::string hash;  ///< argon2id hash string, starts with "$argon2id$"
};

/// Why `name` is not a valid user name (1–64 characters of [A-Za-z0-9._-]), or nullopt if it is.
std::optional<std::string> UserNameError(std::string_view name);

/// The users who may log in to the dashboard.
///
/// File format (UTF-8 text, written by `amdtdc dashboard-user add`): one user per line,
/// three fields separated by spaces or tabs,
///
///     # comment
///     NAME ROLE ARGON2ID-HASH
///     alice operator $argon2id$v=19$m=65536,t=2,p=1$c2FsdHNhbHQ$aGFzaGhhc2g...
///
/// NAME as UserNameError() accepts, unique; ROLE `operator` or `viewer`; the hash as
/// HashPassword() writes it. Blank lines and lines whose first non-blank character is `#` are
/// ignored. The file holds hashes, not passwords, but is still saved with mode 0600.
///
/// Not synchronised: const members may be called from several threads at once, mutators not.
class UsersFile {
 public:
  UsersFile() = default;

  /// Reads and validates `path`. Throws amdtdc::InputError naming `path:line`, the field and
  /// the fix, or `path` when the file cannot be read.
  static UsersFile Load(const std::filesystem::path& path);
  /// Validates the text of a users file; `file` names it in errors.
  static UsersFile Parse(std::string_view text, const std::string& file);

  /// Writes the file atomically (a temporary file in the same folder, mode 0600, then renamed
  /// over `path`). Throws std::runtime_error naming the file and the system's reason.
  void Save(const std::filesystem::path& path) const;
  /// The file's text, as Save() writes it.
  std::string Text() const;

  /// Adds `user`, or replaces the user of that name (returns true then). Throws
  /// amdtdc::InputError for an invalid name or a hash that is not argon2id.
  bool Set(User user);
  /// Removes the user; false when there is none of that name.
  bool Remove(std::string_view name);

  /// The user of that name, or nullptr.
  const User* Find(std::string_view name) const;
  const std::vector<User>& users() const { return users_; }
  bool empty() const { return users_.empty(); }

  /// The role of `name` if `password` is theirs, else nullopt. An unknown name costs one
  /// argon2id verification too (against a real user's hash, or a dummy of interactive cost when
  /// there is none), so the time taken does not tell which names exist.
  std::optional<Role> Verify(std::string_view name, std::string_view password) const;

 private:
  std::vector<User> users_;  // in file order
};

// ---- Sessions -------------------------------------------------------------------------------

struct SessionConfig {
  std::int64_t idle_timeout_ns = 8LL * 3600 * 1'000'000'000;  ///< since the last request
  std::int64_t lifetime_ns = 24LL * 3600 * 1'000'000'000;     ///< since the login
  std::size_t max_sessions = 1024;  ///< beyond: the least recently seen session is dropped
};

struct Session {
  std::string user;
  Role role = Role::kViewer;
  std::int64_t created_ns = 0;
  std::int64_t last_seen_ns = 0;
};

/// Logged-in sessions, keyed by a random token (32 bytes from randombytes_buf, as 64 lower-case
/// hex characters) that the client holds in a cookie. Thread-safe.
class SessionStore {
 public:
  /// Throws amdtdc::InputError when a timeout is <= 0 or max_sessions is 0.
  explicit SessionStore(SessionConfig config = {});

  /// A new session for `user`; returns its token. Drops expired sessions, then, when
  /// max_sessions are held, the least recently seen one.
  std::string Create(const std::string& user, Role role, std::int64_t now_ns);
  /// The session of `token` if it is live at `now_ns` (seen within idle_timeout_ns and created
  /// within lifetime_ns), and marks it seen now. An expired session is removed.
  std::optional<Session> Find(const std::string& token, std::int64_t now_ns);
  /// Ends the session; false when there was none.
  bool Remove(const std::string& token);
  /// Ends every session of `user` (e.g. after their role changed).
  std::size_t RemoveUser(const std::string& user);
  std::size_t size() const;

 private:
  bool Expired(const Session& s, std::int64_t now_ns) const;

  SessionConfig config_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Session> sessions_;
};

// ---- Login rate limit -----------------------------------------------------------------------

struct RateLimitConfig {
  int max_failures = 5;  ///< failures within window_ns that lock
  std::int64_t window_ns = 60LL * 1'000'000'000;
  std::int64_t first_lockout_ns = 60LL * 1'000'000'000;  ///< doubles on every further lockout
  std::int64_t max_lockout_ns = 15LL * 60 * 1'000'000'000;
  std::size_t max_entries = 4096;  ///< keys tracked at most (memory bound)
};

/// Failed logins per key (a peer address, a user name). After max_failures failures within
/// window_ns the key is locked for first_lockout_ns; each further lockout doubles it, up to
/// max_lockout_ns. A success clears the key. A key quiet for max_lockout_ns after its last
/// failure and the end of its lockout (window_ns if that is longer) is forgotten: its doubling
/// starts again. Thread-safe.
///
/// Memory stays bounded: when max_entries keys are tracked, a new key evicts first a forgotten
/// one, then the one that is not locked with the oldest failure, then the locked one whose lock
/// ends first.
class LoginRateLimiter {
 public:
  /// Throws amdtdc::InputError for a non-positive count, time or max_entries, or
  /// first_lockout_ns > max_lockout_ns.
  explicit LoginRateLimiter(RateLimitConfig config = {});

  /// Seconds until `key` may try again (rounded up), 0 when it may now.
  std::int64_t RetryAfterS(const std::string& key, std::int64_t now_ns) const;
  /// Counts a failed login of `key`; returns RetryAfterS after it.
  std::int64_t Failure(const std::string& key, std::int64_t now_ns);
  /// A successful login: forgets `key`.
  void Success(const std::string& key);
  std::size_t size() const;

 private:
  struct Entry {
    std::vector<std::int64_t> failures_ns;  // within the window, oldest first
    std::int64_t locked_until_ns = 0;
    std::int64_t next_lockout_ns = 0;
    std::int64_t last_ns = 0;  // last failure or lock end, whichever is later
  };
  bool Forgotten(const Entry& e, std::int64_t now_ns) const;
  void MakeRoom(std::int64_t now_ns);

  RateLimitConfig config_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Entry> entries_;
};

}  // namespace amdtdc::dashboard
