// The limits that keep every frame bounded (docs/rendering-model.md, section 8): however fine a
// step a session or command asks for, no ray takes more than 2^17 + 1 samples, both renderers
// take the same raised step, and every lattice index a frame can reach is exact.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "kernels/march.h"
#include "procedural/procedural.h"
#include "render/fast_renderer.h"
#include "render/frame.h"
#include "render/reference_renderer.h"
#include "render_test_util.h"

namespace voxplore {
namespace {

constexpr std::uint64_t kMostSamplesOnARay = (std::uint64_t{1} << 17) + 1;

/// A faint constant-opacity frame of a volume: every ray runs through the whole box (no early
/// termination, nothing empty to skip), so its samples are the lattice's.
FrameParams faintFrame(const Volume& v, double step) {
  FrameParams f;
  f.width = f.height = 12;
  f.tf.opacity = {{v.minValue(), 0.002}, {v.maxValue(), 0.004}};
  f.tf.color = {{v.minValue(), {1, 0.5, 0}}, {v.maxValue(), {0, 0.5, 1}}};
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  f.lighting.mode = LightingMode::Off;
  f.sampling.step = step;
  f.sampling.earlyTermination = 0.0;
  f.sampling.deltaP = 0.0;
  return f;
}

TEST(SamplingLimits, StepsAboveTheFloorAreTakenAsGiven) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {40, 30, 20}, VoxelType::UInt8);
  for (double step : {2.0, 0.5, 1.0 / 32, 1.0 / 1024}) {
    const FrameParams f = faintFrame(v, step);
    const SampleSpacing s = sampleSpacing(f, v);
    EXPECT_EQ(s.dt, step * referenceLength(f, v)) << step;  // exactly: the same bits
    EXPECT_FALSE(s.raised) << step;
    EXPECT_EQ(s.step, step);
  }
}

TEST(SamplingLimits, AStepFarBelowAnythingUsefulIsRaisedToTheFloorInBothRenderers) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {24, 20, 16}, VoxelType::UInt8);
  const double diagonal = glm::length(v.boxMax() - v.boxMin());
  for (double step : {1e-300, 1e-9, 1e-6}) {
    SCOPED_TRACE(testing::Message() << "step " << step);
    const FrameParams f = faintFrame(v, step);
    const SampleSpacing s = sampleSpacing(f, v);
    EXPECT_TRUE(s.raised);
    EXPECT_DOUBLE_EQ(s.dt, diagonal / 131072.0);
    EXPECT_DOUBLE_EQ(s.step, s.dt / referenceLength(f, v));
    // The same image as asking for the raised step itself, in each renderer.
    FrameParams raised = f;
    raised.sampling.step = s.step;
    RenderStats rs;
    const Image ref = renderReference(v, f, &rs);
    EXPECT_GT(rs.rays, 0u);
    EXPECT_LE(rs.samples, rs.rays * kMostSamplesOnARay);
    EXPECT_GE(rs.samples, rs.rays * 1000);  // (the rays do cross the volume at the floor)
    test::expectClose(renderReference(v, raised), ref, 1e-12, "reference at the raised step");
    FastRenderer fast(v, 8);
    FastStats fs;
    const Image img = fast.render(f, &fs);
    EXPECT_LE(fs.samples, fs.rays * kMostSamplesOnARay);
    test::expectClose(fast.render(raised), img, 0.0, "fast at the raised step");
    test::expectClose(img, ref, 1.0 / 255, "fast against reference at the floor");
  }
}

TEST(SamplingLimits, ATinyReferenceLengthCannotMakeAFrameRunAway) {
  // The step is in units of u, which a session may set to anything positive.
  const Volume v = generateVolume(ProceduralKind::Sphere, {20, 20, 20}, VoxelType::Float32);
  FrameParams f = faintFrame(v, 0.5);
  // Opacities per 1e-200 world units that make an extinction of 0.01 to 0.02 per world unit.
  f.tf.referenceLength = 1e-200;
  f.tf.opacity = {{v.minValue(), 1e-202}, {v.maxValue(), 2e-202}};
  const SampleSpacing s = sampleSpacing(f, v);
  EXPECT_TRUE(s.raised);
  FastRenderer fast(v, 8);
  FastStats fs;
  const Image img = fast.render(f, &fs);
  EXPECT_LE(fs.samples, fs.rays * kMostSamplesOnARay);
  RenderStats rs;
  test::expectClose(img, renderReference(v, f, &rs), 1.0 / 255, "fast against reference");
  EXPECT_LE(rs.samples, rs.rays * kMostSamplesOnARay);
}

