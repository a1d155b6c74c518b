// The projection modes (docs/rendering-model.md, section 10): MIP, MinIP and average in the
// reference renderer against closed forms, the fast renderer against the reference on every
// instruction set with and without clipping, and what the fast renderer may skip.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <string>

#include "kernels/dispatch.h"
#include "render/fast_renderer.h"
#include "render/reference_renderer.h"
#include "render_scenes.h"
#include "render_test_util.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::expectClose;
using test::expectNear;
using test::kAlongX;
using test::makeVolume;

/// Opacity v / 100 and colour (v / 100, 1 - v / 100, 0.5) over [0, 100]: the pixel of value v
/// is (a c, a) with a = v / 100.
FrameParams rampFrame(RenderMode mode) {
  FrameParams f;
  f.tf.opacity = {{0.0, 0.0}, {100.0, 1.0}};
  f.tf.color = {{0.0, {0, 1, 0.5}}, {100.0, {1, 0, 0.5}}};
  f.mode = mode;
  f.sampling.step = 0.3;
  return f;
}

glm::dvec4 pixelOf(double v) {
  const double a = v / 100.0;
  return {a * a, a * (1 - a), a * 0.5, a};
}

TEST(Modes, MipMinIpAndAverageOfARampAreItsLastFirstAndMeanSamples) {
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return 4.0 * i + 1; });
  double mean = 0;
  for (int k = 0; k < 50; ++k) mean += 4 * 0.3 * k + 1;
  mean /= 50;
  const struct {
    RenderMode mode;
    double value;
  } cases[] = {
      {RenderMode::Mip, 4 * 14.7 + 1}, {RenderMode::MinIp, 1}, {RenderMode::Average, mean}};
  for (const auto& c : cases) {
    SCOPED_TRACE(renderModeName(c.mode));
    const RaySample s = integrateRayReference(v, rampFrame(c.mode), kAlongX);
    EXPECT_EQ(s.samples, 50u);
    for (int ch = 0; ch < 4; ++ch) expectNear(s.rgba[ch], pixelOf(c.value)[ch]);
  }
}

TEST(Modes, OnlyTheSamplesInsideTheClippedRegionAreReduced) {
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return 4.0 * i + 1; });
  // x in [2.05, 6.1]: samples k = 7 ... 20, x = 2.1 ... 6.0.
  FrameParams f = rampFrame(RenderMode::Mip);
  f.clip.box = CropBox{{2.05, 0, 0}, {6.1, 15, 15}};
  expectNear(integrateRayReference(v, f, kAlongX).rgba.a, (4 * 6.0 + 1) / 100);
  f.mode = RenderMode::MinIp;
  expectNear(integrateRayReference(v, f, kAlongX).rgba.a, (4 * 2.1 + 1) / 100);
  f.mode = RenderMode::Average;
  expectNear(integrateRayReference(v, f, kAlongX).rgba.a, (4 * (2.1 + 6.0) / 2 + 1) / 100);
  // Nothing left: no sample, a clear pixel (not the TF at some value).
  f.clip.box = CropBox{{2.05, 0, 0}, {2.09, 15, 15}};
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, glm::dvec4(0.0));
}

TEST(Modes, TheMipOfAConeIsItsHeightAtTheRaysClosestPoint) {
  // f = 40 - |x - c| (voxel units, c the centre): the maximum along a ray is 40 minus the ray's
  // distance from c, to within the sampling (half a step of slope 1) and the trilinear
  // interpolation of the cone's tip (a voxel).
  const glm::dvec3 c(20, 20, 20);
  const Volume v = makeVolume({41, 41, 41}, [&](int i, int j, int k) {
    return 40.0 - glm::length(glm::dvec3(i, j, k) - c);
  });
  FrameParams f;
  f.tf.opacity = {{0.0, 0.0}, {40.0, 1.0}};
  f.mode = RenderMode::Mip;
  f.sampling.step = 0.25;
  for (double offset : {0.0, 3.3, 7.9, 12.4}) {
    const glm::dvec3 dir = glm::normalize(glm::dvec3(1, 0.3, -0.2));
    const glm::dvec3 side = glm::normalize(glm::cross(dir, glm::dvec3(0, 0, 1)));
    const Ray ray{c + offset * side - 60.0 * dir, dir};
    const double expected = (40.0 - offset) / 40.0;  // a(v) = v / 40
    EXPECT_NEAR(integrateRayReference(v, f, ray).rgba.a, expected, (0.125 + 1.0) / 40) << offset;
  }
}

