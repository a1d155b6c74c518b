// Wall-clock timing of the figures the renderer and the tools report.
#pragma once

#include <chrono>

namespace voxplore {

using Clock = std::chrono::steady_clock;

/// Milliseconds elapsed since `t`.
inline double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

}  // namespace voxplore
