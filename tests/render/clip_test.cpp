// Clipping (docs/rendering-model.md, section 9): the reference renderer against closed forms of
// the model (whole segments of the samples inside the region, on the lattice anchored at the
// volume's box, lit by the unclipped field), the fast renderer against the reference on every
// instruction set, and its BVH culling.
#include "render/clip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "kernels/dispatch.h"
#include "render/classify.h"
#include "render/fast_renderer.h"
#include "render/reference_renderer.h"
#include "render_scenes.h"
#include "render_test_util.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::constantFrame;
using test::expectClose;
using test::expectNear;
using test::kAlongX;
using test::makeVolume;

Clip cropX(double lo, double hi) {
  Clip c;
  c.box = CropBox{{lo, -100, -100}, {hi, 100, 100}};
  return c;
}

TEST(Clip, ACropCountsTheWholeSegmentsOfTheSamplesInsideIt) {
  const Volume v = makeVolume({16, 16, 16}, [](int, int, int) { return 100.0; });
  const glm::dvec3 c(0.8, 0.4, 0.2);
  FrameParams f = constantFrame(0.3, c);
  f.sampling.step = 0.3;  // samples at x = 0.3 k
  // x in [2.05, 6.1] holds the samples k = 7 ... 20: 14 whole segments of 0.3.
  const double alpha = 1.0 - std::pow(0.7, 14 * 0.3);
  Clip planes;
  planes.planes = {{1, 0, 0, 6.1}, {-2, 0, 0, -4.1}};  // x <= 6.1 and x >= 2.05 (any length)
  Clip mixed = cropX(2.05, 100);
  mixed.planes = {{3, 0, 0, 18.3}};
  for (const Clip& clip : {cropX(2.05, 6.1), planes, mixed}) {
    f.clip = clip;
    const RaySample s = integrateRayReference(v, f, kAlongX);
    expectNear(s.rgba.a, alpha);
    for (int ch = 0; ch < 3; ++ch) expectNear(s.rgba[ch], alpha * c[ch]);
  }
}

TEST(Clip, OnlyTheVolumesBoxShortensTheLastCountedSegment) {
  const Volume v = makeVolume({16, 16, 16}, [](int, int, int) { return 100.0; });
  FrameParams f = constantFrame(0.3, {1, 1, 1});
  f.sampling.step = 0.4;  // samples at x = 0.4 k, the last (k = 37, x = 14.8) ends at 15
  // A crop past the box's end: k = 26 ... 37, eleven whole segments and one of 0.2.
  f.clip = cropX(10.1, 40);
  expectNear(integrateRayReference(v, f, kAlongX).rgba.a, 1.0 - std::pow(0.7, 11 * 0.4 + 0.2));
  // A cut inside the box does not shorten its last sample's segment: x <= 10.1 keeps k = 0 ...
  // 25, 26 whole segments (the last, [10, 10.4), reaches past the cut).
  f.clip = cropX(-40, 10.1);
  expectNear(integrateRayReference(v, f, kAlongX).rgba.a, 1.0 - std::pow(0.7, 26 * 0.4));
}

TEST(Clip, APlaneParallelToTheRayKeepsOrRemovesAllOfIt) {
  const Volume v = makeVolume({16, 16, 16}, [](int, int, int) { return 100.0; });
  FrameParams f = constantFrame(0.3, {1, 1, 1});
  const double whole = integrateRayReference(v, f, kAlongX).rgba.a;
  ASSERT_GT(whole, 0.5);
  f.clip.planes = {{0, 1, 0, 7.3}};  // y <= 7.3: the ray lies on it, inside (closed)
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba.a, whole);
  f.clip.planes = {{0, 1, 0, 7.2}};  // y <= 7.2: all of it outside
  const RaySample s = integrateRayReference(v, f, kAlongX);
  EXPECT_EQ(s.rgba, glm::dvec4(0.0));
}

