#pragma once

// The coordinator of an installed site (`amdtdc site run`, docs/deploy.md): systemd starts
// every service on every host at boot; the coordinator, on the supervisor's host, starts the
// loop once every service of the site is ready, and starts again any service that systemd
// restarted. Pure logic: heartbeats and the caller's clock in, directives to send out.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace amdtdc::site {

class Coordinator {
 public:
  /// What a service's heartbeat says of it.
  enum class Phase {
    kStarting,  ///< not matched with its peers yet
    kWaiting,   ///< matched, waiting for START
    kRunning,   ///< started
    kFinished,  ///< its run ended (a service with a duration; installed ones run forever)
    kFailed,
  };

  struct Options {
    std::vector<std::string> services;       ///< every service of the site
    bool arm = true;                          ///< ARM the supervisor with the first START
    std::int64_t resend_ns = 2'000'000'000;   ///< a waiting service is sent START this often
    std::int64_t silent_ns = 3'000'000'000;   ///< no heartbeat this long: reported silent
    std::int64_t report_ns = 10'000'000'000;  ///< what is missing, this often while waiting
  };

  struct Action {
    enum class Kind {
      kStart,   ///< START to `target` ("*": every service)
      kArm,     ///< ARM to `target` (the supervisor)
      kReport,  ///< a line for the log: `text`
    };
    Kind kind;
    std::string target;
    std::string text;
  };

  /// Throws std::invalid_argument if `services` is empty.
  explicit Coordinator(Options options);

  /// A heartbeat of `service` (its pid tells a restarted process from the one before).
  /// Heartbeats of services not in the site are ignored.
  void OnHeartbeat(const std::string& service, std::uint32_t pid, Phase phase,
                   std::int64_t now_ns);

  /// What to do now. Before the loop has started: START to every service (and ARM) once all
  /// are waiting, else a report of what is missing every report_ns. After: START to each
  /// service that waits again (restarted), at most every resend_ns; a report when a service
  /// falls silent or comes back.
  std::vector<Action> Tick(std::int64_t now_ns);

  bool started() const { return started_; }
  /// The services not ready yet, with why: "plant (no heartbeat), sensor (starting)".
  std::string Missing(std::int64_t now_ns) const;
  /// START sent to single services that had restarted.
  std::uint64_t restarts_started() const { return restarts_started_; }

 private:
  struct Seen {
    bool heard = false;
    std::uint32_t pid = 0;
    Phase phase = Phase::kStarting;
    std::int64_t last_ns = 0;
    std::int64_t start_sent_ns = -1;  ///< START to it alone, last sent
    bool silent = false;              ///< reported silent
    int restarts = 0;                 ///< pid changes seen
  };
  Options options_;
  std::map<std::string, Seen> seen_;
  bool started_ = false;
  std::int64_t next_report_ns_ = 0;
  std::uint64_t restarts_started_ = 0;
};

}  // namespace amdtdc::site
