#pragma once

#include <atomic>
#include <string>
#include <sys/types.h>
#include <vector>

namespace amdtdc::cli {

/// The five service processes of a distributed run, started and stopped by `amdtdc launch`.
class ProcessGroup {
 public:
  struct Child {
    std::string name;  ///< "plant", ...
    pid_t pid = -1;
    bool running = false;
    int exit_code = 0;     ///< if it exited
    int signal = 0;        ///< if a signal ended it
    std::string log_file;  ///< its stdout and stderr
    std::string exe;       ///< executable name, e.g. "amdtdc-controller"
    std::vector<std::string> args;
    bool expected_exit = false;  ///< ended by an injected fault: not a failure
    /// Watches the run without being part of it (the dashboard): its end is reported on
    /// stderr and the run goes on.
    bool observer = false;
  };

  /// What Poll found.
  struct Ended {
    int user_signal = 0;          ///< the user's SIGINT/SIGTERM if it came; then nothing died
    const Child* died = nullptr;  ///< else the first child that ended unexpectedly, if any
  };

  /// Children from the launcher's own folder (build/bin).
  ProcessGroup();
  /// Children from exe_dir (tests: "/bin").
  explicit ProcessGroup(std::string exe_dir);
  ~ProcessGroup();
  /// Starts EXE_DIR/amdtdc-NAME ARGS... with output to log_file; dies with the launcher.
  /// exe: the executable's name if not amdtdc-NAME. A restarted service's log is appended to.
  void Start(const std::string& name, const std::vector<std::string>& args,
             const std::string& log_file, const std::string& exe = {}, bool observer = false);
  /// Reaps children that have ended; returns the first one found that ended since the last
  /// call and was not expected to (see Kill).
  const Child* Reap();
  /// The launcher's check: the user's signal flag first, then Reap, then the flag again, so
  /// that a child that ended of the same Ctrl-C (the services exit 0 on SIGINT) is never
  /// reported as having died. Once the flag is set every child's end counts as expected.
  Ended Poll(const std::atomic<int>& user_signal);
  /// The running child called name, or nullptr.
  Child* Find(const std::string& name);
  /// Sends sig to the running child `name` (SIGKILL marks its end as expected; SIGTERM and
  /// SIGKILL are followed by SIGCONT, as in StopAll). False if none.
  bool Signal(const std::string& name, int sig);
  /// SIGKILL to `name`, then starts it again with the same arguments.
  void Restart(const std::string& name);
  /// SIGTERM to every running child, then waits up to grace_ms, then SIGKILL. Each signal is
  /// followed by SIGCONT, so that a stopped child (a `stop` fault) can act on it.
  void StopAll(int grace_ms);
  /// Waits up to timeout_ms for every child to end by itself; true if they did.
  bool WaitAll(int timeout_ms);
  const std::vector<Child>& children() const { return children_; }
  /// Peak resident memory (VmHWM) of a running child in MB, −1 if unknown.
  static double PeakResidentMb(pid_t pid);
  /// User + system CPU time the process has used so far, s (/proc/PID/stat); −1 if unknown.
  static double CpuSeconds(pid_t pid);

 private:
  std::string exe_dir_;
  std::vector<Child> children_;
};

/// The last `lines` lines of a file, for an error message.
std::string Tail(const std::string& file, int lines);

}  // namespace amdtdc::cli
