#pragma once

// A service under systemd (`amdtdc site install`, docs/deploy.md): the notification protocol
// of Type=notify units (READY=1, STATUS=, WATCHDOG=1 datagrams to $NOTIFY_SOCKET), without
// libsystemd. The decisions (when to say READY, when to feed the watchdog) are a pure class
// driven by the caller's clock; the socket only sends.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace amdtdc::systemd {

/// The datagram socket systemd listens on for one service ($NOTIFY_SOCKET: a path, or an
/// abstract name written "@name"). Not copyable; closes its descriptor.
class NotifySocket {
 public:
  /// Opens a socket to `address`. Throws std::runtime_error naming the address if the
  /// address is empty or too long, or no socket can be made.
  explicit NotifySocket(std::string address);
  ~NotifySocket();
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  /// The socket of $NOTIFY_SOCKET, or nullopt when the variable is unset or empty (not
  /// started by systemd, or not Type=notify).
  static std::optional<NotifySocket> FromEnvironment();

  /// Sends one notification ("READY=1\nSTATUS=..."). Never blocks; false if it was not sent
  /// (systemd gone). Thread-safe.
  bool Send(std::string_view message) const;
  const std::string& address() const { return address_; }

  NotifySocket(NotifySocket&& other) noexcept;

 private:
  std::string address_;
  int fd_ = -1;
};

/// The watchdog interval systemd asks of this process: $WATCHDOG_USEC as nanoseconds when
/// $WATCHDOG_PID is unset or is this process's pid; 0 when there is no watchdog or the
/// variables are malformed.
std::int64_t WatchdogIntervalNs();
/// The same from given values (tests): `usec` and `pid_text` as the variables would hold them.
std::int64_t WatchdogIntervalNs(const char* usec, const char* pid_text, long own_pid);

/// When to notify. Tick() it from a thread that runs regularly (the heartbeat's, every
/// 100 ms); the service's loop marks each round with its clock (Counters::Alive). It says:
///  - READY=1 once, when the service is ready (matched with its peers);
///  - WATCHDOG=1 every half watchdog interval, but only while the loop went round within
///    that half interval: a loop that hangs stops the feeding and systemd restarts the
///    service after the interval, however well its other threads run;
///  - STATUS= whenever the status sentence changes.
class Notifier {
 public:
  /// watchdog_ns: systemd's interval (WatchdogIntervalNs()), 0 for no watchdog.
  explicit Notifier(std::int64_t watchdog_ns) : watchdog_ns_(watchdog_ns) {}

  /// The notification to send now ("" for none). `loop_alive_ns`: the clock when the
  /// service's loop last went round (< 0: never).
  std::string Tick(std::int64_t now_ns, bool ready, std::int64_t loop_alive_ns,
                   std::string_view status);

  bool ready_sent() const { return ready_sent_; }
  /// Feeds withheld because the loop had not gone round.
  std::uint64_t withheld() const { return withheld_; }

 private:
  std::int64_t watchdog_ns_;
  bool ready_sent_ = false;
  std::int64_t last_feed_ns_ = -1;
  std::uint64_t withheld_ = 0;
  std::string status_;
};

}  // namespace amdtdc::systemd