/// Each sample's opacity and colour from a reference trace ((C, A) after each sample): the
/// increments of A are (1 - A) alpha_k and those of C (1 - A) alpha_k c_k.
struct TracedSample {
  double alpha;
  glm::dvec3 color;
};
std::vector<TracedSample> samplesOf(const std::vector<glm::dvec4>& trace) {
  std::vector<TracedSample> out;
  glm::dvec4 before(0.0);
  for (const glm::dvec4& t : trace) {
    const double dA = t.a - before.a;
    const double alpha = dA / (1.0 - before.a);
    out.push_back({alpha, dA > 0 ? (glm::dvec3(t) - glm::dvec3(before)) / dA : glm::dvec3(0)});
    before = t;
  }
  return out;
}

TEST(Clip, SamplesKeepTheirPlaceValueAndUnclippedLighting) {
  // A lit, varying field: the clipped ray is the unclipped ray's own samples composited, those
  // whose position is inside the region and only those, each with the colour (lit by the
  // gradient of the whole field) and opacity it had without the cut.
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {24, 24, 24}, VoxelType::Float32);
  FrameParams f;
  f.tf = preset("viridis", v.minValue(), v.maxValue());
  f.lighting.mode = LightingMode::Phong;
  f.sampling.earlyTermination = 0.0;
  f.sampling.step = 0.37;
  const Ray ray{{-4, 3.1, -2.2}, glm::normalize(glm::dvec3(1, 0.35, 0.62))};
  std::vector<glm::dvec4> trace;
  integrateRayReference(v, f, ray, 0.0, &trace);
  const std::vector<TracedSample> all = samplesOf(trace);
  double t0, t1;
  ASSERT_TRUE(intersectBox(ray, v.boxMin(), v.boxMax(), &t0, &t1));
  const double dt = 0.37 * v.minSpacing();
  Clip clips[3];
  clips[0].box = CropBox{{4.3, 0, 0}, {17.9, 23, 12.6}};
  clips[1].planes = {{1, -0.5, 0.25, 9.0}, {-0.2, 1, 0, 5.5}};
  clips[2].box = CropBox{{0, 6.2, 0}, {23, 23, 23}};
  clips[2].planes = {{0.3, 0.1, -1, -4.0}};
  for (const Clip& clip : clips) {
    f.clip = clip;
    double ta, tb;
    ASSERT_TRUE(clipInterval(clip, ray, t0, t1, &ta, &tb));
    glm::dvec4 expected(0.0);
    int counted = 0;
    for (std::size_t k = 0; k < all.size(); ++k) {
      const glm::dvec3 x = ray.origin + (t0 + double(k) * dt) * ray.direction;
      bool inside = !clip.box || (glm::all(glm::greaterThanEqual(x, clip.box->lo)) &&
                                  glm::all(glm::lessThanEqual(x, clip.box->hi)));
      for (const glm::dvec4& p : clip.planes) inside = inside && glm::dot(glm::dvec3(p), x) <= p.w;
      if (!inside) continue;
      ++counted;
      const double w = (1.0 - expected.a) * all[k].alpha;
      expected += glm::dvec4(w * all[k].color, w);
    }
    ASSERT_GT(counted, 5);
    ASSERT_LT(counted, int(all.size()) - 5);
    const RaySample s = integrateRayReference(v, f, ray);
    for (int ch = 0; ch < 4; ++ch) expectNear(s.rgba[ch], expected[ch]);
  }
}

/// An orthographic view straight down +x: every ray's samples lie at the same x.
FrameParams viewAlongX(const Volume& v) {
  FrameParams f;
  f.width = f.height = 24;
  f.tf = preset("viridis", v.minValue(), v.maxValue());
  f.camera.projection = Projection::Orthographic;
  f.camera.eye = {-10, 11.6, 11.4};
  f.camera.center = {0, 11.6, 11.4};
  f.camera.up = {0, 0, 1};
  f.camera.height = 20;
  f.sampling.step = 0.3;
  return f;
}

