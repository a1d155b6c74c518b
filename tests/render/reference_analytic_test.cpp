// The reference renderer against closed forms of the rendering model (docs/rendering-model.md,
// sections 2-5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>

#include "render/reference_renderer.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::makeVolume;

FrameParams unlitFrame(double opacity, glm::dvec3 color, double u = 0.0) {
  FrameParams f;
  f.tf.opacity = {{0.0, opacity}};
  f.tf.color = {{0.0, color}};
  f.tf.referenceLength = u;
  f.lighting.mode = LightingMode::Off;
  f.sampling.earlyTermination = 0.0;
  return f;
}

Ray makeRay(glm::dvec3 o, glm::dvec3 d) {
  return Ray{o, glm::normalize(d)};
}

double slabOpacity(double a, double L, double u) {
  return 1.0 - std::pow(1.0 - a, L / u);
}

constexpr double kRel = 1e-9;

void expectRel(double actual, double expected, double rel = kRel) {
  EXPECT_NEAR(actual, expected, rel * std::max(1.0, std::abs(expected)))
      << "actual " << actual << " expected " << expected;
}

struct SlabCase {
  glm::dvec3 origin, direction;
  double length;  // the ray's length inside the 16^3 box [0, 15]^3
  const char* name;
};

TEST(ReferenceAnalytic, ConstantVolumeMatchesSlabFormulaForManyLengthsStepsAndReferenceLengths) {
  const Volume v = makeVolume({16, 16, 16}, [](int, int, int) { return 100.0; });
  const glm::dvec3 c(0.8, 0.4, 0.2);
  const SlabCase cases[] = {
      {{-5, 7.3, 7.7}, {1, 0, 0}, 15.0, "axis x"},
      {{7.3, 20, 7.7}, {0, -1, 0}, 15.0, "axis -y"},
      {{-1, -1, 7.5}, {1, 1, 0}, 15.0 * std::sqrt(2.0), "face diagonal"},
      {{-1, -2, -2}, {1, 2, 2}, 22.5, "through a corner"},
      {{7, 7, 7}, {0, 0, 1}, 8.0, "eye inside"},
  };
  for (const auto& sc : cases) {
    for (double step : {0.5, 0.3, 1.7, 0.0625}) {
      for (double u : {1.0, 0.5, 2.0}) {
        for (double a : {0.05, 0.3, 0.9}) {
          FrameParams f = unlitFrame(a, c, u);
          f.sampling.step = step;
          const RaySample s = integrateRayReference(v, f, makeRay(sc.origin, sc.direction));
          const double A = slabOpacity(a, sc.length, u);
          SCOPED_TRACE(testing::Message()
                       << sc.name << " step " << step << " u " << u << " a " << a);
          expectRel(s.rgba.a, A);
          for (int ch = 0; ch < 3; ++ch) expectRel(s.rgba[ch], c[ch] * A);
        }
      }
    }
  }
}

TEST(ReferenceAnalytic, OrthographicImageOfConstantVolumeIsTheSlabFormulaEverywhereInside) {
  const Volume v = makeVolume({16, 16, 16}, [](int, int, int) { return 3.0; }, {0.5, 0.5, 0.5});
  FrameParams f = unlitFrame(0.2, {1, 1, 1});
  f.width = f.height = 32;
  f.camera.projection = Projection::Orthographic;
  f.camera.eye = {3.75, -10, 3.75};
  f.camera.center = {3.75, 3.75, 3.75};
  f.camera.up = {0, 0, 1};
  f.camera.height = 7.0;  // inside the 7.5-wide box
  const Image img = renderReference(v, f);
  const double A = slabOpacity(0.2, 7.5, 0.5);               // u defaults to the smallest spacing
  for (const auto& p : img.pixels) expectRel(p.a, A, 1e-6);  // float image
}