TEST(Modes, TransparentFloorAndCeilingOfTransferFunctions) {
  TransferFunction tf;
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(transparentFloor(tf), inf);  // no opacity anywhere
  tf.opacity = {{10, 0}, {20, 0}, {30, 0.5}, {40, 0}, {50, 0}};
  EXPECT_EQ(transparentFloor(tf), 20);
  EXPECT_EQ(transparentCeiling(tf), 40);
  tf.opacity = {{10, 0.1}, {20, 0.3}};
  EXPECT_EQ(transparentFloor(tf), -inf);
  EXPECT_EQ(transparentCeiling(tf), inf);
  tf.opacity = {{10, 0}, {20, 0}};
  EXPECT_EQ(transparentFloor(tf), inf);
  EXPECT_EQ(transparentCeiling(tf), -inf);
}

// The isosurface mode starts in the middle of what the transfer function shows, within the
// volume's values (values 1 to 61 here).
TEST(Modes, TheDefaultIsovalueIsTheMiddleOfWhatTheTransferFunctionShows) {
  const Volume v = makeVolume({16, 4, 4}, [](int i, int, int) { return 4.0 * i + 1; });
  TransferFunction tf;
  tf.opacity = {{0, 0}, {20, 0}, {30, 0.5}, {40, 0}, {50, 0}};
  EXPECT_EQ(defaultIsovalue(tf, v), 30);  // between the floor 20 and the ceiling 40
  tf.opacity = {{0, 0.2}, {100, 0.8}};
  EXPECT_EQ(defaultIsovalue(tf, v), 31);  // shows everything: the middle of 1..61
  tf.opacity = {{0, 0}, {100, 0}};
  EXPECT_EQ(defaultIsovalue(tf, v), 31);  // shows nothing: the middle of the values
}

class ModesFastVsReference : public testing::TestWithParam<test::Scene> {};

TEST_P(ModesFastVsReference, WithinOneStepOf255ForEveryModeInstructionSetAndCut) {
  const test::Scene& s = GetParam();
  const Volume v = generateVolume(s.kind, s.dims, s.type, 7);
  FrameParams f = test::frameFor(s, v);
  // Transfer functions with a transparent floor (MIP) or ceiling (MinIP), so that they may skip.
  const double lo = v.minValue(), span = v.maxValue() - v.minValue();
  auto opacityFor = [&](RenderMode m) -> std::vector<OpacityPoint> {
    if (m == RenderMode::Mip) return {{lo + 0.2 * span, 0.0}, {lo + span, 0.9}};
    if (m == RenderMode::MinIp) return {{lo, 0.9}, {lo + 0.8 * span, 0.0}};
    return {{lo, 0.1}, {lo + span, 0.9}};
  };
  FastRenderer fast(v, 8);
  Clip cut;
  cut.box = CropBox{v.boxMin() + 0.15 * (v.boxMax() - v.boxMin()), v.boxMax()};
  cut.planes = {
      {0.5, -1, 0.3, glm::dot(glm::dvec3(0.5, -1, 0.3), 0.5 * (v.boxMin() + v.boxMax()))}};
  for (RenderMode mode : {RenderMode::Mip, RenderMode::MinIp, RenderMode::Average}) {
    for (bool clipped : {false, true}) {
      f.mode = mode;
      f.tf.opacity = opacityFor(mode);
      f.clip = clipped ? cut : Clip{};
      const std::string what =
          std::string(s.name) + " " + renderModeName(mode) + (clipped ? " clipped" : "");
      const Image ref = renderReference(v, f);
      double peak = 0;
      for (const glm::vec4& p : ref.pixels) peak = std::max(peak, double(p.a));
      EXPECT_GT(peak, 0.05) << what << ": the scene shows something";
      test::expectFastMatches(fast, f, ref, what);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ModesFastVsReference, testing::ValuesIn(test::kScenes),
                         [](const testing::TestParamInfo<test::Scene>& i) {
                           return std::string(i.param.name);
                         });

TEST(Modes, JitteredAndDifferentialLatticesAreReducedAsTheReferenceReducesThem) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {33, 33, 33}, VoxelType::UInt8);
  FrameParams f = test::frameFor(test::kScenes[0], v);
  FastRenderer fast(v, 8);
  for (RenderMode mode : {RenderMode::Mip, RenderMode::Average}) {
    f.mode = mode;
    f.sampling.jitter = true;
    f.sampling.jitterSeed = 2;
    expectClose(fast.render(f), renderReference(v, f), 1.0 / 255, "jitter");
    f.sampling.jitter = false;
    const double d = glm::length(f.camera.center - f.camera.eye);
    f.sampling.rda = 0.01;
    f.sampling.dtMin = 0.004 * d;
    f.sampling.dtMax = 0.02 * d;
    expectClose(fast.render(f), renderReference(v, f), 1.0 / 255, "differential");
    f.sampling.rda = 0;
  }
}