TEST(Clip, MovingACutBetweenTwoSamplesChangesNoPixelAndPastOneChangesSome) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {24, 24, 24}, VoxelType::UInt8);
  FrameParams f = viewAlongX(v);
  FastRenderer fast(v, 8);
  auto render = [&](double cut, bool reference) {
    f.clip.planes = {{1, 0, 0, cut}};
    return reference ? renderReference(v, f) : fast.render(f);
  };
  for (bool reference : {true, false}) {
    SCOPED_TRACE(reference ? "reference" : "fast");
    // Samples at x = 0.3 k: 11.4 and 11.7 are two of them; cuts between them keep the same ones.
    const Image a = render(11.45, reference), b = render(11.65, reference);
    EXPECT_EQ(a.pixels, b.pixels);
    const Image c = render(11.75, reference);
    EXPECT_NE(a.pixels, c.pixels);
  }
}

Clip boxAround(const Volume& v, glm::dvec3 loFraction, glm::dvec3 hiFraction) {
  const glm::dvec3 lo = v.boxMin(), size = v.boxMax() - v.boxMin();
  Clip c;
  c.box = CropBox{lo + loFraction * size, lo + hiFraction * size};
  return c;
}

/// Planes through a point of the volume (given as fractions of its box) with normal n.
glm::dvec4 planeThrough(const Volume& v, glm::dvec3 fraction, glm::dvec3 n) {
  const glm::dvec3 p = v.boxMin() + fraction * (v.boxMax() - v.boxMin());
  return {n, glm::dot(n, p)};
}

/// The cuts every scene is rendered with: a crop box, two oblique planes, a box with a plane,
/// and a box that cuts everything away.
std::vector<std::pair<std::string, Clip>> cutsFor(const Volume& v) {
  std::vector<std::pair<std::string, Clip>> cuts;
  cuts.emplace_back("crop", boxAround(v, {0.12, 0.3, 0.05}, {0.71, 0.93, 0.6}));
  Clip planes;
  planes.planes = {planeThrough(v, {0.5, 0.5, 0.5}, {1, 0.4, -0.3}),
                   planeThrough(v, {0.3, 0.6, 0.4}, {-0.2, -1, 0.5})};
  cuts.emplace_back("planes", planes);
  Clip both = boxAround(v, {0.0, 0.2, 0.0}, {1.0, 1.0, 0.8});
  both.planes = {planeThrough(v, {0.45, 0.5, 0.5}, {0.6, 0.6, 0.6})};
  cuts.emplace_back("crop+plane", both);
  Clip none;
  none.planes = {planeThrough(v, {0.5, 0.5, 0.5}, {1, 0, 0}),
                 planeThrough(v, {0.6, 0.5, 0.5}, {-1, 0, 0})};  // x <= 0.5 and x >= 0.6
  cuts.emplace_back("nothing left", none);
  return cuts;
}

class ClipFastVsReference : public testing::TestWithParam<test::Scene> {};

TEST_P(ClipFastVsReference, WithinOneStepOf255ForEveryInstructionSetWithAndWithoutTheBvh) {
  const test::Scene& s = GetParam();
  const Volume v = generateVolume(s.kind, s.dims, s.type, 7);
  FrameParams f = test::frameFor(s, v);
  FastRenderer fast(v, 8);
  for (const auto& [name, clip] : cutsFor(v)) {
    f.clip = clip;
    const Image ref = renderReference(v, f);
    const std::string what = std::string(s.name) + " " + name;
    if (name == "nothing left") {
      for (const glm::vec4& p : ref.pixels) ASSERT_EQ(p, glm::vec4(0.0f)) << what;
    }
    test::expectFastMatches(fast, f, ref, what);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ClipFastVsReference, testing::ValuesIn(test::kScenes),
                         [](const testing::TestParamInfo<test::Scene>& i) {
                           return std::string(i.param.name);
                         });

TEST(Clip, JitteredAndDifferentialLatticesAreClippedAsTheReferenceClipsThem) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {33, 33, 33}, VoxelType::UInt8);
  FrameParams f = test::frameFor(test::kScenes[0], v);
  f.clip = cutsFor(v)[2].second;
  FastRenderer fast(v, 8);
  f.sampling.jitter = true;
  f.sampling.jitterSeed = 3;
  expectClose(fast.render(f), renderReference(v, f), 1.0 / 255, "jitter");
  f.sampling.jitter = false;
  const double d = glm::length(f.camera.center - f.camera.eye);
  f.sampling.rda = 0.01;
  f.sampling.dtMin = 0.004 * d;
  f.sampling.dtMax = 0.02 * d;
  expectClose(fast.render(f), renderReference(v, f), 1.0 / 255, "differential");
}