TEST(ReferenceAnalytic, LinearRampWithLinearOpacityMatchesClosedFormWhenPreIntegrated) {
  // f(x) = x on a 16^3 grid of spacing 1; a(v) linear from 0.02 at v = 0 to 0.05 at v = 15.
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return double(i); });
  FrameParams f = unlitFrame(0.0, {0.3, 0.6, 0.9}, 1.0);
  f.tf.opacity = {{0.0, 0.02}, {15.0, 0.05}};
  f.sampling.preIntegration = true;
  // Integral of -ln(1 - a(v)) over [0, 15] with b = 1 - a linear from 0.98 to 0.95.
  const double b0 = 0.98, b1 = 0.95;
  const double integral = 15.0 * (1.0 - (b1 * std::log(b1) - b0 * std::log(b0)) / (b1 - b0));
  const double A = 1.0 - std::exp(-integral);
  for (double step : {0.5, 0.37, 2.0, 3.0}) {
    f.sampling.step = step;
    SCOPED_TRACE(testing::Message() << "step " << step);
    const RaySample s = integrateRayReference(v, f, makeRay({-3, 7.5, 7.5}, {1, 0, 0}));
    expectRel(s.rgba.a, A);
    for (int ch = 0; ch < 3; ++ch) expectRel(s.rgba[ch], f.tf.color[0].color[ch] * A);
    // Backwards along the ramp (values decreasing) gives the same opacity.
    const RaySample back = integrateRayReference(v, f, makeRay({20, 7.5, 7.5}, {-1, 0, 0}));
    expectRel(back.rgba.a, A);
  }
}

TEST(ReferenceAnalytic, LinearRampPostClassifiedConvergesAtFirstOrderToClosedForm) {
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return double(i); });
  FrameParams f = unlitFrame(0.0, {1, 1, 1}, 1.0);
  f.tf.opacity = {{0.0, 0.02}, {15.0, 0.05}};
  const double b0 = 0.98, b1 = 0.95;
  const double A =
      1.0 - std::exp(-15.0 * (1.0 - (b1 * std::log(b1) - b0 * std::log(b0)) / (b1 - b0)));
  double previous = 0;
  for (double step : {0.25, 0.125, 0.0625, 0.03125}) {
    f.sampling.step = step;
    const double err =
        std::abs(integrateRayReference(v, f, makeRay({-3, 7.5, 7.5}, {1, 0, 0})).rgba.a - A);
    EXPECT_LT(err, 0.01 * step) << "step " << step;
    if (previous > 0) {
      EXPECT_NEAR(previous / err, 2.0, 0.1) << "first-order convergence at step " << step;
    }
    previous = err;
  }
}

TEST(ReferenceAnalytic, TwoSlabsComposeFrontToBack) {
  // x < 8 holds 10, x >= 8 holds 90; samples at voxel centres (step 1, u = 1).
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return i < 8 ? 10.0 : 90.0; });
  const double a1 = 0.1, a2 = 0.25;
  const glm::dvec3 c1(1, 0.2, 0.1), c2(0.1, 0.3, 1);
  FrameParams f = unlitFrame(0, {0, 0, 0}, 1.0);
  f.tf.opacity = {{10, a1}, {90, a2}};
  f.tf.color = {{10, c1}, {90, c2}};
  f.sampling.step = 1.0;
  const RaySample s = integrateRayReference(v, f, makeRay({0, 5, 5}, {1, 0, 0}));
  const double A1 = 1 - std::pow(1 - a1, 8), A2 = 1 - std::pow(1 - a2, 7);  // samples 0..7, 8..14
  EXPECT_EQ(s.samples, 15u);
  EXPECT_NEAR(s.rgba.a, 1 - (1 - A1) * (1 - A2), 1e-12);
  for (int ch = 0; ch < 3; ++ch)
    EXPECT_NEAR(s.rgba[ch], c1[ch] * A1 + (1 - A1) * c2[ch] * A2, 1e-12);
}

TEST(ReferenceAnalytic, EarlyTerminationStopsOnceOpacityReachesThreshold) {
  const Volume v = makeVolume({64, 8, 8}, [](int, int, int) { return 1.0; });
  FrameParams f = unlitFrame(0.5, {1, 1, 1}, 1.0);
  f.sampling.step = 1.0;
  f.sampling.earlyTermination = 1.0 / 512.0;
  const RaySample s = integrateRayReference(v, f, makeRay({-1, 3, 3}, {1, 0, 0}));
  EXPECT_GE(s.rgba.a, 1.0 - 1.0 / 512.0);
  EXPECT_EQ(s.samples, 9u);  // 1 - 0.5^9 is the first >= 1 - 1/512
  f.sampling.earlyTermination = 0.0;
  EXPECT_EQ(integrateRayReference(v, f, makeRay({-1, 3, 3}, {1, 0, 0})).samples, 63u);
}

