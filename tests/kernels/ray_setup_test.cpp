// Ray set-up, the SIMD twin against the scalar definition bit for bit on every target.
#include "kernels/ray_setup.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <random>

#include "kernels/dispatch.h"

namespace voxplore {
namespace {

// Ray setup, SIMD against the scalar definition (pixelRay, intersectBox, the rebase), bit for
// bit: perspective and orthographic cameras, fields of view from 0.01 to 170 degrees, eyes
// inside the box and 1e7 away, views along each axis with odd image sizes (direction
// components of exactly +0 and -0 on the middle row and column), boxes far from the origin.
TEST(RaySetup, SimdMatchesTheScalarDefinitionBitForBitForEveryTarget) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u01(0, 1);
  const glm::dvec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  int hits = 0, misses = 0;
  for (int trial = 0; trial < 300; ++trial) {
    RaySetupParams s;
    const double far = trial % 10 == 0 ? 1e5 : 0.0;
    glm::dvec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = far * (a == 1 ? -2.0 : double(a + 1)) + (u01(rng) - 0.5) * 4;
      hi[a] = lo[a] + 0.5 + u01(rng) * 3;
      s.boxMin[a] = lo[a];
      s.boxMax[a] = hi[a];
      s.origin[a] = lo[a];
      s.invSpacing[a] = 1.0 / (0.1 + u01(rng));
    }
    const glm::dvec3 centre = 0.5 * (lo + hi);
    Camera& c = s.camera;
    c.projection = trial % 3 == 2 ? Projection::Orthographic : Projection::Perspective;
    c.center = centre;
    if (trial % 4 == 1) {
      // Along an axis: the middle pixel's ray has two zero components.
      const glm::dvec3 axis = axes[trial / 4 % 6];
      c.eye = centre - axis * (2.0 + 10 * u01(rng));
      c.up = std::abs(axis.z) > 0 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    } else {
      const double dist = trial % 7 == 0 ? 1e7 : trial % 5 == 0 ? 0.2 : 2 + 8 * u01(rng);
      c.eye = centre +
              dist * glm::normalize(glm::dvec3(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5));
      c.up = glm::dvec3(0, 0, 1);
    }
    c.fovY = trial % 11 == 0 ? 0.01 : trial % 13 == 0 ? 170.0 : 10 + 80 * u01(rng);
    c.height = 0.5 + 5 * u01(rng);
    c.validate("camera");
    s.frame = cameraFrame(c);
    s.width = 1 + 2 * int(u01(rng) * 20);  // odd: a middle column
    s.height = 1 + 2 * int(u01(rng) * 20);
    RayRow expected, got;
    for (int y = 0; y < s.height; ++y) {
      for (int x0 = 0; x0 < s.width; x0 += kRowRays) {
        raySetupScalar(s, x0, y, &expected);
        for (int i = 0; i < kRowRays; ++i) (expected.hit[i] ? hits : misses) += 1;
        for (std::int64_t target : simdTargets()) {
          forceSimdTarget(target);
          raySetupSimd()(s, x0, y, &got);
          for (int i = 0; i < kRowRays; ++i) {
            ASSERT_EQ(got.hit[i], expected.hit[i]) << simdTargetName() << " trial " << trial;
            if (!expected.hit[i]) continue;
            auto same = [&](const auto& g, const auto& e) {
              return std::memcmp(&g, &e, sizeof(e)) == 0;
            };
            EXPECT_TRUE(same(got.t0[i], expected.t0[i]) && same(got.t1[i], expected.t1[i]) &&
                        same(got.len[i], expected.len[i]))
                << simdTargetName() << " trial " << trial;
            for (int a = 0; a < 3; ++a)
              EXPECT_TRUE(
                  same(got.eye[a][i], expected.eye[a][i]) &&
                  same(got.invDir[a][i], expected.invDir[a][i]) &&
                  same(got.o[a][i], expected.o[a][i]) && same(got.dir[a][i], expected.dir[a][i]) &&
                  same(got.w[a][i], expected.w[a][i]) && same(got.inv[a][i], expected.inv[a][i]))
                  << simdTargetName() << " trial " << trial << " axis " << a;
          }
        }
        forceSimdTarget(0);
      }
    }
  }
  EXPECT_GT(hits, 1000);  // neither all hits nor all misses
  EXPECT_GT(misses, 1000);
}

}  // namespace
}  // namespace voxplore
