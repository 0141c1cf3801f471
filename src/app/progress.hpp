#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace slamlab {

enum class ProgressMode { kAuto, kAlways, kNever };

// Progress of long work on stderr: a bar that redraws in place on a terminal (or with
// kAlways), a line every few seconds otherwise, nothing with kNever. Thread-safe.
class Progress {
 public:
  Progress(ProgressMode mode, std::string label);
  ~Progress();

  void update(long done, long total);
  void finish();

 private:
  bool bar_;
  bool quiet_;
  std::string label_;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_line_;
  int last_percent_ = -1;
  bool finished_ = false;
  bool drew_ = false;
};

}  // namespace slamlab