TEST(ReferenceAnalytic, ConstantRegionIsUnlitAndRampIsLitByHeadlight) {
  const glm::dvec3 c(0.5, 0.2, 0.1);
  FrameParams f = unlitFrame(0.1, c, 1.0);
  f.lighting.mode = LightingMode::Phong;
  const double A = slabOpacity(0.1, 15, 1);
  {
    const Volume v = makeVolume({16, 16, 16}, [](int, int, int) { return 7.0; });
    const RaySample s = integrateRayReference(v, f, makeRay({-1, 4, 4}, {1, 0, 0}));
    for (int ch = 0; ch < 3; ++ch) expectRel(s.rgba[ch], c[ch] * (0.2 + 0.7) * A);
  }
  {
    // Gradient along x, the headlight along -x: |n.l| = |n.h| = 1.
    const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return double(i); });
    const RaySample s = integrateRayReference(v, f, makeRay({-1, 4, 4}, {1, 0, 0}));
    for (int ch = 0; ch < 3; ++ch) expectRel(s.rgba[ch], std::min(1.0, c[ch] * 0.9 + 0.3) * A);
    f.lighting.mode = LightingMode::Diffuse;
    const RaySample d = integrateRayReference(v, f, makeRay({-1, 4, 4}, {1, 0, 0}));
    for (int ch = 0; ch < 3; ++ch) expectRel(d.rgba[ch], c[ch] * 0.9 * A);
    // Seen across the gradient (n perpendicular to l): ambient only plus a zero specular.
    const RaySample side = integrateRayReference(v, f, makeRay({4, -1, 4}, {0, 1, 0}));
    EXPECT_GT(side.rgba.a, 0);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(side.rgba[ch] / side.rgba.a, c[ch] * 0.2, 1e-9);
  }
}

TEST(ReferenceAnalytic, LightingNeverChangesOpacity) {
  const Volume v = makeVolume(
      {12, 12, 12}, [](int i, int j, int k) { return std::sin(i * 0.7) + j * 0.1 + k * k * 0.02; });
  FrameParams f;
  f.width = f.height = 24;
  f.tf.opacity = {{-1, 0}, {0, 0.1}, {2, 0.4}};
  f.tf.color = {{-1, {1, 0, 0}}, {2, {0, 0, 1}}};
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  f.lighting.mode = LightingMode::Off;
  const Image off = renderReference(v, f);
  f.lighting.mode = LightingMode::Phong;
  const Image phong = renderReference(v, f);
  for (std::size_t i = 0; i < off.pixels.size(); ++i) EXPECT_EQ(off.pixels[i].a, phong.pixels[i].a);
}

TEST(ReferenceAnalytic, ImageIsBitIdenticalForAnyThreadCount) {
  const Volume v = makeVolume({20, 18, 16}, [](int i, int j, int k) {
    return std::cos(i * 0.4) * std::sin(j * 0.3) + k * 0.05;
  });
  FrameParams f;
  f.width = 40;
  f.height = 30;
  f.tf.opacity = {{-1, 0}, {0.2, 0.05}, {1.2, 0.5}};
  f.tf.color = {{-1, {0.2, 0.4, 1}}, {1.2, {1, 0.9, 0.3}}};
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 40, 25, 40.0 / 30.0);
  f.sampling.jitter = true;
  f.threads = 1;
  const Image one = renderReference(v, f);
  for (int t : {2, 4}) {
    f.threads = t;
    const Image other = renderReference(v, f);
    ASSERT_EQ(other.pixels.size(), one.pixels.size());
    EXPECT_EQ(
        std::memcmp(other.pixels.data(), one.pixels.data(), one.pixels.size() * sizeof(glm::vec4)),
        0)
        << "threads " << t;
  }
}

TEST(ReferenceAnalytic, PreIntegrationOfEqualValuesEqualsTheSlabFormula) {
  TransferFunction tf;
  tf.opacity = {{0, 0.0}, {10, 0.8}};
  for (double v : {0.0, 2.5, 5.0, 9.999, 10.0, 12.0}) {
    const double u = 0.7;
    EXPECT_DOUBLE_EQ(meanExtinction(tf, v, v, u), extinction(tf.opacityAt(v), u)) << v;
    // A tiny difference gives (to first order) the same value, never a division blow-up.
    EXPECT_NEAR(meanExtinction(tf, v, v + 1e-13, u), extinction(tf.opacityAt(v), u), 1e-9);
  }
}

}  // namespace
}  // namespace voxplore
