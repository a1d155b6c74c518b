// The fast renderer against the reference renderer (same step, same options), for every SIMD
// instruction set compiled in and the scalar twin; BVH on and off; counters; threads.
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
#include "kernels/leaf_spans.h"
#include "kernels/march.h"
#include "kernels/ray_setup.h"
#include "procedural/procedural.h"
#include "render/quality.h"
#include "render/reference_renderer.h"
#include "test_util.h"

namespace voxplore {
namespace {

struct Scene {
  const char* name;
  ProceduralKind kind;
  Dims dims;
  VoxelType type;
  LightingMode lighting;
  Projection projection;
  bool inside;          // camera inside the volume
  bool preIntegration;  // both renderers pre-integrate
  double step;
};

const Scene kScenes[] = {
    {"ml_uint8_unlit_perspective",
     ProceduralKind::MarschnerLobb,
     {41, 41, 41},
     VoxelType::UInt8,
     LightingMode::Off,
     Projection::Perspective,
     false,
     false,
     0.5},
    {"potential_float_phong_perspective",
     ProceduralKind::Potential,
     {40, 36, 32},
     VoxelType::Float32,
     LightingMode::Phong,
     Projection::Perspective,
     false,
     false,
     0.5},
    {"turbulence_uint16_diffuse_orthographic",
     ProceduralKind::Turbulence,
     {33, 40, 29},
     VoxelType::UInt16,
     LightingMode::Diffuse,
     Projection::Orthographic,
     false,
     false,
     0.7},
    {"shells_float_phong_inside",
     ProceduralKind::Shells,
     {40, 40, 40},
     VoxelType::Float32,
     LightingMode::Phong,
     Projection::Perspective,
     true,
     false,
     0.5},
    {"sphere_uint16_unlit_orthographic",
     ProceduralKind::Sphere,
     {30, 30, 30},
     VoxelType::UInt16,
     LightingMode::Off,
     Projection::Orthographic,
     false,
     false,
     0.25},
    {"mixing_float_unlit_preintegrated",
     ProceduralKind::MixingLayer,
     {36, 36, 36},
     VoxelType::Float32,
     LightingMode::Off,
     Projection::Perspective,
     false,
     true,
     1.0},
    {"ml_uint8_phong_preintegrated",
     ProceduralKind::MarschnerLobb,
     {33, 33, 33},
     VoxelType::UInt8,
     LightingMode::Phong,
     Projection::Perspective,
     false,
     true,
     0.5},
};

FrameParams frameFor(const Scene& s, const Volume& v) {
  FrameParams f;
  f.width = 48;
  f.height = 40;
  f.tf = s.kind == ProceduralKind::Potential ? potentialTransferFunction(v.minValue(), v.maxValue())
                                             : preset("viridis", v.minValue(), v.maxValue());
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 35, 25, 48.0 / 40.0, s.projection);
  if (s.inside) {
    const glm::dvec3 c = 0.5 * (v.boxMin() + v.boxMax());
    f.camera.eye = c + glm::dvec3(3, -2, 1);
    f.camera.center = c + glm::dvec3(10, 5, 2);
    f.camera.fovY = 70;
  }
  f.lighting.mode = s.lighting;
  f.sampling.step = s.step;
  f.sampling.preIntegration = s.preIntegration;
  return f;
}

void expectClose(const Image& fast, const Image& ref, double tol, const std::string& what) {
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

/// Marches a packet's jobs with the scalar twin and with the SIMD kernel forced to each target:
/// the same samples and next sample per ray, colour and opacity within 2e-4.
void expectSimdMatchesScalar(const MarchParams& p, const MarchRays& rays, const MarchJob* jobs,
                             const std::string& what) {
  MarchRays expected = rays;
  std::uint64_t ns = 0;
  marchScalar(p, expected, jobs, kPacketRays, &ns);
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    MarchRays got = rays;
    std::uint64_t nv = 0;
    marchSimd()(p, got, jobs, kPacketRays, &nv);
    EXPECT_EQ(nv, ns) << simdTargetName() << " " << what;
    for (int r = 0; r < kPacketRays; ++r) {
      EXPECT_EQ(got.next[r], expected.next[r]) << simdTargetName() << " " << what << " ray " << r;
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(got.rgba[c][r], expected.rgba[c][r], 2e-4)
            << simdTargetName() << " " << what << " ray " << r;
    }
  }
  forceSimdTarget(0);
}

/// Rays 0..count-1 of two kernel runs: the same next sample and RGBA bits.
void expectSameRaysBitForBit(const MarchRays& a, const MarchRays& b, int count,
                             const std::string& what) {
  for (int r = 0; r < count; ++r) {
    EXPECT_EQ(a.next[r], b.next[r]) << what << " ray " << r;
    for (int c = 0; c < 4; ++c)
      EXPECT_EQ(std::bit_cast<std::uint32_t>(a.rgba[c][r]),
                std::bit_cast<std::uint32_t>(b.rgba[c][r]))
          << what << " ray " << r << " channel " << c;
  }
}

/// Marches `jobs` with the kernel option `option` on and off on every SIMD target: the same
/// samples, and the same rays bit for bit. Returns the fewest samples a target marched.
std::uint64_t expectOptionKeepsTheBits(MarchParams p, bool MarchTuning::*option,
                                       const MarchRays& rays, const MarchJob* jobs, int count,
                                       const std::string& what) {
  std::uint64_t fewest = ~std::uint64_t{0};
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    MarchRays on = rays, off = rays;
    std::uint64_t nOn = 0, nOff = 0;
    p.tuning.*option = true;
    marchSimd()(p, on, jobs, count, &nOn);
    p.tuning.*option = false;
    marchSimd()(p, off, jobs, count, &nOff);
    const std::string at = simdTargetName() + " " + what;
    EXPECT_EQ(nOn, nOff) << at;
    expectSameRaysBitForBit(on, off, count, at);
    fewest = std::min(fewest, nOn);
  }
  forceSimdTarget(0);
  return fewest;
}