TEST(Modes, MipSkipsWhatCannotRaiseAMaximumAndStillGivesTheImageOfEverySample) {
  // A bright sphere in a dim volume: once a packet's rays hold the sphere's values, the dim
  // nodes behind it cannot raise them; and below the transparent floor nothing counts.
  const Volume v = generateVolume(ProceduralKind::Sphere, {64, 64, 64}, VoxelType::UInt8);
  FrameParams f;
  f.width = f.height = 64;
  f.tf = preset("grayscale", v.minValue(), v.maxValue());
  f.tf.opacity = {{v.minValue() + 0.1 * (v.maxValue() - v.minValue()), 0.0},
                  {v.maxValue(), 1.0}};  // a transparent floor
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  FastRenderer fast(v, 4);
  FastStats mip, average, none;
  f.mode = RenderMode::Average;
  fast.render(f, &average);
  f.mode = RenderMode::Mip;
  const Image withBvh = fast.render(f, &mip);
  const Image without = fast.render(f, &none, {.bvh = false});
  expectClose(withBvh, without, 1e-6, "the BVH's skipping changes no pixel");
  expectClose(withBvh, renderReference(v, f), 1.0 / 255, "reference");
  EXPECT_LT(double(mip.samples), 0.85 * double(average.samples));
  EXPECT_GT(mip.nodesEmpty, 0u);
  // A transparent floor above every value: nothing to march, a clear image.
  f.tf.opacity = {{v.maxValue(), 0.0}, {v.maxValue() + 1, 1.0}};
  FastStats floor;
  const Image clear = fast.render(f, &floor);
  EXPECT_EQ(floor.samples, 0u);
  for (const glm::vec4& p : clear.pixels) ASSERT_EQ(p, glm::vec4(0.0f));
}

TEST(Probe, APixelShowsWhereItsOpacityReachesOneHalfOrItsMaximum) {
  // The ramp f = 4 x + 1 seen straight down +x through its middle pixel: opacity 0.5 per unit
  // length reaches one half at the second sample (x = 0.3: 1 - 0.5^0.3 twice is 0.34, three
  // times 0.46, four times 0.56, at x = 0.9); the maximum is the last sample's (x = 14.7).
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return 4.0 * i + 1; });
  FrameParams f = rampFrame(RenderMode::Dvr);
  f.tf.opacity = {{0.0, 0.5}};
  f.lighting.mode = LightingMode::Off;
  f.width = f.height = 1;
  f.camera.projection = Projection::Orthographic;
  f.camera.eye = {-5, 7.3, 7.7};
  f.camera.center = {0, 7.3, 7.7};
  f.camera.up = {0, 0, 1};
  f.camera.height = 1;
  Probe p = probePixel(v, f, 0, 0);
  ASSERT_TRUE(p.hit);
  expectNear(p.world.x, 0.9);
  expectNear(p.world.y, 7.3);
  expectNear(p.value, 4 * 0.9 + 1);
  expectNear(p.index.x, 0.9);
  f.mode = RenderMode::Mip;
  p = probePixel(v, f, 0, 0);
  ASSERT_TRUE(p.hit);
  expectNear(p.world.x, 14.7);
  expectNear(p.value, 4 * 14.7 + 1);
  f.mode = RenderMode::Average;
  p = probePixel(v, f, 0, 0);
  EXPECT_FALSE(p.hit);
  ASSERT_TRUE(p.hasValue);
  expectNear(p.value, 4 * 0.3 * 24.5 + 1);  // the mean of k = 0 ... 49
  // A transparent volume shows no point.
  f.mode = RenderMode::Dvr;
  f.tf.opacity = {{0.0, 0.0}};
  EXPECT_FALSE(probePixel(v, f, 0, 0).hit);
  EXPECT_FALSE(probePixel(v, f, 0, 0).hasValue);
}

