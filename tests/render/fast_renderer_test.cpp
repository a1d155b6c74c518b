// The fast renderer against the reference renderer (same step, same options), for every SIMD
// instruction set compiled in and the scalar twin; BVH on and off; counters; threads. The
// kernels' own tests are in tests/kernels, the classification's in classify_test.cpp.
#include "render/fast_renderer.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <glm/geometric.hpp>
#include <limits>
#include <random>
#include <utility>

#include "kernels/dispatch.h"
#include "procedural/procedural.h"
#include "render/quality.h"
#include "render/reference_renderer.h"
#include "render_scenes.h"
#include "render_test_util.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::expectClose;
using test::frameFor;
using test::kScenes;
using test::Scene;

class FastVsReference : public testing::TestWithParam<Scene> {};

TEST_P(FastVsReference, WithinOneStepOf255ForEveryInstructionSet) {
  const Scene& s = GetParam();
  const Volume v = generateVolume(s.kind, s.dims, s.type, 7);
  const FrameParams f = frameFor(s, v);
  const Image ref = renderReference(v, f);
  // Leaves of 8 (slabs of one cell) and of 16 (slabs of two) both cut their leaves' boxes.
  for (int L : {8, 16}) {
    FastRenderer fast(v, L);
    const std::string name = std::string(s.name) + " L=" + std::to_string(L);
    expectClose(fast.render(f, nullptr, {.kernel = KernelKind::Scalar}), ref, 1.0 / 255,
                name + " scalar");
    for (std::int64_t target : simdTargets()) {
      forceSimdTarget(target);
      SCOPED_TRACE(simdTargetName());
      expectClose(fast.render(f, nullptr, {.kernel = KernelKind::Simd}), ref, 1.0 / 255,
                  name + " " + simdTargetName());
    }
    forceSimdTarget(0);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, FastVsReference, testing::ValuesIn(kScenes),
                         [](const testing::TestParamInfo<Scene>& i) {
                           return std::string(i.param.name);
                         });

TEST(FastRenderer, BvhOnAndOffGiveTheSameImage) {
  const Volume v = generateVolume(ProceduralKind::Potential, {48, 40, 36}, VoxelType::UInt8, 3);
  FrameParams f = frameFor(kScenes[1], v);
  FastRenderer fast(v, 4);
  FastStats on, off;
  const Image a = fast.render(f, &on);
  const Image b = fast.render(f, &off, {.bvh = false});
  expectClose(a, b, 1e-6, "bvh on vs off");
  EXPECT_LT(on.samples, off.samples) << "the BVH skipped nothing";
  EXPECT_GT(on.nodesEmpty, 0u);
}

TEST(FastRenderer, SamplesMarchedAndSkippedMakeUpEachRaysLattice) {
  // Without early termination every ray's lattice runs to its end: without the BVH all of it is
  // marched, with it what is not marched is counted skipped; on the uniform lattice and on a
  // differential one. With termination, marched and skipped samples stop where the ray did.
  const Volume v = generateVolume(ProceduralKind::Potential, {48, 40, 36}, VoxelType::UInt8, 3);
  FrameParams f = frameFor(kScenes[1], v);
  FastRenderer fast(v, 4);
  for (double rda : {0.0, 0.002}) {
    f.sampling.rda = rda;
    f.sampling.dtMin = 0.1;
    f.sampling.dtMax = 2.0;
    f.sampling.earlyTermination = 0;
    FastStats on, off;
    fast.render(f, &on);
    fast.render(f, &off, {.bvh = false});
    EXPECT_EQ(off.samplesSkipped, 0u) << rda;
    EXPECT_GT(on.samplesSkipped, 0u) << rda;
    EXPECT_EQ(on.samples + on.samplesSkipped, off.samples) << rda;
    f.sampling.earlyTermination = 1.0 / 512;
    FrameParams opaque = f;
    for (auto& p : opaque.tf.opacity)
      if (p.opacity > 0) p.opacity = 0.95;
    FastStats stopped, whole;
    fast.render(opaque, &stopped);
    opaque.sampling.earlyTermination = 0;
    fast.render(opaque, &whole, {.bvh = false});
    EXPECT_GT(stopped.raysTerminated, 0u) << rda;
    EXPECT_LT(stopped.samples + stopped.samplesSkipped, whole.samples) << rda;
  }
}

TEST(FastRenderer, LeafBlocksCutOnlySamplesOfOpacityZero) {
  // A shell of a radial field: its leaves of 16 cells are mostly empty blocks of 4, so their
  // rays' spans are trimmed. Whatever is cut has opacity 0, so the image is the one without
  // the BVH to the bit, lit and unlit, with and without pre-integration, on every target.
  const Volume v = generateVolume(ProceduralKind::Sphere, {70, 64, 58}, VoxelType::UInt8, 1);
  const double lo = v.minValue(), span = v.maxValue() - lo;
  FrameParams f = frameFor(kScenes[0], v);
  f.tf = preset("viridis", lo, v.maxValue());
  f.tf.opacity = {{lo + 0.3 * span, 0.0}, {lo + 0.35 * span, 0.6}, {lo + 0.45 * span, 0.0}};
  f.sampling.deltaP = 0;  // no constant sub-volumes: every sample is marched the same way
  FastRenderer fast(v, 16);
  // The blocks take part: some leaf the traversal reaches has occupancy bits.
  const TfTables t = buildTfTables(f.tf, 1.0, v.minValue(), v.maxValue());
  std::vector<CellBox> boxes;
  std::vector<std::uint64_t> occupancy;
  std::vector<std::uint8_t> classes;
  std::vector<NodeBox> nodeBoxes;
  classifyNodes(fast.bvh(), t, boxes, occupancy, classes, nodeBoxes);
  int trimmed = 0;
  for (const BvhNode& n : fast.bvh().nodes())
    if (n.child() == 0 && !boxes[fast.bvh().brickIndex(n)].empty())
      trimmed += occupancy[fast.bvh().brickIndex(n)] != TfTables::kAllBlocks;
  ASSERT_GT(trimmed, 0);
  for (LightingMode mode : {LightingMode::Phong, LightingMode::Off})
    for (bool pre : {false, true}) {
      f.lighting.mode = mode;
      f.sampling.preIntegration = pre;
      const std::string what = std::string(mode == LightingMode::Off ? "unlit" : "Phong") +
                               (pre ? " pre-integrated" : "");
      FastStats on, off;
      const Image whole = fast.render(f, &off, {.bvh = false, .kernel = KernelKind::Scalar});
      ASSERT_GT(off.samples, 0u);
      expectClose(fast.render(f, &on, {.kernel = KernelKind::Scalar}), whole, 0.0,
                  what + " scalar");
      EXPECT_LT(on.samples, off.samples / 2) << what;
      for (std::int64_t target : simdTargets()) {
        forceSimdTarget(target);
        expectClose(fast.render(f), fast.render(f, nullptr, {.bvh = false}), 0.0,
                    what + " " + simdTargetName());
      }
      forceSimdTarget(0);
    }
}

TEST(FastRenderer, PixelsWhoseRaysMissTheVolumeStayClear) {
  // A small volume far away: most packets mix rays that hit with rays that miss.
  const Volume v = generateVolume(ProceduralKind::Sphere, {24, 24, 24}, VoxelType::UInt8);
  FrameParams f;
  f.width = 96;
  f.height = 80;
  f.tf = preset("grayscale", v.minValue(), v.maxValue());
  for (auto& p : f.tf.opacity) p.opacity = 1.0;
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 40, 30, 96.0 / 80.0, Projection::Perspective);
  f.camera.eye = f.camera.center + 3.0 * (f.camera.eye - f.camera.center);
  FastRenderer fast(v, 4);
  const Image ref = renderReference(v, f);
  for (int threads : {1, 2}) {
    f.threads = threads;
    const Image img = fast.render(f);
    expectClose(img, ref, 1.0 / 255, "small volume");
    int clear = 0;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        double t0, t1;
        const Ray ray = pixelRay(f.camera, cameraFrame(f.camera), x, y, f.width, f.height);
        if (intersectBox(ray, v.boxMin(), v.boxMax(), &t0, &t1) && t1 > std::max(t0, 0.0)) continue;
        EXPECT_EQ(img.at(x, y), glm::vec4(0.0f)) << x << "," << y;
        ++clear;
      }
    EXPECT_GT(clear, f.width * f.height / 2);
    // Into a framebuffer that holds another frame (the volume close up, covering every pixel):
    // the same pixels, the missed ones cleared.
    FrameParams close = f;
    close.camera = fitCamera(v.boxMin(), v.boxMax(), 40, 30, 96.0 / 80.0, Projection::Perspective);
    close.camera.eye = close.camera.center + 0.3 * (close.camera.eye - close.camera.center);
    Image reused;
    fast.render(close, reused);
    EXPECT_NE(reused.at(0, 0), glm::vec4(0.0f));
    fast.render(f, reused);
    EXPECT_EQ(
        std::memcmp(reused.pixels.data(), img.pixels.data(), img.pixels.size() * sizeof(glm::vec4)),
        0);
  }
}

