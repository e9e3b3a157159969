// A progress bar on standard error for long work, drawn only when standard error is a terminal
// (quiet in pipes, logs and CI).
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace storey {

class ProgressBar {
 public:
  // Draws nothing unless `enabled`; terminal_attached() is the usual choice.
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();  // clears the bar
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // fraction in 0..1 of `stage`; redraws at most ten times a second.
  void update(const std::string& stage, double fraction);

  // Whether standard error is a terminal and CI is not set.
  static bool terminal_attached();

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace storey
