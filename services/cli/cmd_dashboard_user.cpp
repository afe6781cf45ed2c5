// amdtdc dashboard-user add|list|remove: the dashboard's users file (auth.hpp), with argon2id
// hashes of passwords read from stdin.
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include "amdtdc/common/error.hpp"
#include "amdtdc/dashboard/auth.hpp"
#include "commands.hpp"

namespace amdtdc::cli {
namespace {

namespace fs = std::filesystem;
using dashboard::Role;
using dashboard::UsersFile;

termios g_saved_terminal{};

// Ctrl-C at the prompt must not leave the terminal without echo.
void RestoreTerminalAndDie(int sig) {
  tcsetattr(STDIN_FILENO, TCSANOW, &g_saved_terminal);
  signal(sig, SIG_DFL);
  raise(sig);
}

// One line from the terminal without echo; the prompt goes to stderr.
std::string PromptHidden(const char* prompt) {
  std::fprintf(stderr, "%s", prompt);
  std::fflush(stderr);
  const bool quiet = tcgetattr(STDIN_FILENO, &g_saved_terminal) == 0;
  if (quiet) {
    termios no_echo = g_saved_terminal;
    no_echo.c_lflag &= ~static_cast<tcflag_t>(ECHO);
    signal(SIGINT, RestoreTerminalAndDie);
    signal(SIGTERM, RestoreTerminalAndDie);
    tcsetattr(STDIN_FILENO, TCSAFLUSH, &no_echo);
  }
  std::string line;
  std::getline(std::cin, line);
  if (quiet) {
    tcsetattr(STDIN_FILENO, TCSAFLUSH, &g_saved_terminal);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
  }
  std::fprintf(stderr, "\n");
  return line;
}

std::size_t Utf8Chars(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += (static_cast<unsigned char>(c) & 0xC0u) != 0x80u;
  return n;
}

// The password: one line of stdin (prompted twice without echo on a terminal).
std::string ReadPassword(const std::string& name) {
  std::string password;
  if (isatty(STDIN_FILENO)) {
    password = PromptHidden(("password for " + name + ": ").c_str());
    if (PromptHidden("again: ") != password) {
      throw InputError("the two passwords differ: nothing was changed");
    }
  } else {
    std::getline(std::cin, password);
  }
  if (!password.empty() && password.back() == '\r') password.pop_back();
  if (password.empty()) {
    throw InputError("no password: give it as one line on stdin (at least " +
                     std::to_string(dashboard::kMinPasswordChars) + " characters)");
  }
  if (Utf8Chars(password) < dashboard::kMinPasswordChars) {
    throw InputError("the password has " + std::to_string(Utf8Chars(password)) +
                     " characters: at least " + std::to_string(dashboard::kMinPasswordChars) +
                     " are needed");
  }
  if (password.size() > dashboard::kMaxPasswordBytes) {
    throw InputError("the password has " + std::to_string(password.size()) + " bytes: at most " +
                     std::to_string(dashboard::kMaxPasswordBytes));
  }
  return password;
}

int Add(const DashboardUserOptions& o) {
  if (auto error = dashboard::UserNameError(o.name)) throw InputError(*error);
  const std::optional<Role> role = dashboard::ParseRole(o.role);
  if (!role) throw InputError("--role " + o.role + ": expected operator or viewer");
  UsersFile users = fs::exists(o.users) ? UsersFile::Load(o.users) : UsersFile{};
  if (users.Find(o.name) != nullptr && !o.replace) {
    std::fprintf(stderr,
                 "amdtdc: error: user %s is already in %s: add --replace to set a new password "
                 "and role\n",
                 o.name.c_str(), o.users.c_str());
    return 1;
  }
  const std::string password = ReadPassword(o.name);
  const bool replaced = users.Set({o.name, *role, dashboard::HashPassword(password)});
  users.Save(o.users);
  std::printf(replaced ? "replaced %s (%s) in %s\n" : "added %s (%s) to %s\n", o.name.c_str(),
              dashboard::RoleName(*role), o.users.c_str());
  return 0;
}

int List(const DashboardUserOptions& o) {
  const UsersFile users = UsersFile::Load(o.users);
  if (users.empty()) std::printf("no users in %s\n", o.users.c_str());
  for (const dashboard::User& u : users.users()) {
    std::printf("%-24s %s\n", u.name.c_str(), dashboard::RoleName(u.role));
  }
  return 0;
}

int Remove(const DashboardUserOptions& o) {
  UsersFile users = UsersFile::Load(o.users);
  if (!users.Remove(o.name)) {
    std::fprintf(stderr, "amdtdc: error: no user %s in %s\n", o.name.c_str(), o.users.c_str());
    return 1;
  }
  users.Save(o.users);
  std::printf("removed %s from %s\n", o.name.c_str(), o.users.c_str());
  return 0;
}

}  // namespace

int DashboardUser(const DashboardUserOptions& o) {
  if (o.action == "add") return Add(o);
  if (o.action == "list") return List(o);
  if (o.action == "remove") return Remove(o);
  throw InputError("dashboard-user " + o.action + ": expected add, list or remove");
}

}  // namespace amdtdc::cli
