// A progress bar on stderr, drawn only when stderr is a terminal; safe to call from any thread.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

#include "core/volume.h"

namespace voxplore::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  /// Draws the bar at `fraction` in [0, 1] (at most ~20 times a second); always returns true.
  bool update(double fraction);
  /// A Progress callback that draws this bar.
  Progress callback() {
    return [this](double f) { return update(f); };
  }

 private:
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace voxplore::cli
