// Helpers of the renderer tests: images compared pixel by pixel within a tolerance.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/camera.h"
#include "core/image.h"
#include "kernels/dispatch.h"
#include "render/fast_renderer.h"

namespace voxplore::test {

/// `actual` within 1e-9 (relative beyond 1) of `expected`, both named when not.
inline void expectNear(double actual, double expected) {
  EXPECT_NEAR(actual, expected, 1e-9 * std::max(1.0, std::abs(expected)))
      << "actual " << actual << " expected " << expected;
}

/// A frame whose transfer function is one opacity and colour everywhere, unlit, without early
/// termination: closed forms of the integral hold for it.
inline FrameParams constantFrame(double opacity, glm::dvec3 color) {
  FrameParams f;
  f.tf.opacity = {{0.0, opacity}};
  f.tf.color = {{0.0, color}};
  f.lighting.mode = LightingMode::Off;
  f.sampling.earlyTermination = 0.0;
  return f;
}

/// A ray along +x through a 16^3 volume ([0, 15]^3): it enters at x = 0, its samples sit at
/// x = k dt.
inline const Ray kAlongX{{-5, 7.3, 7.7}, {1, 0, 0}};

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

/// The fast renderer's image of `f` within `tol` of `ref` with the scalar kernels, without the
/// BVH, and with the BVH on every instruction set compiled in.
inline void expectFastMatches(FastRenderer& fast, const FrameParams& f, const Image& ref,
                              const std::string& what, double tol = 1.0 / 255) {
  expectClose(fast.render(f, nullptr, {.kernel = KernelKind::Scalar}), ref, tol, what + " scalar");
  expectClose(fast.render(f, nullptr, {.bvh = false}), ref, tol, what + " no BVH");
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    expectClose(fast.render(f), ref, tol, what + " " + simdTargetName());
  }
  forceSimdTarget(0);
}

}  // namespace voxplore::test
