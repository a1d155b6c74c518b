#include "progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace voxplore::cli {

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)), enabled_(isatty(2) == 1) {}

ProgressBar::~ProgressBar() {
  if (drawn_) {
    std::fprintf(stderr, "\r%*s\r", static_cast<int>(label_.size()) + 50, "");
    std::fflush(stderr);
  }
}

bool ProgressBar::update(double fraction) {
  if (!enabled_) return true;
  std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && fraction < 1.0 && now - last_ < std::chrono::milliseconds(50)) return true;
  last_ = now;
  drawn_ = true;
  const int width = 30;
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  std::fprintf(stderr, "\r%s [%s] %3d%%", label_.c_str(), bar.c_str(),
               static_cast<int>(std::clamp(fraction, 0.0, 1.0) * 100.0));
  std::fflush(stderr);
  return true;
}

}  // namespace voxplore::cli