TEST(MarchKernels, SimdMatchesScalarTwinOnRandomJobsForEveryTarget) {
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 11);
    TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
    const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
    const std::vector<MarchStep> step = stepTable(tables, 0.4);
    for (bool pre : {false, true}) {
      // Phong with whole exponents (by squaring: none, one bit, several bits, the default 16,
      // the largest) and a fractional one (exp and log).
      for (const auto& [lighting, shininess] : std::vector<std::pair<int, float>>{{0, 16.0f},
                                                                                  {1, 16.0f},
                                                                                  {2, 16.0f},
                                                                                  {2, 0.0f},
                                                                                  {2, 1.0f},
                                                                                  {2, 13.0f},
                                                                                  {2, 1024.0f},
                                                                                  {2, 2.5f}}) {
        MarchParams p;
        p.vol = marchVolumeOf(v);
        bindTables(p, tables, step, v);
        p.dt = 0.4f;
        p.termination = 1.0f - 1.0f / 512;
        p.preIntegration = pre;
        p.lighting = static_cast<LightingMode>(lighting);
        p.shininess = shininess;
        std::mt19937 rng(1234);
        std::uniform_real_distribution<float> u01(0, 1);
        MarchRays rays{};
        MarchJob jobs[kPacketRays];
        for (int r = 0; r < kPacketRays; ++r) {
          glm::vec3 d(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f);
          d = glm::normalize(d);
          for (int a = 0; a < 3; ++a) {
            rays.o[a][r] = u01(rng) * float(v.dims()[a] - 1);
            rays.dir[a][r] = d[a];
            rays.w[a][r] = d[a];
          }
          rays.len[r] = 12;
          rays.jitter[r] = u01(rng);
          jobs[r] = {r, 0, 1 + int(u01(rng) * 25)};
        }
        expectSimdMatchesScalar(p, rays, jobs,
                                std::string("type ") + voxelTypeName(type) + " pre " +
                                    std::to_string(pre) + " light " + std::to_string(lighting) +
                                    " shininess " + std::to_string(shininess));
      }
    }
  }
}

// A call's last jobs (at most half the lanes busy) are marched several samples of each side by
// side, composited in order: bit for bit what marching them a sample per lane gives, for any
// number of them (1 to 8 jobs: every lane layout), runs that end at the ray's end (the shortened
// last step), early termination inside a lane group's samples, every lighting mode and target.
TEST(MarchKernels, SplitDrainIsBitIdenticalToTheLaneByLaneDrainForEveryTarget) {
  for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 7);
    TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
    for (auto& pt : tf.opacity) pt.opacity = std::min(1.0, pt.opacity * 4);  // rays that terminate
    const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
    const std::vector<MarchStep> step = stepTable(tables, 0.3);
    for (const auto& [lighting, shininess] :
         std::vector<std::pair<int, float>>{{0, 16.0f}, {1, 16.0f}, {2, 16.0f}, {2, 2.5f}})
      for (float termination : {1.0f - 1.0f / 512, 0.3f, 2.0f})
        for (float threshold : {1e-6f, 0.05f})  // (0.05: many samples shaded unlit)
          for (int count : {1, 2, 3, 5, 8, 13, 64}) {
            MarchParams p;
            p.vol = marchVolumeOf(v);
            bindTables(p, tables, step, v);
            p.dt = 0.3f;
            p.termination = termination;
            p.lighting = static_cast<LightingMode>(lighting);
            p.shininess = shininess;
            p.headlight = lighting != 1;  // (a fixed light for diffuse)
            p.lightThreshold = threshold;
            std::mt19937 rng(77 + count);
            std::uniform_real_distribution<float> u01(0, 1);
            MarchRays rays{};
            MarchJob jobs[kPacketRays];
            for (int r = 0; r < kPacketRays; ++r) {
              const glm::vec3 d =
                  glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f));
              for (int a = 0; a < 3; ++a) {
                rays.o[a][r] = u01(rng) * float(v.dims()[a] - 1);
                rays.dir[a][r] = d[a];
                rays.w[a][r] = d[a];
              }
              rays.len[r] = 2 + 14 * u01(rng);
              rays.jitter[r] = u01(rng);
              rays.rgba[3][r] = r % 3 == 0 ? 0.5f * u01(rng) : 0.0f;  // some partly composited
              for (int c = 0; c < 3; ++c) rays.rgba[c][r] = rays.rgba[3][r] * u01(rng);
              // Every third job runs to the ray's end; the others stop short of it.
              const std::int32_t end = firstSampleAtOrAfter(rays.len[r], rays.jitter[r], p.dt);
              const std::int32_t k0 = std::int32_t(u01(rng) * 4);
              const std::int32_t k1 =
                  r % 3 == 1 ? end : std::min(end, k0 + 1 + std::int32_t(u01(rng) * 40));
              jobs[r] = {r, std::min(k0, k1 - 1), k1};
            }
            jobs[count / 2] = {count / 2, 3, 3};  // an empty job: its next sample is its k0
            expectOptionKeepsTheBits(
                p, &MarchTuning::splitDrain, rays, jobs, count,
                std::string(voxelTypeName(type)) + " light " + std::to_string(lighting) +
                    " termination " + std::to_string(termination) + " threshold " +
                    std::to_string(threshold) + " jobs " + std::to_string(count));
          }
  }
}

