#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>

namespace amdtdc {

/// A thread-safe text progress bar on stderr for long runs. Draws only when stderr is a
/// terminal, or every 10 % otherwise (so CI logs stay short). Call Advance() from any thread.
class ProgressBar {
 public:
  ProgressBar(std::string label, long long total);
  ~ProgressBar();
  void Advance(long long n = 1);
  void Finish();

 private:
  void Draw(long long done);
  std::string label_;
  long long total_;
  std::atomic<long long> done_{0};
  std::atomic<int> last_decile_{-1};
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace amdtdc
