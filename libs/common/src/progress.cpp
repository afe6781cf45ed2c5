#include "amdtdc/common/progress.hpp"

#include <unistd.h>

namespace amdtdc {

ProgressBar::ProgressBar(std::string label, long long total)
    : label_(std::move(label)),
      total_(total > 0 ? total : 1),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Advance(long long n) {
  long long done = done_.fetch_add(n) + n;
  int decile = static_cast<int>(10 * done / total_);
  if (tty_) {
    Draw(done);
  } else if (decile > last_decile_.load()) {
    last_decile_.store(decile);
    Draw(done);
  }
}

void ProgressBar::Draw(long long done) {
  constexpr int kWidth = 30;
  int filled = static_cast<int>(kWidth * done / total_);
  double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s%s [%s] %lld/%lld  %.1f s%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), done, total_, elapsed, tty_ ? "" : "\n");
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (finished_) return;
  finished_ = true;
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace amdtdc