// At steps far below a cell the kernel keeps each vector's corners and fetches again only when
// some lane has left its cell (MarchTuning::reuseCorners): bit for bit what fetching every
// sample gives, for bundles of nearly parallel rays (lanes that share cells and leave them at
// different samples, refilled lanes, rays that start outside the volume and are clamped), with
// and without lighting and pre-integration, on every voxel type and target.
TEST(MarchKernels, ReusedCornersGiveTheBitsOfFetchingEverySampleForEveryTarget) {
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 5);
    const TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
    const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
    for (float dt : {1.0f / 32, 0.3f}) {
      const std::vector<MarchStep> step = stepTable(tables, dt);
      for (int lighting : {0, 2})
        for (bool pre : {false, true}) {
          MarchParams p;
          p.vol = marchVolumeOf(v);
          bindTables(p, tables, step, v);
          p.dt = dt;
          p.termination = 1.0f - 1.0f / 512;
          p.lighting = static_cast<LightingMode>(lighting);
          p.preIntegration = pre;
          std::mt19937 rng(11 + lighting);
          std::uniform_real_distribution<float> u01(0, 1);
          MarchRays rays{};
          MarchJob jobs[kPacketRays];
          const glm::vec3 axis = glm::normalize(glm::vec3(0.8f, 0.5f, 0.3f));
          for (int r = 0; r < kPacketRays; ++r) {
            // An 8x8 bundle a fifth of a cell apart, from outside the volume's low corner.
            const glm::vec3 d =
                glm::normalize(axis + 0.01f * glm::vec3(u01(rng), u01(rng), u01(rng)));
            const glm::vec3 o =
                glm::vec3(-1.0f, 2.0f + 0.2f * float(r % 8), 3.0f + 0.2f * float(r / 8));
            for (int a = 0; a < 3; ++a) {
              rays.o[a][r] = o[a];
              rays.dir[a][r] = d[a];
              rays.w[a][r] = d[a];
            }
            rays.len[r] = 14 + 4 * u01(rng);
            rays.jitter[r] = u01(rng);
            const std::int32_t end = firstSampleAtOrAfter(rays.len[r], rays.jitter[r], p.dt);
            jobs[r] = {r, std::int32_t(u01(rng) * 8), r % 4 == 0 ? end / 2 : end};
          }
          const std::string what = std::string(voxelTypeName(type)) + " dt " + std::to_string(dt) +
                                   " light " + std::to_string(lighting) + " pre " +
                                   std::to_string(pre);
          EXPECT_GT(expectOptionKeepsTheBits(p, &MarchTuning::reuseCorners, rays, jobs, kPacketRays,
                                             what),
                    std::uint64_t(kPacketRays) * 8)
              << what;
        }
    }
  }
}

// With tables over at least the data's range, integer voxels' table entries need no clamps
// (MarchTuning::entriesCover): bindTables says so only then, and the kernel without the clamps
// gives the bits it gives with them, on volumes holding their type's extreme values, for rays
// that start outside the volume or on its faces (clamped positions) and for rays inside it.
TEST(MarchKernels, UnclampedTableEntriesGiveTheClampedBitsForEveryTarget) {
  struct Case {
    VoxelType type;
    double lo, hi;
  };
  for (const Case& c : {Case{VoxelType::UInt8, 0, 255}, Case{VoxelType::Int16, -32768, 32767},
                        Case{VoxelType::UInt16, 0, 65535}, Case{VoxelType::Float32, -3, 5}}) {
    Volume v(Dims{9, 8, 7}, c.type);
    for (std::int64_t k = 0; k < 7; ++k)
      for (std::int64_t j = 0; j < 8; ++j)
        for (std::int64_t i = 0; i < 9; ++i) {
          const double x = (i + j + k) % 3 == 0 ? c.lo
                           : (i * j + k) % 2    ? c.hi
                                                : 0.5 * (c.lo + c.hi);
          dispatchVoxelType(c.type, [&](auto* tag) {
            using T = std::remove_pointer_t<decltype(tag)>;
            v.as<T>()[i + 9 * (j + 8 * k)] = static_cast<T>(x);
          });
        }
    v.finalize();
    const std::string name = voxelTypeName(c.type);
    const TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
    const double span = v.maxValue() - v.minValue();
    const TfTables narrow =
        buildTfTables(tf, 1.0, v.minValue() + 0.25 * span, v.maxValue() - 0.25 * span);
    MarchParams q;
    bindTables(q, narrow, stepTable(narrow, 0.35), v);
    EXPECT_FALSE(q.tuning.entriesCover) << name << ": tables narrower than the data";
    const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
    const std::vector<MarchStep> step = stepTable(tables, 0.35);
    for (int lighting : {0, 2}) {
      MarchParams p;
      p.vol = marchVolumeOf(v);
      bindTables(p, tables, step, v);
      EXPECT_EQ(p.tuning.entriesCover, c.type != VoxelType::Float32) << name;
      p.dt = 0.35f;
      p.termination = 2.0f;  // (every sample of every job)
      p.lighting = static_cast<LightingMode>(lighting);
      std::mt19937 rng(31 + lighting);
      std::uniform_real_distribution<float> u01(0, 1);
      MarchRays rays{};
      MarchJob jobs[kPacketRays];
      for (int r = 0; r < kPacketRays; ++r) {
        const glm::vec3 d =
            glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f));
        for (int a = 0; a < 3; ++a) {
          const float n = float(v.dims()[a] - 1);
          // A third of the rays start on a face, a third outside, a third inside.
          rays.o[a][r] = r % 3 == 0   ? (a == r % 9 / 3 ? 0.0f : u01(rng) * n)
                         : r % 3 == 1 ? -2.0f + (n + 4.0f) * u01(rng)
                                      : u01(rng) * n;
          rays.dir[a][r] = d[a];
          rays.w[a][r] = d[a];
        }
        rays.len[r] = 1 + 15 * u01(rng);
        rays.jitter[r] = u01(rng);
        jobs[r] = {r, 0, firstSampleAtOrAfter(rays.len[r], rays.jitter[r], p.dt)};
      }
      for (std::int64_t target : simdTargets()) {
        forceSimdTarget(target);
        MarchRays open = rays, clamped = rays;
        std::uint64_t no = 0, nc = 0;
        marchSimd()(p, open, jobs, kPacketRays, &no);
        MarchParams withClamps = p;
        withClamps.tuning.entriesCover = false;
        marchSimd()(withClamps, clamped, jobs, kPacketRays, &nc);
        const std::string what =
            simdTargetName() + " " + name + " light " + std::to_string(lighting);
        EXPECT_EQ(no, nc) << what;
        expectSameRaysBitForBit(open, clamped, kPacketRays, what);
      }
      forceSimdTarget(0);
    }
  }
}

