// Oriented volumes (docs/rendering-model.md, section 1): a volume with a direction matrix,
// seen through a camera placed by world directions (cameraInFrame), gives the image of the same
// voxels laid out axis-aligned in the world, in both renderers and every mode.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/orientation.h"
#include "render/fast_renderer.h"
#include "render/reference_renderer.h"
#include "render_test_util.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::expectClose;
using test::makeVolume;

/// A lumpy field with no symmetry, so that any wrong placement shows.
double field(int i, int j, int k) {
  return 50 + 30 * std::sin(0.7 * i + 0.2 * j) * std::cos(0.45 * j - 0.3 * k) + 2.0 * k - i;
}

constexpr int kNx = 14, kNy = 10, kNz = 8;
const glm::dvec3 kSpacing(1.0, 1.5, 0.8);
const glm::dvec3 kOrigin(2, -1, 3);

/// The volume lying in the world rotated by a quarter turn about z: index axis 0 runs along
/// world +y, axis 1 along world -x.
Volume rotatedVolume() {
  Volume v = makeVolume({kNx, kNy, kNz}, field, kSpacing, kOrigin);
  v.setDirection(glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1)));
  return v;
}

/// The same voxels at the same world positions on an axis-aligned grid: voxel (a, b, k) is
/// voxel (b, ny - 1 - a, k) of the rotated one.
Volume alignedVolume() {
  const glm::dvec3 origin(kOrigin.x - (kNy - 1) * kSpacing.y, kOrigin.y, kOrigin.z);
  return makeVolume(
      {kNy, kNx, kNz}, [](int a, int b, int k) { return field(b, kNy - 1 - a, k); },
      {kSpacing.y, kSpacing.x, kSpacing.z}, origin);
}

FrameParams frame(RenderMode mode, LightingMode lighting) {
  FrameParams f;
  f.width = 40;
  f.height = 32;
  f.mode = mode;
  f.tf.opacity = {{20, 0}, {60, 0.4}, {90, 0.9}};
  f.tf.color = {{20, {0.1, 0.3, 1}}, {60, {1, 0.8, 0.2}}, {90, {1, 0.1, 0.1}}};
  f.lighting.mode = lighting;
  f.sampling.step = 0.4;
  return f;
}

TEST(OrientedRendering, ARotatedVolumeShowsAsTheSameVoxelsLaidOutInTheWorld) {
  const Volume rotated = rotatedVolume(), aligned = alignedVolume();
  // The two boxes are the same in the world.
  EXPECT_LT(glm::length(rotated.worldPoint(0.5 * (rotated.boxMin() + rotated.boxMax())) -
                        0.5 * (aligned.boxMin() + aligned.boxMax())),
            1e-12);
  FastRenderer fastRotated(rotated, 4), fastAligned(aligned, 4);
  const struct {
    RenderMode mode;
    LightingMode lighting;
  } cases[] = {{RenderMode::Dvr, LightingMode::Phong},
               {RenderMode::Dvr, LightingMode::Off},
               {RenderMode::Mip, LightingMode::Off},
               {RenderMode::Iso, LightingMode::Phong}};
  for (const auto& c : cases)
    for (double az : {0.0, 35.0, 200.0}) {
      const std::string what = std::string(renderModeName(c.mode)) + " az " + std::to_string(az);
      FrameParams f = frame(c.mode, c.lighting);
      f.iso.value = 60;
      f.camera = fitCamera(aligned.boxMin(), aligned.boxMax(), az, 25, 40.0 / 32);
      const Image expected = renderReference(aligned, f);
      FrameParams g = f;
      g.camera =
          cameraInFrame(fitCamera(rotated.boxMin(), rotated.boxMax(), az, 25, 40.0 / 32), rotated);
      expectClose(renderReference(rotated, g), expected, 1e-4, what + " reference");
      expectClose(fastRotated.render(g), fastAligned.render(f), 2e-3, what + " fast");
      // Without the camera's turn the image is another one: the test can tell.
      FrameParams unturned = f;
      unturned.camera = fitCamera(rotated.boxMin(), rotated.boxMax(), az, 25, 40.0 / 32);
      const Image wrong = renderReference(rotated, unturned);
      double worst = 0;
      for (std::size_t p = 0; p < wrong.pixels.size(); ++p)
        for (int ch = 0; ch < 4; ++ch)
          worst = std::max(worst, std::abs(double(wrong.pixels[p][ch] - expected.pixels[p][ch])));
      EXPECT_GT(worst, 0.05) << what;
    }
}

TEST(OrientedRendering, TheCameraTurnIsARotationAboutTheCentre) {
  const Volume rotated = rotatedVolume();
  const Camera world = fitCamera(rotated.boxMin(), rotated.boxMax(), 10, 20, 1.0);
  const Camera c = cameraInFrame(world, rotated);
  EXPECT_EQ(c.center, world.center);
  EXPECT_NEAR(glm::length(c.eye - c.center), glm::length(world.eye - world.center), 1e-12);
  EXPECT_NEAR(glm::length(rotated.direction() * (c.up) - world.up), 0, 1e-12);
  // An axis-aligned volume keeps the camera bit for bit.
  const Volume plain = makeVolume({4, 4, 4}, field);
  EXPECT_EQ(cameraInFrame(world, plain), world);
}

}  // namespace
}  // namespace voxplore
