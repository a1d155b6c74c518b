// Helpers of the renderer tests: images compared pixel by pixel within a tolerance.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/image.h"

namespace voxplore::test {

/// Every channel of `fast` finite and in [0, 1] (to rounding), and within `tol` of `ref`; the
/// failure names the worst pixel.
inline void expectClose(const Image& fast, const Image& ref, double tol, const std::string& what) {
  ASSERT_EQ(fast.pixels.size(), ref.pixels.size());
  double worst = 0;
  int wx = 0, wy = 0;
  for (int y = 0; y < ref.height; ++y)
    for (int x = 0; x < ref.width; ++x)
      for (int c = 0; c < 4; ++c) {
        const double a = fast.at(x, y)[c], b = ref.at(x, y)[c];
        ASSERT_TRUE(std::isfinite(a)) << what << " pixel " << x << "," << y;
        ASSERT_GE(a, -1e-6) << what;
        ASSERT_LE(a, 1 + 1e-5) << what;
        if (std::abs(a - b) > worst) {
          worst = std::abs(a - b);
          wx = x;
          wy = y;
        }
      }
  EXPECT_LE(worst, tol) << what << ": worst pixel " << wx << "," << wy;
}

}  // namespace voxplore::test