// The SIMD kernel skips its position clamps only for vectors whose every lane stays strictly
// inside [0, n - 1) until the next refill. Rays along each axis, both ways, with and without
// pre-integration, against the scalar twin: samples exactly on the near and far faces (q = 0,
// q = n - 1: at the far face the last cell with f = 1, its gradient included), the fetch a
// pass ahead exactly on the far face (len = n - 1), and rays wholly inside (the clamp-free
// path).
TEST(MarchKernels, SamplesOnTheVolumesFacesMatchTheScalarTwinForEveryTarget) {
  const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, VoxelType::UInt8, 5);
  TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
  const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
  const std::vector<MarchStep> step = stepTable(tables, 0.5);
  enum class Case { FacesThenBeyond, AheadOnTheFace, Inside };
  for (bool pre : {false, true})
    for (Case c : {Case::FacesThenBeyond, Case::AheadOnTheFace, Case::Inside}) {
      MarchParams p;
      p.vol = marchVolumeOf(v);
      bindTables(p, tables, step, v);
      p.dt = 0.5f;
      p.termination = 2.0f;  // no early termination: every sample up to the face counts
      p.lighting = LightingMode::Phong;
      p.preIntegration = pre;
      for (int axis = 0; axis < 3; ++axis)
        for (int dir : {1, -1}) {
          const float n1 = float(v.dims()[axis] - 1);
          MarchRays rays{};
          MarchJob jobs[kPacketRays];
          for (int r = 0; r < kPacketRays; ++r) {
            for (int a = 0; a < 3; ++a) {
              // Other axes spread over the cells and their faces at integers (strictly inside
              // for the Inside case).
              const float m = float(v.dims()[a] - 1), frac = float((r * (a + 3)) % 17) / 16.0f;
              const float across = c == Case::Inside ? 0.25f + (m - 0.5f) * frac : m * frac;
              const float start = c == Case::Inside ? 0.5f * n1 : (dir > 0 ? 0.0f : n1);
              rays.o[a][r] = a == axis ? start : across;
              rays.dir[a][r] = a == axis ? float(dir) : 0.0f;
              rays.w[a][r] = rays.dir[a][r];
            }
            // Samples at tau = k / 2: sample 2 (n - 1) lies on the far face, inside [0, len)
            // when len = n - 1 + 1/4; with len = n - 1 it is the fetch a pass ahead of the last.
            rays.jitter[r] = 0.0f;
            if (c == Case::Inside) {
              rays.len[r] = 2.0f;
              jobs[r] = {r, r % 3, 4};
            } else if (c == Case::FacesThenBeyond) {
              rays.len[r] = n1 + 0.25f;
              jobs[r] = {r, r % 3, int(2 * n1) + 1};
            } else {
              rays.len[r] = n1;
              jobs[r] = {r, r % 3, int(2 * n1)};
            }
          }
          expectSimdMatchesScalar(p, rays, jobs,
                                  "case " + std::to_string(int(c)) + " pre " + std::to_string(pre) +
                                      " axis " + std::to_string(axis) + " dir " +
                                      std::to_string(dir));
        }
    }
}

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

bool hits(const LeafSpans& s, int r) {
  return (s.hitBits >> r) & 1;
}

