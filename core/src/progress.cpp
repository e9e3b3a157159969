// Progress bar drawing (a single line rewritten with carriage returns).
#include "storey/core/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>

namespace storey {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled) {}

ProgressBar::~ProgressBar() {
  if (drawn_) std::fprintf(stderr, "\r\033[K");
}

bool ProgressBar::terminal_attached() {
  return ::isatty(STDERR_FILENO) == 1 && std::getenv("CI") == nullptr;
}

void ProgressBar::update(const std::string& stage, double fraction) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100) && fraction < 1.0) return;
  last_ = now;
  drawn_ = true;
  constexpr int kWidth = 30;
  const double f = std::clamp(fraction, 0.0, 1.0);
  const int filled = static_cast<int>(f * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kWidth - filled), '.');
  std::fprintf(stderr, "\r\033[K%s %-9s [%s] %3d%%", label_.c_str(), stage.c_str(), bar.c_str(),
               static_cast<int>(f * 100));
  std::fflush(stderr);
}

}  // namespace storey