TEST(FastRenderer, EmptyTransferFunctionRendersNothingAndMarchesNoLeaf) {
  const Volume v = generateVolume(ProceduralKind::Turbulence, {40, 40, 40}, VoxelType::UInt8);
  FrameParams f = frameFor(kScenes[0], v);
  f.tf.opacity = {{v.minValue(), 0.0}, {v.maxValue(), 0.0}};
  FastRenderer fast(v, 8);
  FastStats st;
  const Image img = fast.render(f, &st);
  for (const auto& p : img.pixels) EXPECT_EQ(p, glm::vec4(0));
  EXPECT_EQ(st.leavesMarched, 0u);
  EXPECT_EQ(st.samples, 0u);
  EXPECT_GT(st.rays, 0u);
}

TEST(FastRenderer, OpaqueTransferFunctionTerminatesEveryRayEarly) {
  const Volume v = generateVolume(ProceduralKind::Sphere, {64, 64, 64}, VoxelType::UInt8);
  FrameParams f = frameFor(kScenes[0], v);
  f.tf.opacity = {{0, 1.0}};
  FastRenderer fast(v, 8);
  FastStats st;
  fast.render(f, &st);
  // Every ray longer than a voxel or so reaches 1 - 1/512 within a few samples.
  EXPECT_GE(st.raysTerminated, st.rays * 9 / 10);
  EXPECT_LT(st.samples, 8 * st.rays);  // a few samples each, not a full traversal
  EXPECT_EQ(st.samplesSkipped, 0u);    // nothing is empty, so nothing is skipped as empty
}

