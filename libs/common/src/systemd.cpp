#include "amdtdc/common/systemd.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace amdtdc::systemd {
namespace {

bool ParseUnsigned(const char* text, unsigned long long& out) {
  if (text == nullptr || *text < '0' || *text > '9') return false;
  errno = 0;
  char* end = nullptr;
  out = std::strtoull(text, &end, 10);
  return errno == 0 && end != nullptr && *end == '\0';
}

}  // namespace

NotifySocket::NotifySocket(std::string address) : address_(std::move(address)) {
  sockaddr_un un{};
  if (address_.empty() || address_.size() >= sizeof un.sun_path) {
    throw std::runtime_error("NOTIFY_SOCKET '" + address_ +
                             "': expected a socket path or @name of at most " +
                             std::to_string(sizeof un.sun_path - 1) + " characters");
  }
  if (address_[0] != '/' && address_[0] != '@') {
    throw std::runtime_error("NOTIFY_SOCKET '" + address_ +
                             "': expected an absolute socket path or an abstract @name");
  }
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) {
    throw std::runtime_error("NOTIFY_SOCKET '" + address_ +
                             "': cannot make a socket: " + std::strerror(errno));
  }
}

NotifySocket::~NotifySocket() {
  if (fd_ >= 0) ::close(fd_);
}

NotifySocket::NotifySocket(NotifySocket&& other) noexcept
    : address_(std::move(other.address_)), fd_(std::exchange(other.fd_, -1)) {}

std::optional<NotifySocket> NotifySocket::FromEnvironment() {
  const char* a = std::getenv("NOTIFY_SOCKET");
  if (a == nullptr || *a == '\0') return std::nullopt;
  return NotifySocket(a);
}

bool NotifySocket::Send(std::string_view message) const {
  sockaddr_un un{};
  un.sun_family = AF_UNIX;
  std::memcpy(un.sun_path, address_.data(), address_.size());
  socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address_.size());
  if (address_[0] == '@') {
    un.sun_path[0] = '\0';  // abstract namespace: no terminating NUL counted
  } else {
    ++len;
  }
  const ssize_t n = ::sendto(fd_, message.data(), message.size(), MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&un), len);
  return n == static_cast<ssize_t>(message.size());
}

std::int64_t WatchdogIntervalNs(const char* usec, const char* pid_text, long own_pid) {
  unsigned long long us = 0;
  if (!ParseUnsigned(usec, us) || us == 0 || us > 3'600'000'000ULL * 24) return 0;
  if (pid_text != nullptr && *pid_text != '\0') {
    unsigned long long pid = 0;
    if (!ParseUnsigned(pid_text, pid) || pid != static_cast<unsigned long long>(own_pid)) return 0;
  }
  return static_cast<std::int64_t>(us) * 1000;
}

std::int64_t WatchdogIntervalNs() {
  return WatchdogIntervalNs(std::getenv("WATCHDOG_USEC"), std::getenv("WATCHDOG_PID"),
                            static_cast<long>(::getpid()));
}

std::string Notifier::Tick(std::int64_t now_ns, bool ready, std::int64_t loop_alive_ns,
                           std::string_view status) {
  std::string out;
  auto add = [&out](std::string_view line) {
    if (!out.empty()) out += '\n';
    out += line;
  };
  if (ready && !ready_sent_) {
    ready_sent_ = true;
    add("READY=1");
  }
  if (status != status_) {
    status_ = std::string(status);
    std::string line = "STATUS=" + status_;
    for (char& c : line) {
      if (c == '\n' || c == '\r') c = ' ';  // one notification line per variable
    }
    add(line);
  }
  if (watchdog_ns_ > 0) {
    const std::int64_t half = watchdog_ns_ / 2;
    if (last_feed_ns_ < 0 || now_ns - last_feed_ns_ >= half) {
      if (loop_alive_ns >= 0 && now_ns - loop_alive_ns < half) {
        add("WATCHDOG=1");
        last_feed_ns_ = now_ns;
      } else {
        ++withheld_;
      }
    }
  }
  return out;
}

}  // namespace amdtdc::systemd