TEST(Clip, NodesWhollyOutsideTheRegionAreMarkedAndNoOthers) {
  const Volume v = generateVolume(ProceduralKind::Sphere, {70, 60, 50}, VoxelType::UInt8);
  const Bvh bvh(v, 4);
  const std::vector<std::uint8_t> none(bvh.nodes().size(), 0);
  Clip clip = boxAround(v, {0.1, 0.2, 0.3}, {0.5, 0.7, 0.9});
  clip.planes = {planeThrough(v, {0.3, 0.5, 0.5}, {1, 1, 0})};
  const std::vector<std::uint8_t> cls = clipNodeClasses(bvh, v, none, clip);
  // Per leaf: marked (itself or an ancestor) exactly when its box lies outside the region, by
  // brute force over its corners (the region is convex: a box is outside a half-space when all
  // its corners are, and outside the crop box when it is on one axis).
  const auto& nodes = bvh.nodes();
  std::vector<bool> marked(nodes.size(), false);
  int outside = 0, inside = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    marked[i] = marked[i] || (cls[i] & TfTables::kNodeEmpty);
    if (nodes[i].child() != 0) {
      marked[nodes[i].child()] = marked[i];
      marked[nodes[i].child() + 1] = marked[i];
      continue;
    }
    glm::dvec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = v.origin()[a] + bvh.plane(a, nodes[i].lo[a]) * v.spacing()[a];
      hi[a] = v.origin()[a] + bvh.plane(a, nodes[i].hi[a]) * v.spacing()[a];
    }
    bool out = false;
    for (int a = 0; a < 3; ++a) out = out || hi[a] < clip.box->lo[a] || lo[a] > clip.box->hi[a];
    for (const glm::dvec4& p : clip.planes) {
      bool allOut = true;
      for (int c = 0; c < 8; ++c) {
        const glm::dvec3 x(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z);
        allOut = allOut && glm::dot(glm::dvec3(p), x) > p.w + 1e-6;
      }
      out = out || allOut;
    }
    // Within the culling's margin of the region either answer is right.
    if (classifyBox(clip, lo, hi, 0.0) != classifyBox(clip, lo, hi, 0.2)) continue;
    EXPECT_EQ(bool(marked[i]), out) << "leaf " << i;
    (out ? outside : inside)++;
  }
  EXPECT_GT(outside, 200);
  EXPECT_GT(inside, 50);
}

TEST(Clip, ACropToOneOctantMarchesAFractionOfTheSamples) {
  const Volume v = generateVolume(ProceduralKind::Shells, {64, 64, 64}, VoxelType::UInt8);
  FrameParams f;
  f.width = f.height = 64;
  f.tf = preset("viridis", v.minValue(), v.maxValue());
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  FastRenderer fast(v, 8);
  FastStats whole, octant, nothing;
  fast.render(f, &whole);
  f.clip = boxAround(v, {0, 0, 0}, {0.5, 0.5, 0.5});
  const Image cropped = fast.render(f, &octant);
  expectClose(cropped, renderReference(v, f), 1.0 / 255, "octant");
  EXPECT_LT(double(octant.samples), 0.3 * double(whole.samples));
  EXPECT_LT(double(octant.nodesVisited), 0.5 * double(whole.nodesVisited));
  EXPECT_LT(double(octant.rays), 0.6 * double(whole.rays));  // the crop's projection only
  f.clip = cutsFor(v).back().second;
  fast.render(f, &nothing);
  EXPECT_EQ(nothing.samples, 0u);
  EXPECT_EQ(nothing.leavesMarched, 0u);
}