// Traversal's box test and lattice indices, SIMD against the scalar twin, bit for bit: rays in
// every direction (axis-parallel with +0 and -0 components among them), boxes with outer faces
// at +-inf, rays starting on planes; ks / ke must be the first samples at or after tn / tf.
TEST(MarchKernels, LeafSpansMatchTheScalarTwinBitForBitForEveryTarget) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<float> u01(0, 1);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::int64_t cutSamples = 0, keptSamples = 0, raysDropped = 0;
  for (int trial = 0; trial < 300; ++trial) {
    MarchRays rays{};
    alignas(64) float inv[3][kPacketRays] = {};
    const int count = 1 + int(u01(rng) * (kPacketRays - 1));
    for (int r = 0; r < count; ++r) {
      glm::vec3 d = glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f));
      const int flat = int(u01(rng) * 6);  // some rays parallel to an axis, signed zeros too
      if (flat < 3) d[flat] = (r % 2) ? -0.0f : 0.0f;
      for (int a = 0; a < 3; ++a) {
        rays.o[a][r] = std::floor(u01(rng) * 40.0f) * (u01(rng) < 0.3f ? 1.0f : u01(rng));
        rays.dir[a][r] = d[a] * (0.5f + u01(rng));
        inv[a][r] = 1.0f / rays.dir[a][r];
      }
      rays.len[r] = 1 + u01(rng) * 60;
      rays.jitter[r] = u01(rng) < 0.2f ? 0.0f : u01(rng);
    }
    float lo[3], hi[3];
    // Two trials in three trim to a random occupancy of blocks of 2 cells over the whole box.
    LeafOccupancy occupancy{};
    const LeafOccupancy* occ = trial % 3 == 0 ? nullptr : &occupancy;
    occupancy.size = 2.0f;
    for (int a = 0; a < 3; ++a) {
      const float b = std::floor(u01(rng) * 5) * 8;
      lo[a] = u01(rng) < 0.2f ? -kInf : b;
      hi[a] = u01(rng) < 0.2f ? kInf : b + 8;
      if (occ) {
        occupancy.origin[a] = b;
        occupancy.blocks[a] = 1 + int(u01(rng) * 4);
        lo[a] = b;
        hi[a] = b + float(occupancy.blocks[a]) * occupancy.size;
      }
    }
    for (int z = 0; z < occupancy.blocks[2]; ++z)
      for (int y = 0; y < occupancy.blocks[1]; ++y)
        for (int x = 0; x < occupancy.blocks[0]; ++x)
          if (u01(rng) < 0.35f) occupancy.mask |= std::uint64_t{1} << (x + 4 * y + 16 * z);
    const float dt = 0.05f + u01(rng) * 2;
    LeafSpans expected;
    // Every ray, then a random subset (rays left out need no answer; whole vectors are skipped).
    const std::uint64_t all = ~std::uint64_t{0};
    std::uint64_t some = 0;
    for (int r = 0; r < kPacketRays; ++r)
      if (u01(rng) < (trial % 2 ? 0.7f : 0.1f)) some |= std::uint64_t{1} << r;
    leafSpansScalar(rays, inv, count, all, lo, hi, occ, dt, true, &expected);
    for (int r = count; r < kPacketRays; ++r) ASSERT_FALSE(hits(expected, r)) << "ray " << r;
    LeafSpans subset;
    leafSpansScalar(rays, inv, count, some, lo, hi, occ, dt, true, &subset);
    if (occ) {
      // Trimmed spans lie inside the box's, and no sample cut off lies inside an occupied
      // block by more than rounding (1e-3 of a cell).
      LeafSpans box;
      leafSpansScalar(rays, inv, count, all, lo, hi, nullptr, dt, true, &box);
      for (int r = 0; r < count; ++r) {
        if (!hits(box, r)) {
          ASSERT_FALSE(hits(expected, r));
          continue;
        }
        const bool kept = hits(expected, r);
        if (kept) {
          ASSERT_GE(expected.tn[r], box.tn[r]);
          ASSERT_LE(expected.tf[r], box.tf[r]);
        } else {
          ++raysDropped;
        }
        for (std::int32_t k = box.ks[r]; k < box.ke[r]; ++k) {
          if (kept && k >= expected.ks[r] && k < expected.ke[r]) {
            ++keptSamples;
            continue;
          }
          ++cutSamples;
          const double tau = sampleTau(k, rays.jitter[r], dt);
          double q[3];
          for (int a = 0; a < 3; ++a) q[a] = double(rays.o[a][r]) + tau * double(rays.dir[a][r]);
          for (std::uint64_t m = occupancy.mask; m; m &= m - 1) {
            const int bit = std::countr_zero(m);
            const int c[3] = {bit & 3, (bit >> 2) & 3, bit >> 4};
            bool inside = true;
            for (int a = 0; a < 3; ++a) {
              const double b0 = occupancy.origin[a] + c[a] * occupancy.size;
              inside = inside && q[a] > b0 + 1e-3 && q[a] < b0 + occupancy.size - 1e-3;
            }
            ASSERT_FALSE(inside) << "trial " << trial << " ray " << r << " sample " << k
                                 << " cut inside block " << c[0] << "," << c[1] << "," << c[2];
          }
        }
      }
    }
    ASSERT_EQ(subset.hitBits, expected.hitBits & some);
    for (int r = 0; r < count; ++r) {
      if (!hits(expected, r)) continue;
      for (const auto& [tau, k] :
           {std::pair{expected.tn[r], expected.ks[r]}, std::pair{expected.tf[r], expected.ke[r]}}) {
        EXPECT_GE(sampleTau(k, rays.jitter[r], dt), tau);
        if (k > 0) {
          EXPECT_LT(sampleTau(k - 1, rays.jitter[r], dt), tau);
        }
      }
    }
    // The box of the wanted hits' segments (a prefetch hint: to within rounding).
    auto expectBox = [&](const LeafSpans& s, std::uint64_t want, const std::string& what) {
      for (int a = 0; a < 3; ++a) {
        double bLo = kInf, bHi = -kInf;
        for (int r = 0; r < count; ++r)
          if (((want >> r) & 1) && hits(expected, r))
            for (const float t : {expected.tn[r], expected.tf[r]}) {
              const double q = double(rays.o[a][r]) + double(t) * double(rays.dir[a][r]);
              bLo = std::min(bLo, q);
              bHi = std::max(bHi, q);
            }
        if (bLo > bHi) {
          EXPECT_GT(s.boxLo[a], s.boxHi[a]) << what << " axis " << a;
          continue;
        }
        const double tol = 1e-5 * (1.0 + std::abs(bLo) + std::abs(bHi));
        EXPECT_NEAR(s.boxLo[a], bLo, tol) << what << " axis " << a;
        EXPECT_NEAR(s.boxHi[a], bHi, tol) << what << " axis " << a;
      }
    };
    expectBox(expected, all, "scalar");
    expectBox(subset, some, "scalar, some rays");
    for (std::int64_t target : simdTargets()) {
      forceSimdTarget(target);
      for (bool samples : {true, false}) {
        LeafSpans got, gotSome;
        leafSpansSimd()(rays, inv, count, all, lo, hi, occ, dt, samples, &got);
        leafSpansSimd()(rays, inv, count, some, lo, hi, occ, dt, samples, &gotSome);
        if (samples) {
          expectBox(got, all, simdTargetName());
          expectBox(gotSome, some, simdTargetName() + ", some rays");
        }
        ASSERT_EQ(got.hitBits, expected.hitBits) << simdTargetName() << " count " << count;
        ASSERT_EQ(gotSome.hitBits, expected.hitBits & some)
            << simdTargetName() << " count " << count;
        for (int r = 0; r < count; ++r) {
          if ((some >> r) & 1) {
            ASSERT_EQ(hits(gotSome, r), hits(expected, r)) << simdTargetName() << " ray " << r;
            if (hits(expected, r) && samples) {
              EXPECT_EQ(gotSome.ks[r], expected.ks[r]) << simdTargetName() << " ray " << r;
              EXPECT_EQ(gotSome.ke[r], expected.ke[r]) << simdTargetName() << " ray " << r;
            }
          }
          ASSERT_EQ(hits(got, r), hits(expected, r)) << simdTargetName() << " ray " << r;
          if (!hits(expected, r)) continue;
          EXPECT_EQ(std::memcmp(&got.tn[r], &expected.tn[r], 4), 0) << simdTargetName();
          EXPECT_EQ(std::memcmp(&got.tf[r], &expected.tf[r], 4), 0) << simdTargetName();
          if (samples) {
            EXPECT_EQ(got.ks[r], expected.ks[r]) << simdTargetName() << " ray " << r;
            EXPECT_EQ(got.ke[r], expected.ke[r]) << simdTargetName() << " ray " << r;
          }
        }
      }
    }
    forceSimdTarget(0);
  }
  EXPECT_GT(cutSamples, keptSamples / 10) << "the occupancy trimmed too little to be tested";
  EXPECT_GT(raysDropped, 0) << "no ray crossed only empty blocks";
  // Entry times on a lattice sample and one ulp either side, where the estimate of the first
  // sample is off by one and must be corrected.
  for (int trial = 0; trial < 100; ++trial) {
    MarchRays rays{};
    alignas(64) float inv[3][kPacketRays] = {};
    const float dt = 0.01f + u01(rng) * 3;
    for (int r = 0; r < kPacketRays; ++r) {
      rays.jitter[r] = r % 4 == 0 ? 0.0f : u01(rng);
      float tau = sampleTau(int(u01(rng) * 100000), rays.jitter[r], dt);
      if (r % 3 == 1) tau = std::nextafter(tau, 0.0f);
      if (r % 3 == 2) tau = std::nextafter(tau, kInf);
      rays.o[0][r] = -tau;  // (0 - o) * 1 = tau exactly
      rays.dir[0][r] = 1;
      inv[0][r] = 1;
      inv[1][r] = inv[2][r] = kInf;
      rays.len[r] = std::nextafter(tau * 2 + 1, kInf);
    }
    const float lo[3] = {0, -kInf, -kInf}, hi[3] = {kInf, kInf, kInf};
    LeafSpans expected;
    leafSpansScalar(rays, inv, kPacketRays, ~std::uint64_t{0}, lo, hi, nullptr, dt, true,
                    &expected);
    for (int r = 0; r < kPacketRays; ++r) {
      ASSERT_TRUE(hits(expected, r));
      ASSERT_EQ(expected.tn[r], -rays.o[0][r]);
      const std::int32_t k = expected.ks[r];
      EXPECT_GE(sampleTau(k, rays.jitter[r], dt), expected.tn[r]);
      if (k > 0) {
        EXPECT_LT(sampleTau(k - 1, rays.jitter[r], dt), expected.tn[r]);
      }
    }
    for (std::int64_t target : simdTargets()) {
      forceSimdTarget(target);
      LeafSpans got;
      leafSpansSimd()(rays, inv, kPacketRays, ~std::uint64_t{0}, lo, hi, nullptr, dt, true, &got);
      ASSERT_EQ(got.hitBits, ~std::uint64_t{0}) << simdTargetName();  // every ray of a full packet
      for (int r = 0; r < kPacketRays; ++r) {
        EXPECT_EQ(got.ks[r], expected.ks[r])
            << simdTargetName() << " tau " << expected.tn[r] << " dt " << dt;
        EXPECT_EQ(got.ke[r], expected.ke[r]) << simdTargetName();
      }
    }
    forceSimdTarget(0);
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

TEST(ConstantSubVolumes, PlateausAreIntegratedInClosedFormWithinTheirBound) {
  const Volume v = generateVolume(ProceduralKind::Shells, {48, 48, 48}, VoxelType::Float32);
  FrameParams f;
  f.width = f.height = 40;
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 25, 30, 1.0);
  f.lighting.mode = LightingMode::Off;
  FastRenderer fast(v, 4);
  // A plateau TF (constant almost everywhere) and one that mixes plateaus with ramps.
  const std::vector<std::vector<OpacityPoint>> opacities = {
      {{0.0, 0.2}, {1.0, 0.2}},
      {{0.0, 0.05}, {0.5, 0.05}, {0.8, 0.5}, {1.0, 0.5}},
  };
  for (const auto& op : opacities) {
    f.tf.opacity = op;
    f.tf.color = {{0.0, {0.8, 0.5, 0.2}}, {0.5, {0.8, 0.5, 0.2}}, {1.0, {0.2, 0.5, 0.9}}};
    const Image ref = renderReference(v, f);
    FastStats st;
    const Image img = fast.render(f, &st);
    EXPECT_GT(st.segmentsConstant, 0u);
    expectClose(img, ref, 1.0 / 255, "constant sub-volumes");
    // Off, the same frame marches everything and agrees as well.
    FrameParams g = f;
    g.sampling.deltaP = 0;
    FastStats off;
    expectClose(fast.render(g, &off), ref, 1.0 / 255, "deltaP 0");
    EXPECT_EQ(off.segmentsConstant, 0u);
    EXPECT_GT(off.samples, st.samples);
  }
  // Lighting needs per-sample gradients: no closed form then.
  f.lighting.mode = LightingMode::Phong;
  FastStats lit;
  fast.render(f, &lit);
  EXPECT_EQ(lit.segmentsConstant, 0u);
}

