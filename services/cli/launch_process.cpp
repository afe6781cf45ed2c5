#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>
#include <utility>

#include "amdtdc/common/error.hpp"
#include "launch.hpp"

namespace amdtdc::cli {
namespace {

std::string ExeDir() {
  char exe[4096];
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (len <= 0) return ".";
  exe[len] = '\0';
  std::string path(exe);
  return path.substr(0, path.rfind('/'));
}

/// kill(pid, sig), then SIGCONT: a stopped process acts on no signal but SIGKILL until it
/// is continued, and a SIGTERM would wait forever.
bool End(pid_t pid, int sig) {
  const bool sent = kill(pid, sig) == 0;
  kill(pid, SIGCONT);
  return sent;
}

}  // namespace

ProcessGroup::ProcessGroup() : ProcessGroup(ExeDir()) {}

ProcessGroup::ProcessGroup(std::string exe_dir) : exe_dir_(std::move(exe_dir)) {}

ProcessGroup::~ProcessGroup() { StopAll(2000); }

void ProcessGroup::Start(const std::string& name, const std::vector<std::string>& args,
                         const std::string& log_file, const std::string& exe_name,
                         bool observer) {
  const std::string program = exe_name.empty() ? "amdtdc-" + name : exe_name;
  const std::string exe = exe_dir_ + "/" + program;
  const bool again = std::any_of(children_.begin(), children_.end(),
                                 [&](const Child& c) { return c.name == name; });
  if (access(exe.c_str(), X_OK) != 0) {
    throw std::runtime_error(exe + " not found: build it with deploy/setup.sh");
  }
  // Everything the child needs is built here: between fork and exec it may only make
  // async-signal-safe calls (the launcher has DDS threads that may hold the heap's locks).
  std::vector<std::string> argv_s = {exe};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const char* const exe_path = exe.c_str();
  const char* const log_path = log_file.c_str();
  const int log_flags = O_WRONLY | O_CREAT | (again ? O_APPEND : O_TRUNC);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("cannot start " + exe + ": fork failed");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    const int fd = open(log_path, log_flags, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    execv(exe_path, argv.data());
    _exit(127);
  }
  children_.push_back(Child{name, pid, true, 0, 0, log_file, program, args, false, observer});
}

ProcessGroup::Child* ProcessGroup::Find(const std::string& name) {
  for (Child& c : children_) {
    if (c.running && c.name == name) return &c;
  }
  return nullptr;
}

bool ProcessGroup::Signal(const std::string& name, int sig) {
  Child* c = Find(name);
  if (c == nullptr) return false;
  if (sig == SIGKILL) c->expected_exit = true;
  return sig == SIGKILL || sig == SIGTERM ? End(c->pid, sig) : kill(c->pid, sig) == 0;
}

void ProcessGroup::Restart(const std::string& name) {
  Child* c = Find(name);
  if (c == nullptr) return;
  c->expected_exit = true;
  End(c->pid, SIGKILL);
  int status = 0;
  waitpid(c->pid, &status, 0);
  c->running = false;
  c->signal = SIGKILL;
  const Child copy = *c;
  Start(copy.name, copy.args, copy.log_file, copy.exe);
}

const ProcessGroup::Child* ProcessGroup::Reap() {
  const Child* first = nullptr;
  for (Child& c : children_) {
    if (!c.running) continue;
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
      c.running = false;
      if (WIFEXITED(status)) c.exit_code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) c.signal = WTERMSIG(status);
      if (c.observer && !c.expected_exit) {
        c.expected_exit = true;
        std::fprintf(stderr, "\namdtdc: %s (pid %d) ended (%s %d); the run goes on without it "
                     "(%s)\n", c.exe.c_str(), static_cast<int>(c.pid),
                     c.signal ? "signal" : "exit code", c.signal ? c.signal : c.exit_code,
                     c.log_file.c_str());
      }
      if (!first && !c.expected_exit) first = &c;
    }
  }
  return first;
}

ProcessGroup::Ended ProcessGroup::Poll(const std::atomic<int>& user_signal) {
  Ended e;
  e.user_signal = user_signal.load();
  if (e.user_signal == 0) {
    e.died = Reap();
    // The signal may have come while Reap looked, and ended the child it found.
    e.user_signal = user_signal.load();
  }
  if (e.user_signal != 0) {
    e.died = nullptr;
    for (Child& c : children_) c.expected_exit = true;
  }
  return e;
}

bool ProcessGroup::WaitAll(int timeout_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    Reap();
    bool any = false;
    for (const Child& c : children_) any |= c.running;
    if (!any) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void ProcessGroup::StopAll(int grace_ms) {
  for (const Child& c : children_) {
    if (c.running) End(c.pid, SIGTERM);
  }
  if (WaitAll(grace_ms)) return;
  for (const Child& c : children_) {
    if (c.running) End(c.pid, SIGKILL);
  }
  WaitAll(1000);
}

double ProcessGroup::CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Fields after the command name (which may hold spaces, so it ends at the last ')'):
  // state is field 3, utime and stime are fields 14 and 15.
  const auto close = text.rfind(')');
  if (close == std::string::npos) return -1.0;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  double ticks = 0.0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i >= 14) ticks += std::stod(f);
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double ProcessGroup::PeakResidentMb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return -1.0;
}

std::string Tail(const std::string& file, int lines) {
  std::ifstream in(file);
  std::deque<std::string> last;
  std::string line;
  while (std::getline(in, line)) {
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out;
  for (const std::string& l : last) out += "    " + l + "\n";
  return out;
}

}  // namespace amdtdc::cli