TEST(FastRenderer, TablesAreRebuiltExactlyWhenTheTransferFunctionOrReferenceLengthChanges) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {30, 28, 26}, VoxelType::UInt8);
  FrameParams f;
  f.width = f.height = 32;
  f.tf = preset("viridis", v.minValue(), v.maxValue());
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  FastRenderer fast(v, 8);
  // Each frame's image must equal a fresh renderer's (whose tables and step table are new).
  auto expectFresh = [&](const FrameParams& g, bool rebuilt, const char* what) {
    FastStats st;
    const Image img = fast.render(g, &st);
    EXPECT_EQ(st.tablesRebuilt, rebuilt) << what;
    FastRenderer fresh(v, 8);
    expectClose(img, fresh.render(g), 0.0, what);
  };
  expectFresh(f, true, "first frame");
  expectFresh(f, false, "the same frame");
  FrameParams g = f;
  g.camera = fitCamera(v.boxMin(), v.boxMax(), 80, -10, 1.0);
  g.sampling.step = 0.3;  // a new step table from the same tables
  expectFresh(g, false, "another view and step");
  g.tf.opacity.back().opacity *= 0.5;
  expectFresh(g, true, "an edited transfer function");
  g.tf.referenceLength = 2.0;
  expectFresh(g, true, "another reference length");
  expectFresh(f, true, "back to the first");
}

TEST(FastRenderer, ImageIsBitIdenticalForOneTwoAndFourThreads) {
  const Volume v = generateVolume(ProceduralKind::MixingLayer, {40, 40, 40}, VoxelType::UInt16);
  FrameParams f = frameFor(kScenes[1], v);
  f.tf = preset("cool-warm", v.minValue(), v.maxValue());
  f.sampling.jitter = true;
  FastRenderer fast(v, 8);
  f.threads = 1;
  const Image one = fast.render(f);
  for (int t : {2, 4}) {
    f.threads = t;
    const Image other = fast.render(f);
    EXPECT_EQ(
        std::memcmp(one.pixels.data(), other.pixels.data(), one.pixels.size() * sizeof(glm::vec4)),
        0)
        << t;
  }
}

TEST(FastRenderer, StressRaysGiveTheReferenceAnswerAndNoNaN) {
  const Volume v = test::makeVolume(
      {16, 16, 16}, [](int i, int j, int k) { return std::sin(i * 0.5) + j * 0.1 + k * 0.05; });
  FrameParams f;
  f.width = f.height = 24;
  f.tf.opacity = {{-1, 0.05}, {2, 0.3}};
  f.tf.color = {{-1, {1, 0, 0}}, {2, {0, 0, 1}}};
  f.lighting.mode = LightingMode::Phong;
  FastRenderer fast(v, 4);
  const glm::dvec3 c(7.5);
  struct Cam {
    glm::dvec3 eye, center, up;
    Projection p;
  };
  const Cam cams[] = {
      {{7.5, 7.5, -30}, c, {0, 1, 0}, Projection::Orthographic},  // along +z, components exactly 0
      {{-30, 7.5, 7.5}, c, {0, 0, 1}, Projection::Orthographic},  // along +x
      {{7.5, 40, 7.5}, c, {0, 0, 1}, Projection::Perspective},    // along -y
      {{0, 0, -20}, {0, 0, 0}, {0, 1, 0}, Projection::Orthographic},        // grazing an edge
      {{7.5, 7.5, 7.5}, {20, 9, 8}, {0, 0, 1}, Projection::Perspective},    // eye inside
      {{0, 7.5, 7.5}, {10, 7.5, 7.5}, {0, 0, 1}, Projection::Perspective},  // eye on a face
      {{-1e6, 7.5, 7.5}, c, {0, 0, 1}, Projection::Perspective},            // far away
  };
  for (const Cam& cam : cams) {
    SCOPED_TRACE(testing::Message() << "eye " << cam.eye.x << "," << cam.eye.y << "," << cam.eye.z);
    f.camera.eye = cam.eye;
    f.camera.center = cam.center;
    f.camera.up = cam.up;
    f.camera.projection = cam.p;
    f.camera.height = 20;
    const bool far = cam.eye.x < -1e5;
    f.camera.fovY = far ? 0.01 : 40;
    // From far away the samples of this volume land on cell faces (x = 5, 10, ...), where the
    // trilinear gradient jumps: single and double precision then pick different cells for the
    // normal. Positions are what this case checks, so it is compared unlit.
    f.lighting.mode = far ? LightingMode::Off : LightingMode::Phong;
    const Image ref = renderReference(v, f);
    expectClose(fast.render(f), ref, 1.0 / 255, "camera");
    expectClose(fast.render(f, nullptr, {.kernel = KernelKind::Scalar}), ref, 1.0 / 255,
                "camera scalar");
  }
}