TEST(Classification, ConstantNodesStayWithinDeltaPOfBruteForceSampling) {
  const unsigned seed = 77;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    TransferFunction tf;
    double v = 0;
    for (int i = 0; i < 5; ++i) {
      v += u01(rng) * 60;
      const double a = u01(rng) < 0.5 ? 0.3 : u01(rng);
      tf.opacity.push_back({v, a});
      tf.opacity.push_back({v + u01(rng) * 30, a});  // plateaus
      tf.color.push_back({v, {u01(rng), u01(rng), u01(rng)}});
    }
    const TfTables t = buildTfTables(tf, 1.0, 0, 400);
    const float deltaP = 1.0f / 512, length = 4.0f;
    for (int q = 0; q < 100; ++q) {
      double a = u01(rng) * 400, b = a + u01(rng) * 20;
      float sigma, rgb[3];
      if (!t.constant(float(a), float(b), length, deltaP, &sigma, rgb)) continue;
      ++checked;
      // Any sampling of values in [a, b] over a segment of that length stays within deltaP.
      for (int s = 0; s < 20; ++s) {
        double tau = 0;
        for (int k = 0; k < 16; ++k)
          tau += extinction(tf.opacityAt(a + (b - a) * u01(rng)), 1.0) * (length / 16);
        const double sampled = -std::expm1(-tau), closed = -std::expm1(-double(sigma) * length);
        ASSERT_LE(std::abs(sampled - closed), deltaP * 1.01)
            << "seed " << seed << " trial " << trial;
        const glm::dvec3 c = tf.colorAt(a + (b - a) * u01(rng));
        for (int ch = 0; ch < 3; ++ch)
          ASSERT_LE(std::abs(c[ch] - rgb[ch]), deltaP * 1.01) << "seed " << seed;
      }
    }
  }
  EXPECT_GT(checked, 20) << "too few constant nodes to test";
}

