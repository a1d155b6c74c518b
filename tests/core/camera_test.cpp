#include "core/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <random>

#include "core/error.h"

namespace voxplore {
namespace {

TEST(Camera, CentrePixelRayLooksAtTheCentre) {
  Camera c;
  c.eye = {1, 2, 3};
  c.center = {4, 6, 3};
  c.up = {0, 0, 1};
  const CameraFrame fr = cameraFrame(c);
  // For an odd size the middle pixel's centre is the image centre.
  const Ray r = pixelRay(c, fr, 2, 2, 5, 5);
  EXPECT_NEAR(glm::length(r.direction - glm::normalize(c.center - c.eye)), 0, 1e-15);
  EXPECT_EQ(r.origin, c.eye);
}

TEST(Camera, PixelRaysFollowModelSectionSix) {
  Camera c;
  c.eye = {0, 0, 0};
  c.center = {0, 1, 0};
  c.up = {0, 0, 1};
  c.fovY = 60;
  const CameraFrame fr = cameraFrame(c);
  const int W = 8, H = 4;
  const double t = std::tan(M_PI / 6), aspect = 2.0;
  // Pixel (0, 0) is top left: x negative (left), y positive (up).
  const Ray r = pixelRay(c, fr, 0, 0, W, H);
  const glm::dvec3 expected = glm::normalize((2 * 0.5 / W - 1) * aspect * t * fr.right +
                                             (1 - 2 * 0.5 / H) * t * fr.up + fr.forward);
  EXPECT_NEAR(glm::length(r.direction - expected), 0, 1e-15);
  EXPECT_LT(r.direction.x, 0);
  EXPECT_GT(r.direction.z, 0);
  EXPECT_NEAR(glm::length(r.direction), 1.0, 1e-15);
}

TEST(Camera, OrthographicRaysAreParallelAndSpanTheViewHeight) {
  Camera c;
  c.projection = Projection::Orthographic;
  c.eye = {0, -10, 0};
  c.center = {0, 0, 0};
  c.up = {0, 0, 1};
  c.height = 4;
  const CameraFrame fr = cameraFrame(c);
  const Ray top = pixelRay(c, fr, 0, 0, 2, 2), bottom = pixelRay(c, fr, 0, 1, 2, 2);
  EXPECT_EQ(top.direction, bottom.direction);
  EXPECT_NEAR(top.origin.z - bottom.origin.z, 2.0, 1e-12);  // pixel centres at +-1 of height 4
}

TEST(Camera, OrbitPlacesTheEyeAtDistanceAndAngles) {
  const Camera c = orbitCamera({1, 1, 1}, 0, 0, 5);
  EXPECT_NEAR(glm::length(c.eye - glm::dvec3(1, -4, 1)), 0, 1e-12);
  const Camera d = orbitCamera({0, 0, 0}, 90, 0, 2);
  EXPECT_NEAR(glm::length(d.eye - glm::dvec3(2, 0, 0)), 0, 1e-12);
  const Camera top = orbitCamera({0, 0, 0}, 0, 90, 3);
  EXPECT_NO_THROW(top.validate("top view"));  // up is not parallel to the view
}

TEST(Camera, FitShowsTheWholeBox) {
  const glm::dvec3 lo(0), hi(100, 50, 20);
  const Camera c = fitCamera(lo, hi, 30, 20, 1.0);
  const CameraFrame fr = cameraFrame(c);
  const double t = std::tan(c.fovY * M_PI / 360);
  for (int corner = 0; corner < 8; ++corner) {
    const glm::dvec3 p((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y,
                       (corner & 4) ? hi.z : lo.z);
    const glm::dvec3 d = p - c.eye;
    const double z = glm::dot(d, fr.forward);
    EXPECT_LT(std::abs(glm::dot(d, fr.right)) / z, t);
    EXPECT_LT(std::abs(glm::dot(d, fr.up)) / z, t);
  }
}

// Every pixel whose ray meets the box lies in boxPixels' rectangle, for perspective and
// orthographic cameras anywhere around (and inside) the box; a distant box covers few pixels.
TEST(Camera, BoxPixelsHoldEveryPixelWhoseRayMeetsTheBox) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const glm::dvec3 lo(-3, 1, 2), hi(4, 2.5, 9);
  const int w = 37, h = 23;
  int culled = 0, hits = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Camera c;
    c.projection = trial % 3 == 0 ? Projection::Orthographic : Projection::Perspective;
    const double r = trial % 5 == 0 ? 2.0 : 5.0 + 60.0 * (u(rng) + 1);  // some eyes in the box
    c.center = 0.5 * (lo + hi) + 3.0 * glm::dvec3(u(rng), u(rng), u(rng));
    c.eye = 0.5 * (lo + hi) + r * glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
    c.up = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
    c.fovY = trial % 7 == 0 ? 0.5 : 10 + 60 * (u(rng) + 1);
    c.height = 2 + 10 * (u(rng) + 1);
    if (glm::length(glm::cross(c.up, c.center - c.eye)) < 1e-3 * glm::length(c.center - c.eye))
      continue;
    const CameraFrame fr = cameraFrame(c);
    const PixelRect rect = boxPixels(c, fr, lo, hi, w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const bool inside = x >= rect.x0 && x <= rect.x1 && y >= rect.y0 && y <= rect.y1;
        culled += inside ? 0 : 1;
        double t0, t1;
        const Ray ray = pixelRay(c, fr, x, y, w, h);
        if (!intersectBox(ray, lo, hi, &t0, &t1) || !(t1 > std::max(t0, 0.0))) continue;
        ++hits;
        ASSERT_TRUE(inside) << "trial " << trial << " pixel " << x << "," << y;
      }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(culled, 20000);  // the test is not trivially true
  // A far box covers a few pixels; a box around the eye covers all.
  Camera far = orbitCamera(0.5 * (lo + hi), 30, 20, 500.0);
  const PixelRect small = boxPixels(far, cameraFrame(far), lo, hi, 512, 512);
  EXPECT_LT((small.x1 - small.x0 + 1) * (small.y1 - small.y0 + 1), 40 * 40);
  Camera inside = orbitCamera(0.5 * (lo + hi), 30, 20, 1.0);
  const PixelRect whole = boxPixels(inside, cameraFrame(inside), lo, hi, 512, 512);
  EXPECT_EQ(whole.x0, 0);
  EXPECT_EQ(whole.y0, 0);
  EXPECT_EQ(whole.x1, 511);
  EXPECT_EQ(whole.y1, 511);
}

// projectPoint inverts pixelRay: a point on pixel (px, py)'s ray projects back to (px, py), for
// both projections and fractional pixels; a point behind a perspective eye has no pixel.
TEST(Camera, ProjectPointInvertsThePixelRay) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    Camera c = orbitCamera({1, 2, 3}, 180 * u(rng), 80 * u(rng), 4 + 3 * u(rng), 20 + 15 * u(rng));
    if (trial % 2) {
      c.projection = Projection::Orthographic;
      c.height = 3 + u(rng);
    }
    const CameraFrame fr = cameraFrame(c);
    const int w = 64 + trial, h = 48;
    const double px = w * 0.5 * (u(rng) + 1), py = h * 0.5 * (u(rng) + 1);
    const Ray ray = pixelRay(c, fr, px, py, w, h);
    double qx = -1, qy = -1;
    ASSERT_TRUE(projectPoint(c, fr, ray.origin + (2 + u(rng)) * ray.direction, w, h, &qx, &qy));
    EXPECT_NEAR(qx, px, 1e-9);
    EXPECT_NEAR(qy, py, 1e-9);
    if (c.projection == Projection::Perspective) {
      EXPECT_FALSE(projectPoint(c, fr, c.eye - ray.direction, w, h, &qx, &qy));
    }
  }
}

TEST(Camera, ValidateRefusesDegenerateCameras) {
  Camera c;
  c.eye = c.center = {1, 1, 1};
  EXPECT_THROW(c.validate("s"), Error);
  c.eye = {0, 0, 5};
  c.center = {0, 0, 0};
  c.up = {0, 0, 1};
  EXPECT_THROW(c.validate("s"), Error);
  c.up = {0, 1, 0};
  c.fovY = 180;
  EXPECT_THROW(c.validate("s"), Error);
  c.fovY = 170;
  EXPECT_NO_THROW(c.validate("s"));
}

}  // namespace
}  // namespace voxplore