TEST(Isosurface, ARampsSurfaceIsHitWhereItsValueCrossesToATenThousandthOfAVoxel) {
  // f = 4 x + 1: the surface f = 30.3 is the plane x = 7.325, between the samples x = 7.2 and
  // 7.5 of a ray along +x; lit by the headlight along the gradient (+x), |n . l| = 1.
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return 4.0 * i + 1; });
  FrameParams f = rampFrame(RenderMode::Iso);
  f.iso.value = 30.3;
  f.tf.color = {{0.0, {0.2, 0.4, 0.6}}, {100.0, {0.2, 0.4, 0.6}}};
  f.lighting.mode = LightingMode::Diffuse;
  const RaySample s = integrateRayReference(v, f, kAlongX);
  EXPECT_NEAR(s.shown - 5.0, 7.325, 1e-4);  // (the ray starts 5 before the box)
  const double lit = std::min(1.0, f.lighting.ka + f.lighting.kd);
  for (int ch = 0; ch < 3; ++ch) expectNear(s.rgba[ch], lit * glm::dvec3(0.2, 0.4, 0.6)[ch]);
  expectNear(s.rgba.a, 1.0);
  // Its opacity as given; a surface the ray never reaches, or one cut away, is not seen.
  f.iso.opacity = 0.4;
  expectNear(integrateRayReference(v, f, kAlongX).rgba.a, 0.4);
  f.iso.value = 100;
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, glm::dvec4(0.0));
  f.iso.value = 30.3;
  f.clip.box = CropBox{{8, 0, 0}, {15, 15, 15}};
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, glm::dvec4(0.0));
}

TEST(Isosurface, ASpheresSurfaceIsHitAtItsRadius) {
  // f = |x - c| (voxel units): the surface f = 9 is the sphere of radius 9; a ray at distance
  // b from the centre meets it sqrt(81 - b^2) before the centre (to the trilinear
  // interpolation of the distance, a small fraction of a voxel at this radius).
  const glm::dvec3 c(15, 15, 15);
  const Volume v = makeVolume(
      {31, 31, 31}, [&](int i, int j, int k) { return glm::length(glm::dvec3(i, j, k) - c); });
  FrameParams f = rampFrame(RenderMode::Iso);
  f.iso.value = 9;
  f.sampling.step = 0.5;
  for (double b : {0.0, 2.5, 5.0, 7.5}) {
    const glm::dvec3 dir = glm::normalize(glm::dvec3(1, 0.4, 0.2));
    const glm::dvec3 side = glm::normalize(glm::cross(dir, glm::dvec3(0, 0, 1)));
    const Ray ray{c + b * side - 40.0 * dir, dir};
    const RaySample s = integrateRayReference(v, f, ray);
    ASSERT_TRUE(std::isfinite(s.shown)) << b;
    EXPECT_NEAR(s.shown, 40.0 - std::sqrt(81.0 - b * b), 0.05) << b;
  }
}

class IsoFastVsReference : public testing::TestWithParam<test::Scene> {};

TEST_P(IsoFastVsReference, WithinOneStepOf255ForEveryInstructionSetAndCut) {
  const test::Scene& s = GetParam();
  const Volume v = generateVolume(s.kind, s.dims, s.type, 7);
  FrameParams f = test::frameFor(s, v);
  f.mode = RenderMode::Iso;
  f.iso.value = v.minValue() + 0.45 * (v.maxValue() - v.minValue());
  FastRenderer fast(v, 8);
  Clip cut;
  cut.planes = {
      {0.5, -1, 0.3, glm::dot(glm::dvec3(0.5, -1, 0.3), 0.5 * (v.boxMin() + v.boxMax()))}};
  for (bool clipped : {false, true}) {
    f.clip = clipped ? cut : Clip{};
    const std::string what = std::string(s.name) + (clipped ? " clipped" : "");
    const Image ref = renderReference(v, f);
    int hit = 0;
    for (const glm::vec4& p : ref.pixels) hit += p.a > 0;
    EXPECT_GT(hit, 20) << what << ": the surface is seen";
    test::expectFastMatches(fast, f, ref, what);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, IsoFastVsReference, testing::ValuesIn(test::kScenes),
                         [](const testing::TestParamInfo<test::Scene>& i) {
                           return std::string(i.param.name);
                         });

TEST(Isosurface, NodesWithoutTheIsovalueAreSkippedAndChangeNoPixel) {
  const Volume v = generateVolume(ProceduralKind::Sphere, {64, 64, 64}, VoxelType::UInt8);
  FrameParams f;
  f.width = f.height = 64;
  f.tf = preset("grayscale", v.minValue(), v.maxValue());
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  f.mode = RenderMode::Iso;
  f.iso.value = 0.5 * (v.minValue() + v.maxValue());
  FastRenderer fast(v, 4);
  FastStats with, without;
  const Image a = fast.render(f, &with), b = fast.render(f, &without, {.bvh = false});
  expectClose(a, b, 1e-6, "the BVH's skipping changes no pixel");
  expectClose(a, renderReference(v, f), 1.0 / 255, "reference");
  EXPECT_LT(double(with.samples), 0.5 * double(without.samples));
  EXPECT_GT(with.nodesEmpty, 0u);
}

}  // namespace
}  // namespace voxplore