TEST(FastRenderer, ThinAndOffsetVolumesMatchTheReference) {
  struct Case {
    Dims dims;
    glm::dvec3 spacing, origin;
  };
  const Case cases[] = {
      {{1, 16, 16}, {1, 1, 1}, {0, 0, 0}},  // x size 1: the scalar kernel's case
      {{16, 1, 1}, {1, 1, 1}, {0, 0, 0}},           {{512, 2, 2}, {0.1, 1, 1}, {0, 0, 0}},
      {{12, 10, 8}, {1, 1, 100}, {0, 0, 0}},         // anisotropy 1:100
      {{12, 10, 8}, {1e-4, 1e-4, 1e-4}, {0, 0, 0}},  // tiny spacing
      {{12, 10, 8}, {1, 1, 1}, {1e5, -2e5, 3e5}},    // far from the origin
  };
  for (const Case& c : cases) {
    const Volume v = test::makeVolume(
        c.dims, [](int i, int j, int k) { return std::cos(0.3 * i) + 0.2 * j - 0.1 * k; },
        c.spacing, c.origin);
    FrameParams f;
    f.width = 20;
    f.height = 16;
    f.tf.opacity = {{-3, 0.1}, {3, 0.6}};
    f.tf.color = {{-3, {1, 0.5, 0}}, {3, {0, 0.5, 1}}};
    f.lighting.mode = LightingMode::Diffuse;
    f.camera = fitCamera(v.boxMin(), v.boxMax(), 37, 23, 20.0 / 16.0);
    FastRenderer fast(v, 4);
    SCOPED_TRACE(testing::Message() << c.dims[0] << "x" << c.dims[1] << "x" << c.dims[2]);
    expectClose(fast.render(f), renderReference(v, f), 1.0 / 255, "thin/offset");
  }
}

TEST(FastRenderer, DifferentialSamplingMatchesTheReferenceForEveryInstructionSet) {
  const Volume v = generateVolume(ProceduralKind::Potential, {40, 36, 32}, VoxelType::UInt8, 5);
  for (Projection proj : {Projection::Perspective, Projection::Orthographic}) {
    for (LightingMode lm : {LightingMode::Off, LightingMode::Phong}) {
      FrameParams f;
      f.width = 40;
      f.height = 32;
      f.tf = potentialTransferFunction(v.minValue(), v.maxValue());
      f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 15, 40.0 / 32.0, proj);
      f.lighting.mode = lm;
      // dt grows with distance from the eye: 0.004 t, between 0.25 and 1.5 voxels.
      f.sampling.rda = 0.004;
      f.sampling.dtMin = 0.25;
      f.sampling.dtMax = 1.5;
      const Image ref = renderReference(v, f);
      FastRenderer fast(v, 8);
      FastStats st;
      expectClose(fast.render(f, &st, {.kernel = KernelKind::Scalar}), ref, 1.0 / 255,
                  "differential scalar");
      for (std::int64_t target : simdTargets()) {
        forceSimdTarget(target);
        expectClose(fast.render(f), ref, 1.0 / 255, "differential " + simdTargetName());
      }
      forceSimdTarget(0);
      // Fewer samples than the uniform lattice at the smallest step.
      FrameParams uniform = f;
      uniform.sampling.rda = 0;
      uniform.sampling.step = 0.25;
      FastStats su;
      fast.render(uniform, &su);
      EXPECT_LT(st.samples, su.samples);
    }
  }
}

}  // namespace
}  // namespace voxplore