TEST(Classification, CellsOutsideLeafBoxesAndBlocksNeverContributeUnderRandomTransferFunctions) {
  const unsigned seed = 20261214;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  const Volume volumes[] = {
      generateVolume(ProceduralKind::Turbulence, {37, 29, 22}, VoxelType::UInt16, 5),
      generateVolume(ProceduralKind::Shells, {33, 1, 26}, VoxelType::Float32, 3),
      // A radial field: a band of values is a shell, whole subtrees outside it are empty.
      generateVolume(ProceduralKind::Sphere, {41, 36, 30}, VoxelType::UInt8, 1)};
  std::int64_t cut = 0, kept = 0, denseNodes = 0, sparseNodes = 0, unreachedNodes = 0,
               fullNodes = 0, cutByBlocks = 0, shrunkNodes = 0;
  for (const Volume& v : volumes) {
    const double lo = v.minValue(), span = v.maxValue() - v.minValue();
    for (int L : {4, 8, 16}) {
      const Bvh bvh(v, L);
      for (int trial = 0; trial < 25; ++trial) {
        // Opacity 0 outside one or two random bands, some with steps (two points at a value);
        // every fifth a band open to the top, over which whole subtrees are full.
        TransferFunction tf;
        double x = lo + u01(rng) * 0.5 * span;
        if (trial % 5 == 4) {
          tf.opacity.push_back({x, 0.0});
          tf.opacity.push_back({x + 0.05 * span, 0.2 + 0.8 * u01(rng)});
          tf.opacity.push_back({lo + 2 * span, 0.5});
        }
        for (int band = 0; band < (trial % 5 == 4 ? 0 : 1 + trial % 2); ++band) {
          const double width = u01(rng) * 0.3 * span;
          tf.opacity.push_back({x, 0.0});
          tf.opacity.push_back({x + (trial % 3 == 0 ? 0.0 : 0.1 * width), 0.2 + 0.8 * u01(rng)});
          tf.opacity.push_back({x + width, 0.0});
          x += width + u01(rng) * 0.3 * span;
        }
        const TfTables t = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
        // Kept across trials, as the renderer keeps them across edits: what the classification
        // leaves unwritten (below empty nodes) holds the previous transfer function's values.
        static std::vector<CellBox> boxes;
        static std::vector<std::uint64_t> occupancy;
        static std::vector<std::uint8_t> classes;
        static std::vector<NodeBox> nodeBoxes;
        classifyNodes(bvh, t, boxes, occupancy, classes, nodeBoxes);
        ASSERT_EQ(nodeBoxes.size(), bvh.nodes().size());
        ASSERT_EQ(boxes.size(), bvh.leafCount());
        ASSERT_EQ(occupancy.size(), bvh.leafCount());
        ASSERT_EQ(classes.size(), bvh.nodes().size());
        // Cells inside the boxes of the leaves under a node (nodes classified empty have none).
        std::function<double(std::size_t)> boxedCells = [&](std::size_t ni) -> double {
          const BvhNode& n = bvh.nodes()[ni];
          if (classes[ni] & TfTables::kNodeEmpty) return 0.0;
          if (n.child() != 0) return boxedCells(n.child()) + boxedCells(n.child() + 1);
          const CellBox& box = boxes[bvh.brickIndex(n)];
          EXPECT_FALSE(box.empty()) << "a leaf with an empty box is classified empty";
          // The box's cells, or with occupancy bits those of its marked blocks.
          const std::uint64_t bits = occupancy[bvh.brickIndex(n)];
          double c = 0;
          for (int k = 0; k < std::max(1, box.hi[2] - box.lo[2]); ++k)
            for (int j = 0; j < std::max(1, box.hi[1] - box.lo[1]); ++j)
              for (int i = 0; i < std::max(1, box.hi[0] - box.lo[0]); ++i) {
                if (bits != TfTables::kAllBlocks) {
                  const int B = bvh.blockSize();
                  const int bit =
                      (box.lo[0] + i) / B + 4 * ((box.lo[1] + j) / B) + 16 * ((box.lo[2] + k) / B);
                  if (!((bits >> bit) & 1)) continue;
                }
                c += 1;
              }
          EXPECT_EQ(c, markedCells(bvh, n, box, bits));
          return c;
        };
        // The nodes the traversal can reach: those with no ancestor classified empty. The
        // leaves below an empty node are checked cell by cell like leaves classified empty.
        std::vector<char> reachable(bvh.nodes().size(), 0);
        std::function<void(std::size_t)> reach = [&](std::size_t ni) {
          reachable[ni] = 1;
          const BvhNode& n = bvh.nodes()[ni];
          if (!(classes[ni] & TfTables::kNodeEmpty) && n.child() != 0) {
            reach(n.child());
            reach(n.child() + 1);
          }
        };
        reach(0);
        for (std::size_t ni = 0; ni < bvh.nodes().size(); ++ni) {
          const BvhNode& n = bvh.nodes()[ni];
          if (!reachable[ni]) ++unreachedNodes;
          if (!reachable[ni] && n.child() != 0) continue;
          // A leaf out of reach has every cell cut, as one classified empty.
          const bool empty = !reachable[ni] || (classes[ni] & TfTables::kNodeEmpty);
          if (n.child() != 0) {
            // An inner node is empty by its range or because both children are; a node empty
            // by its range is always classified empty.
            if (empty && !t.empty(n.vmin, n.vmax)) {
              ASSERT_TRUE(classes[n.child()] & TfTables::kNodeEmpty);
              ASSERT_TRUE(classes[n.child() + 1] & TfTables::kNodeEmpty);
            }
            if (t.empty(n.vmin, n.vmax)) {
              ASSERT_TRUE(empty) << "node " << ni;
            }
            ASSERT_EQ((classes[ni] & TfTables::kNodeFull) != 0, t.full(n.vmin, n.vmax))
                << "node " << ni;
            fullNodes += t.full(n.vmin, n.vmax);
            // A node's box (over which a dense one is marched) is the box of its leaves'
            // boxes, in the volume's cells.
            if (!empty) {
              NodeBox u = {{1e30f, 1e30f, 1e30f}, {-1e30f, -1e30f, -1e30f}};
              std::function<void(std::size_t)> unite = [&](std::size_t ci) {
                const BvhNode& c = bvh.nodes()[ci];
                if (classes[ci] & TfTables::kNodeEmpty) return;
                if (c.child() != 0) {
                  unite(c.child());
                  unite(c.child() + 1);
                  return;
                }
                const CellBox& box = boxes[bvh.brickIndex(c)];
                for (int a = 0; a < 3; ++a) {
                  u.lo[a] = std::min(u.lo[a], bvh.plane(a, c.lo[a]) + float(box.lo[a]));
                  u.hi[a] = std::max(u.hi[a], bvh.plane(a, c.lo[a]) + float(box.hi[a]));
                }
              };
              unite(ni);
              bool smaller = false;
              for (int a = 0; a < 3; ++a) {
                ASSERT_EQ(nodeBoxes[ni].lo[a], u.lo[a]) << "node " << ni << " axis " << a;
                ASSERT_EQ(nodeBoxes[ni].hi[a], u.hi[a]) << "node " << ni << " axis " << a;
                smaller =
                    smaller || u.lo[a] > bvh.plane(a, n.lo[a]) || u.hi[a] < bvh.plane(a, n.hi[a]);
              }
              shrunkNodes += smaller;
            }
            // Dense (marched whole) exactly when its leaves' boxes hold kDenseFraction of its
            // cells: marching it whole then adds at most a tenth of samples of opacity 0.
            if (!empty) {
              double cells = 1;
              for (int a = 0; a < 3; ++a)
                cells *= std::max(1.0f, bvh.plane(a, n.hi[a]) - bvh.plane(a, n.lo[a]));
              const bool dense = boxedCells(ni) >= TfTables::kDenseFraction * cells;
              ASSERT_EQ((classes[ni] & TfTables::kNodeDense) != 0, dense) << "node " << ni;
              (dense ? denseNodes : sparseNodes) += 1;
            } else {
              ASSERT_FALSE(classes[ni] & TfTables::kNodeDense);
            }
            continue;
          }
          // A leaf classified empty has every cell cut, whatever its box.
          const CellBox box = empty ? CellBox{{255, 0, 0}, {0, 0, 0}} : boxes[bvh.brickIndex(n)];
          std::int64_t c0[3], cells[3];
          for (int a = 0; a < 3; ++a) {
            c0[a] = std::int64_t(bvh.plane(a, n.lo[a]));
            cells[a] = std::max<std::int64_t>(std::int64_t(bvh.plane(a, n.hi[a])) - c0[a], 1);
            if (!box.empty()) {
              ASSERT_LT(box.lo[a], box.hi[a]);
              ASSERT_LE(box.hi[a], cells[a]);
            }
          }
          for (std::int64_t k = 0; k < cells[2]; ++k)
            for (std::int64_t j = 0; j < cells[1]; ++j)
              for (std::int64_t i = 0; i < cells[0]; ++i) {
                const std::int64_t c[3] = {i, j, k};
                bool inside = !box.empty();
                for (int a = 0; a < 3; ++a)
                  inside = inside && c[a] >= box.lo[a] && c[a] < box.hi[a];
                // Inside the box, a cell in a block without its occupancy bit is cut too.
                const std::uint64_t bits = empty ? 0 : occupancy[bvh.brickIndex(n)];
                if (inside && bits != TfTables::kAllBlocks) {
                  const int B = bvh.blockSize();
                  ASSERT_GT(B, 0) << "occupancy bits for a leaf without blocks";
                  inside = (bits >> (i / B + 4 * (j / B) + 16 * (k / B))) & 1;
                  cutByBlocks += !inside;
                }
                if (inside) {
                  ++kept;
                  continue;
                }
                ++cut;
                // Every value of the cut cell's interpolant has opacity 0.
                double vmin = 1e300, vmax = -1e300;
                for (int corner = 0; corner < 8; ++corner) {
                  std::int64_t p[3];
                  for (int a = 0; a < 3; ++a)
                    p[a] = std::min(c0[a] + c[a] + ((corner >> a) & 1), v.dims()[a] - 1);
                  vmin = std::min(vmin, v.at(p[0], p[1], p[2]));
                  vmax = std::max(vmax, v.at(p[0], p[1], p[2]));
                }
                for (int s = 0; s <= 64; ++s)
                  ASSERT_EQ(tf.opacityAt(vmin + (vmax - vmin) * s / 64.0), 0.0)
                      << "seed " << seed << " L " << L << " trial " << trial << " cell "
                      << c0[0] + i << "," << c0[1] + j << "," << c0[2] + k;
              }
        }
      }
    }
  }
  EXPECT_GT(cut, 0) << "no box cut anything: the test proves nothing";
  EXPECT_GT(cutByBlocks, 0) << "no block cut a cell inside a box: the blocks are untested";
  EXPECT_GT(unreachedNodes, 0) << "no node below an empty one: the pruning is untested";
  EXPECT_GT(fullNodes, 0) << "no full node: their shortcut is untested";
  EXPECT_GT(shrunkNodes, 0) << "no node box smaller than its node: the node boxes are untested";
  EXPECT_GT(kept, 0);
  EXPECT_GT(denseNodes, 0);
  EXPECT_GT(sparseNodes, 0);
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

// The quality presets (W1.2, W1.4): against the converged reference (model 7: the reference
// renderer at step 1/32, no early termination) `default` is within 1/255 on lit scenes, and each
// preset is at least as accurate as the one before it, fastest first.
TEST(QualityPresets, DefaultIsWithinOneOf255OfTheConvergedReferenceAndPresetsOrderByError) {
  struct Case {
    ProceduralKind kind;
    Dims dims;
    VoxelType type;
    LightingMode lighting;
  };
  const Case cases[] = {
      {ProceduralKind::MarschnerLobb, {33, 33, 33}, VoxelType::UInt8, LightingMode::Phong},
      {ProceduralKind::Potential, {40, 36, 32}, VoxelType::Float32, LightingMode::Phong},
      {ProceduralKind::Turbulence, {33, 40, 29}, VoxelType::UInt16, LightingMode::Diffuse},
  };
  for (const Case& c : cases) {
    const Volume v = generateVolume(c.kind, c.dims, c.type, 3);
    FrameParams f;
    f.width = 40;
    f.height = 32;
    f.tf = c.kind == ProceduralKind::Potential
               ? potentialTransferFunction(v.minValue(), v.maxValue())
               : preset("viridis", v.minValue(), v.maxValue());
    f.camera = fitCamera(v.boxMin(), v.boxMax(), 35, 25, 40.0 / 32.0);
    f.lighting.mode = c.lighting;
    FrameParams converged = f;
    converged.sampling.step = kConvergedStep;
    converged.sampling.earlyTermination = 0;
    const Image ref = renderReference(v, converged);
    FastRenderer fast(v, 8);
    double previous = std::numeric_limits<double>::infinity();
    for (const std::string& name : qualityPresetNames()) {
      FrameParams q = f;
      applyQuality(qualityPreset(name), q);
      const ImageError e = compareImages(fast.render(q), ref);
      SCOPED_TRACE(testing::Message() << int(c.kind) << " " << name << ": RMSE " << e.rmse
                                      << ", max abs " << e.maxAbs * 255 << "/255");
      EXPECT_LE(e.rmse, previous * 1.01);
      previous = e.rmse;
      if (name == "default") {
        EXPECT_LE(e.maxAbs, 1.0 / 255);
      }
    }
  }
}

}  // namespace
}  // namespace voxplore