TEST(Clip, ACappedCutIsAnOpaqueLitFaceWhereTheTransferFunctionShowsTheValue) {
  // The ramp f = 4 x + 1 cut at x >= 5.3 (entering through the plane -x <= -5.3): the cap's
  // value is 22.2, lit by the headlight along the plane's normal (|n . l| = 1).
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return 4.0 * i + 1; });
  FrameParams f = constantFrame(0.3, {0.2, 0.4, 0.6});
  f.tf.opacity = {{20.0, 0.0}, {30.0, 0.5}};
  f.tf.color = {{0.0, {0.2, 0.4, 0.6}}};
  f.lighting.mode = LightingMode::Diffuse;
  f.clip.planes = {{-1, 0, 0, -5.3}};
  const RaySample open = integrateRayReference(v, f, kAlongX);
  f.clip.capped = true;
  const RaySample capped = integrateRayReference(v, f, kAlongX);
  const double lit = std::min(1.0, f.lighting.ka + f.lighting.kd);
  for (int ch = 0; ch < 3; ++ch) expectNear(capped.rgba[ch], lit * glm::dvec3(0.2, 0.4, 0.6)[ch]);
  EXPECT_EQ(capped.rgba.a, 1.0);
  EXPECT_LT(open.rgba.a, 0.999);
  // Where the TF hides the value at the cut (x >= 3: 13), there is no cap; nor where the ray
  // enters through the volume's own face (a crop box that begins at it).
  f.clip.planes = {{-1, 0, 0, -3}};
  const RaySample hidden = integrateRayReference(v, f, kAlongX);
  f.clip.capped = false;
  EXPECT_EQ(hidden.rgba, integrateRayReference(v, f, kAlongX).rgba);
  f.clip.planes.clear();
  f.clip.box = CropBox{{0, 0, 0}, {10, 15, 15}};
  f.tf.opacity = {{0.0, 0.3}};
  const glm::dvec4 uncapped = integrateRayReference(v, f, kAlongX).rgba;
  f.clip.capped = true;
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, uncapped);
}

TEST(Clip, CappedCutsOfTheFastRendererAreTheReferences) {
  int withCaps = 0;
  for (const test::Scene& s : test::kScenes) {
    const Volume v = generateVolume(s.kind, s.dims, s.type, 7);
    FrameParams f = test::frameFor(s, v);
    f.clip = cutsFor(v)[2].second;  // a crop box and a plane
    f.clip.capped = true;
    FastRenderer fast(v, 8);
    const Image ref = renderReference(v, f);
    int opaque = 0;
    for (const glm::vec4& p : ref.pixels) opaque += p.a == 1.0f;
    withCaps += opaque > 10;  // (from inside the volume the cuts may lie out of view)
    expectClose(fast.render(f), ref, 1.0 / 255, std::string(s.name) + " capped");
    expectClose(fast.render(f, nullptr, {.kernel = KernelKind::Scalar}), ref, 1.0 / 255,
                std::string(s.name) + " capped scalar");
  }
  EXPECT_GE(withCaps, 5);
}

TEST(Clip, ABadCropOrPlaneIsRefusedInOneSentence) {
  auto refused = [](const Clip& c) {
    try {
      c.validate("frame");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Clip c;
  c.box = CropBox{{0, 5, 0}, {1, 4, 1}};
  EXPECT_EQ(refused(c), "frame: the crop box's corner y = 5 is beyond its far corner's 4");
  c.box.reset();
  c.planes = {{0, 0, 0, 1}};
  EXPECT_EQ(refused(c), "frame: clip plane 1 has a zero normal");
  c.planes.assign(7, glm::dvec4(1, 0, 0, 0));
  EXPECT_EQ(refused(c), "frame: 7 clip planes, at most 6");
  c.planes = {{1, 0, std::nan(""), 0}};
  EXPECT_EQ(refused(c), "frame: clip plane 1 must be finite numbers");
  c.planes.assign(6, glm::dvec4(1, 0, 0, 0));
  EXPECT_EQ(refused(c), "");
}

}  // namespace
}  // namespace voxplore
