#pragma once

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
  };

  ~ProcessGroup();
  /// Starts build/bin/amdtdc-NAME ARGS... with output to log_file; dies with the launcher.
  void Start(const std::string& name, const std::vector<std::string>& args,
             const std::string& log_file);
  /// Reaps children that have ended; returns the first one found that ended since the last call.
  const Child* Reap();
  /// SIGTERM to every running child, then waits up to grace_ms, then SIGKILL.
  void StopAll(int grace_ms);
  /// Waits up to timeout_ms for every child to end by itself; true if they did.
  bool WaitAll(int timeout_ms);
  const std::vector<Child>& children() const { return children_; }
  /// Peak resident memory (VmHWM) of a running child in MB, −1 if unknown.
  static double PeakResidentMb(pid_t pid);

 private:
  std::vector<Child> children_;
};

/// The last `lines` lines of a file, for an error message.
std::string Tail(const std::string& file, int lines);

}  // namespace amdtdc::cli