TEST(SamplingLimits, DifferentialSamplingsSmallestStepIsRaisedToTheFloorToo) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {24, 20, 16}, VoxelType::UInt8);
  FrameParams f = faintFrame(v, 0.5);
  f.sampling.rda = 1e-9;
  f.sampling.dtMin = 1e-12;
  f.sampling.dtMax = 1e-11;
  const SampleSpacing s = sampleSpacing(f, v);
  EXPECT_TRUE(s.raised);
  EXPECT_DOUBLE_EQ(s.dtMin, glm::length(v.boxMax() - v.boxMin()) / 131072.0);
  EXPECT_EQ(s.dtMax, s.dtMin);
  EXPECT_EQ(s.dt, 0.5 * referenceLength(f, v));  // the uniform step is not the one raised
  RenderStats rs;
  const Image ref = renderReference(v, f, &rs);
  EXPECT_LE(rs.samples, rs.rays * kMostSamplesOnARay);
  FastRenderer fast(v, 8);
  FastStats fs;
  test::expectClose(fast.render(f, &fs), ref, 1.0 / 255, "differential at the floor");
  EXPECT_LE(fs.samples, fs.rays * kMostSamplesOnARay);
}

TEST(SamplingLimits, UnderDifferentialSamplingOnlyItsOwnSmallestStepCanBeRaised) {
  // The uniform step is not sampled under differential sampling: a tiny one raises nothing.
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {24, 20, 16}, VoxelType::UInt8);
  FrameParams f = faintFrame(v, 1e-9);
  f.sampling.rda = 0.01;
  f.sampling.dtMin = 0.2;
  f.sampling.dtMax = 1.0;
  SampleSpacing s = sampleSpacing(f, v);
  EXPECT_FALSE(s.raised);
  EXPECT_EQ(s.dtMin, 0.2);
  EXPECT_EQ(s.dtMax, 1.0);
  f.sampling.dtMin = 1e-12;
  s = sampleSpacing(f, v);
  EXPECT_TRUE(s.raised);
  EXPECT_NE(stepRaisedNote(f, s).find("differential sampling's smallest step"), std::string::npos)
      << stepRaisedNote(f, s);
}

TEST(Lattice, EveryIndexAFrameCanReachIsExactAndFoundAgainFromItsTime) {
  // A ray takes at most 2^17 + 1 samples (k = 0 .. 2^17), and leaf spans ask for the first
  // sample at or after its end: k up to 2^17 + 1.
  const std::int32_t last = (std::int32_t{1} << 17) + 1;
  for (float j : {0.0f, 0.3f, std::nextafter(1.0f, 0.0f)}) {
    for (float dt : {1.0f, 1e-3f, 7.7e-5f, 3.3e4f}) {
      float previous = -std::numeric_limits<float>::infinity();
      int wrong = 0;
      for (std::int32_t k = 0; k <= last; ++k) {
        const float tau = sampleTau(k, j, dt);
        wrong += !(tau > previous);  // strictly increasing: no two samples collapse
        if (k > 0) wrong += firstSampleAtOrAfter(tau, j, dt) != k;
        wrong += firstSampleAtOrAfter(std::nextafter(previous, tau), j, dt) != k && k > 0;
        previous = tau;
      }
      EXPECT_EQ(wrong, 0) << "jitter " << j << " dt " << dt;
    }
  }
}

TEST(Lattice, TheFirstSampleAfterAFarTimeIsTheLargestIndexNotAnOverflow) {
  const float inf = std::numeric_limits<float>::infinity();
  for (float tau : {1e30f, 3e38f, inf}) {
    const std::int32_t k = firstSampleAtOrAfter(tau, 0.5f, 1e-3f);
    EXPECT_EQ(k, kMaxSampleIndex) << tau;
  }
  EXPECT_EQ(firstSampleAtOrAfter(std::nanf(""), 0.5f, 1e-3f), 0);
  EXPECT_EQ(firstSampleAtOrAfter(-inf, 0.5f, 1e-3f), 0);
  // Far beyond any frame's indices but below 2^24 the answer is still the exact one.
  const std::int32_t far = (std::int32_t{1} << 24) - 3;
  EXPECT_EQ(firstSampleAtOrAfter(sampleTau(far, 0.0f, 1.0f), 0.0f, 1.0f), far);
}

}  // namespace
}  // namespace voxplore
