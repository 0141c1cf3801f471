#include "app/progress.hpp"

#include <unistd.h>
#include <cstdio>

namespace slamlab {

Progress::Progress(ProgressMode mode, std::string label)
    : bar_(mode == ProgressMode::kAlways || (mode == ProgressMode::kAuto && ::isatty(2))),
      quiet_(mode == ProgressMode::kNever),
      label_(std::move(label)),
      start_(std::chrono::steady_clock::now()),
      last_line_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(long done, long total) {
  if (quiet_ || total <= 0) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  const int percent = static_cast<int>(100 * done / total);
  const auto now = std::chrono::steady_clock::now();
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  if (bar_) {
    if (percent == last_percent_) return;
    constexpr int kWidth = 30;
    const int filled = kWidth * percent / 100;
    std::fprintf(stderr, "\r%-12s [%.*s%*s] %3d%%  %ld/%ld  %.1f s", label_.c_str(), filled,
                 "==============================", kWidth - filled, "", percent, done, total,
                 elapsed_s);
    std::fflush(stderr);
    drew_ = true;
  } else {
    // Logs and CI: a line now and then, not a flood.
    if (done != total && now - last_line_ < std::chrono::seconds(5)) return;
    if (done == total && percent == last_percent_) return;
    std::fprintf(stderr, "%s: %ld/%ld (%d%%), %.1f s\n", label_.c_str(), done, total, percent,
                 elapsed_s);
    last_line_ = now;
  }
  last_percent_ = percent;
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (bar_ && drew_) std::fprintf(stderr, "\n");
}

}  // namespace slamlab
