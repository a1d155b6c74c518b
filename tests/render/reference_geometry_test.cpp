// Rays that stress the geometry: signed zeros, grazing faces, edges and corners, eyes inside,
// on and far from the box, and boxes of zero thickness. No NaN, ever.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "render/reference_renderer.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::makeVolume;

FrameParams constantFrame() {
  FrameParams f;
  f.tf.opacity = {{0.0, 0.2}};
  f.tf.color = {{0.0, {1, 0.5, 0.25}}};
  f.tf.referenceLength = 1.0;
  f.lighting.mode = LightingMode::Phong;
  f.sampling.earlyTermination = 0.0;
  return f;
}

double expectedA(double L) {
  return 1.0 - std::pow(0.8, L);
}

bool finite(const glm::dvec4& p) {
  return std::isfinite(p.r) && std::isfinite(p.g) && std::isfinite(p.b) && std::isfinite(p.a);
}

const Volume& cube() {
  static const Volume v = makeVolume({16, 16, 16}, [](int, int, int) { return 5.0; });
  return v;
}

struct GeometryCase {
  const char* name;
  glm::dvec3 origin, direction;  // direction given exactly (unit length)
  double length;                 // expected length inside [0, 15]^3
};

class ReferenceGeometry : public testing::TestWithParam<GeometryCase> {};

TEST_P(ReferenceGeometry, RayGivesSlabOpacityOfItsLengthAndNoNaN) {
  const GeometryCase& c = GetParam();
  const RaySample s = integrateRayReference(cube(), constantFrame(), Ray{c.origin, c.direction});
  ASSERT_TRUE(finite(s.rgba)) << c.name;
  EXPECT_NEAR(s.rgba.a, expectedA(c.length), 1e-9) << c.name;
  EXPECT_GE(s.rgba.a, 0.0);
  EXPECT_LE(s.rgba.a, 1.0);
}

const double kZ = 0.0;
const double kNZ = -0.0;

INSTANTIATE_TEST_SUITE_P(
    Rays, ReferenceGeometry,
    testing::Values(GeometryCase{"plus zeros", {-2, 7, 7}, {1, kZ, kZ}, 15},
                    GeometryCase{"minus zeros", {-2, 7, 7}, {1, kNZ, kNZ}, 15},
                    GeometryCase{"minus x with minus zeros", {20, 7, 7}, {-1, kNZ, kZ}, 15},
                    GeometryCase{"tiny components", {-2, 7, 7}, {1, 1e-30, -1e-30}, 15},
                    GeometryCase{"grazing the x=0 face", {0, -3, 7}, {kZ, 1, kZ}, 15},
                    GeometryCase{"grazing the x=15 face", {15, 20, 7}, {kNZ, -1, kZ}, 15},
                    GeometryCase{"grazing an edge", {0, -3, 0}, {kZ, 1, kZ}, 15},
                    GeometryCase{"grazing a far edge", {15, 15, 30}, {kZ, kNZ, -1}, 15},
                    GeometryCase{"through a corner only",
                                 {-1, 1, -1},
                                 {1 / std::sqrt(3.0), -1 / std::sqrt(3.0), 1 / std::sqrt(3.0)},
                                 0},
                    GeometryCase{"missing by a little", {-0.0001, -3, 7}, {kZ, 1, kZ}, 0},
                    GeometryCase{"eye inside", {7, 7, 7}, {1, kZ, kZ}, 8},
                    GeometryCase{"eye inside looking back", {7, 7, 7}, {-1, kNZ, kZ}, 7},
                    GeometryCase{"eye on a face looking in", {0, 7, 7}, {1, kZ, kZ}, 15},
                    GeometryCase{"eye on a face looking out", {0, 7, 7}, {-1, kZ, kZ}, 0},
                    GeometryCase{"eye on an edge", {0, 0, 7}, {1, kZ, kZ}, 15},
                    GeometryCase{"eye on a corner", {0, 0, 0}, {kZ, kZ, 1}, 15},
                    GeometryCase{"eye far away", {-1e6, 7, 7}, {1, kZ, kZ}, 15},
                    GeometryCase{"eye far away on z", {7, 7, 1e6}, {kZ, kZ, -1}, 15}),
    [](const testing::TestParamInfo<GeometryCase>& info) {
      std::string n = info.param.name;
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

TEST(ReferenceGeometryImages, SizeOneAxisIsCrossedInZeroLength) {
  for (const Dims d : {Dims{16, 16, 1}, Dims{1, 16, 16}, Dims{16, 1, 1}, Dims{1, 1, 1}}) {
    const Volume v = makeVolume(d, [](int i, int j, int k) { return i + j + k; });
    FrameParams f = constantFrame();
    f.width = f.height = 16;
    f.camera = fitCamera(v.boxMin(), v.boxMax(), 33, 21, 1.0);
    const Image img = renderReference(v, f);
    for (const auto& p : img.pixels) {
      ASSERT_TRUE(std::isfinite(p.r) && std::isfinite(p.a));
      EXPECT_EQ(p.a, 0.0f) << d[0] << "x" << d[1] << "x" << d[2];
    }
  }
}

TEST(ReferenceGeometryImages, CamerasAlongEachAxisAndInsideGiveFiniteImages) {
  const Volume v =
      makeVolume({10, 12, 14}, [](int i, int j, int k) { return i * j - k; }, {1, 0.5, 2});
  const glm::dvec3 c = 0.5 * (v.boxMin() + v.boxMax());
  FrameParams f = constantFrame();
  f.tf.opacity = {{-20, 0.0}, {60, 0.3}};
  f.width = f.height = 24;
  const glm::dvec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
    for (const auto& a : axes) {
      f.camera.projection = p;
      f.camera.center = c;
      f.camera.eye = c + 100.0 * a;
      f.camera.up = std::abs(a.z) > 0 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
      f.camera.height = 40;
      const Image img = renderReference(v, f);
      int covered = 0;
      for (const auto& px : img.pixels) {
        ASSERT_TRUE(std::isfinite(px.r) && std::isfinite(px.g) && std::isfinite(px.b) &&
                    std::isfinite(px.a));
        covered += px.a > 0;
      }
      EXPECT_GT(covered, 0);
    }
  }
  // Eye inside the box, looking anywhere: every pixel's ray starts inside, so all are covered.
  f.camera.projection = Projection::Perspective;
  f.camera.eye = c;
  f.camera.center = c + glm::dvec3(1, 0.3, 0.2);
  f.camera.up = {0, 0, 1};
  f.tf.opacity = {{0, 0.2}};
  const Image inside = renderReference(v, f);
  for (const auto& px : inside.pixels) EXPECT_GT(px.a, 0.0f);
}

TEST(ReferenceGeometryImages, IntersectBoxHandlesSignedZerosWithoutNaN) {
  double t0 = 0, t1 = 0;
  const glm::dvec3 lo(0), hi(1);
  EXPECT_TRUE(intersectBox(Ray{{0.5, 0.5, -1}, {kNZ, kZ, 1}}, lo, hi, &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 1);
  EXPECT_DOUBLE_EQ(t1, 2);
  EXPECT_FALSE(intersectBox(Ray{{1.5, 0.5, -1}, {kNZ, kZ, 1}}, lo, hi, &t0, &t1));
  // Zero-thickness box crossed perpendicularly: zero length.
  EXPECT_TRUE(intersectBox(Ray{{0.5, 0.5, -1}, {0, 0, 1}}, lo, glm::dvec3(1, 1, 0), &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, t1);
}

}  // namespace
}  // namespace voxplore
