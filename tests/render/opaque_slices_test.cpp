// Opaque slices (docs/rendering-model.md, section 12): the reference renderer against closed forms
// of the model (the volume in front of the slice integrated as a clip plane there would cut it,
// the slice's mapped colour under it), the fast renderer against the reference on every
// instruction set, with one, two and three slices, crops, clip planes and every mode.
#include "render/opaque_slices.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "render/fast_renderer.h"
#include "render/reference_renderer.h"
#include "render/slice.h"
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

OpaqueSlice gray(int axis, double index, double window, double level) {
  return OpaqueSlice{axis, index, SliceColoring::Gray, window, level};
}

OpaqueSlice colored(int axis, double index) {
  OpaqueSlice s;
  s.axis = axis;
  s.index = index;
  s.coloring = SliceColoring::TransferFunction;
  return s;
}

TEST(OpaqueSlices, AConstantFieldIsTheSliceColourUnderTheVolumeInFront) {
  const Volume v = makeVolume({16, 16, 16}, [](int, int, int) { return 100.0; });
  const glm::dvec3 c(0.8, 0.4, 0.2);
  FrameParams f = constantFrame(0.3, c);
  f.sampling.step = 0.3;  // samples at x = 0.3 k
  // The slice at x = 6.1 ends the ray as a clip plane x <= 6.1 would: the samples k = 0 ... 20,
  // 21 whole segments of 0.3. Grey through window 400 at level 50: (100 - (50 - 200)) / 400.
  f.slices.planes = {gray(0, 6.1, 400, 50)};
  const double sigma = -std::log(0.7);  // u = 1
  const double alpha = 1.0 - std::exp(-sigma * 21 * 0.3), g = 0.625;
  const RaySample s = integrateRayReference(v, f, kAlongX);
  expectNear(s.rgba.a, 1.0);
  for (int ch = 0; ch < 3; ++ch) expectNear(s.rgba[ch], alpha * c[ch] + (1.0 - alpha) * g);
  // As the step shrinks the volume in front approaches the integral up to the plane,
  // alpha = 1 - exp(-sigma L) with L = 6.1 the distance from the entry to the plane, within
  // one segment's opacity.
  f.sampling.step = 1.0 / 64;
  const double exact = 1.0 - std::exp(-sigma * 6.1);
  const RaySample fine = integrateRayReference(v, f, kAlongX);
  EXPECT_NEAR(fine.rgba.r, exact * c.r + (1.0 - exact) * g, sigma / 64);
  EXPECT_EQ(fine.rgba.a, 1.0);
}

TEST(OpaqueSlices, ATransparentVolumeShowsTheSlicesMappedValueExactly) {
  // The ramp f = 4 x + 1: at the slice x = 6.1 its value is 25.4.
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return 4.0 * i + 1; });
  FrameParams f = constantFrame(0.0, {1, 1, 1});
  f.tf.color = {{0.0, {0, 0, 1}}, {50.0, {1, 0.5, 0}}};
  f.slices.planes = {gray(0, 6.1, 40, 20)};
  const RaySample s = integrateRayReference(v, f, kAlongX);
  for (int ch = 0; ch < 3; ++ch) expectNear(s.rgba[ch], 25.4 / 40);
  expectNear(s.rgba.a, 1.0);
  // windowLevelGray's formula, before its rounding to 8 bits.
  EXPECT_EQ(windowLevelGray(25.4, 40, 20), std::uint8_t(std::lround(255 * 25.4 / 40)));
  f.slices.planes = {colored(0, 6.1)};
  const glm::dvec3 tf = f.tf.colorAt(25.4);
  const RaySample t = integrateRayReference(v, f, kAlongX);
  for (int ch = 0; ch < 3; ++ch) expectNear(t.rgba[ch], tf[ch]);
  // A window below and above the value: black and white.
  f.slices.planes = {gray(0, 6.1, 10, 40)};
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, glm::dvec4(0, 0, 0, 1));
  f.slices.planes = {gray(0, 6.1, 10, 5)};
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, glm::dvec4(1, 1, 1, 1));
}

TEST(OpaqueSlices, TheVolumeInFrontIsTheRayCutByAClipPlaneAtTheSlice) {
  // A lit, varying field seen by an oblique ray: the sliced pixel is the pixel of the ray clipped
  // at the slice's plane, with the slice's colour under it.
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {24, 24, 24}, VoxelType::Float32);
  FrameParams f;
  f.tf = preset("viridis", v.minValue(), v.maxValue());
  f.tf.opacity = {{v.minValue(), 0.0}, {v.maxValue(), 0.2}};
  f.lighting.mode = LightingMode::Phong;
  f.sampling.step = 0.37;
  const Ray ray{{-4, 3.1, -2.2}, glm::normalize(glm::dvec3(1, 0.35, 0.62))};
  for (const OpaqueSlice& slice : {gray(0, 9.0, 0.8, 0.4), colored(2, 7.0), gray(1, 8.5, 1, 0)}) {
    f.slices.planes = {slice};
    f.clip = Clip{};
    const RaySample sliced = integrateRayReference(v, f, ray);
    // Where the ray meets the plane, and the plane as a clip plane keeping the ray's side.
    const int a = slice.axis;
    const double plane = v.origin()[a] + slice.index * v.spacing()[a];
    const double ts = (plane - ray.origin[a]) / ray.direction[a];
    glm::dvec4 keep(0.0);
    keep[a] = 1.0;
    keep.w = plane;
    f.slices.planes.clear();
    f.clip.planes = {keep};
    const glm::dvec4 front = integrateRayReference(v, f, ray).rgba;
    ASSERT_GT(front.a, 0.05);
    ASSERT_LT(front.a, 0.95);
    const double value = TrilinearField(v).sample(ray.origin + ts * ray.direction);
    const glm::dvec3 c = sliceColorOf(slice, f.tf, value);
    for (int ch = 0; ch < 3; ++ch) expectNear(sliced.rgba[ch], front[ch] + (1.0 - front.a) * c[ch]);
    EXPECT_EQ(sliced.rgba.a, 1.0);
  }
}

TEST(OpaqueSlices, MovingASliceNeverShiftsTheLattice) {
  // The samples composited before a slice are the first ones of the unsliced ray, with their
  // own opacities and colours: the trace with the slice is a prefix of the trace without it,
  // as long as the samples at or before the plane.
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {24, 24, 24}, VoxelType::Float32);
  FrameParams f;
  f.tf = preset("viridis", v.minValue(), v.maxValue());
  f.lighting.mode = LightingMode::Diffuse;
  f.sampling.step = 0.3;
  f.sampling.earlyTermination = 0.0;
  std::vector<glm::dvec4> whole;
  integrateRayReference(v, f, kAlongX, 0.0, &whole);
  for (double index : {4.0, 4.05, 4.25, 4.3, 11.0, 17.9}) {
    f.slices.planes = {gray(0, index, 1, 0.5)};
    std::vector<glm::dvec4> trace;
    integrateRayReference(v, f, kAlongX, 0.0, &trace);
    const std::size_t expected = std::size_t(std::floor(index / 0.3 + 1e-9)) + 1;
    ASSERT_EQ(trace.size(), expected) << index;
    for (std::size_t k = 0; k < trace.size(); ++k) EXPECT_EQ(trace[k], whole[k]) << index;
  }
}

TEST(OpaqueSlices, RaysThatMeetNoSliceAreUnchanged) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {16, 16, 16}, VoxelType::Float32);
  FrameParams f;
  f.tf = preset("viridis", v.minValue(), v.maxValue());
  const RaySample open = integrateRayReference(v, f, kAlongX);
  // A plane parallel to the ray, one outside the volume, one in the part a crop cuts away.
  f.slices.planes = {gray(1, 5.0, 1, 0.5), gray(0, 40.0, 1, 0.5)};
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, open.rgba);
  f.clip.box = CropBox{{0, 0, 0}, {5, 15, 15}};
  const RaySample cropped = integrateRayReference(v, f, kAlongX);
  f.slices.planes.push_back(gray(0, 9.0, 1, 0.5));
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, cropped.rgba);
  // The nearest of several planes ends the ray.
  f.clip = Clip{};
  f.slices.planes = {gray(0, 9.0, 1, 0), gray(0, 3.0, 1, 1e9)};  // the second is black
  const RaySample near = integrateRayReference(v, f, kAlongX);
  f.slices.planes = {gray(0, 3.0, 1, 1e9)};
  EXPECT_EQ(integrateRayReference(v, f, kAlongX).rgba, near.rgba);
}

TEST(OpaqueSlices, UnsetOrUnmetSlicesGiveTheImageBitForBit) {
  const test::Scene& s = test::kScenes[0];
  const Volume v = generateVolume(s.kind, s.dims, s.type, 7);
  FrameParams f = test::frameFor(s, v);
  FastRenderer fast(v, 8);
  const Image ref = renderReference(v, f), img = fast.render(f);
  const Image scalar = fast.render(f, nullptr, {.kernel = KernelKind::Scalar});
  f.slices = OpaqueSlices{};
  EXPECT_EQ(renderReference(v, f).pixels, ref.pixels);
  EXPECT_EQ(fast.render(f).pixels, img.pixels);
  f.slices.planes = {gray(0, -3.0, 1, 0), gray(2, 1e6, 1, 0)};  // outside the volume's box
  EXPECT_EQ(renderReference(v, f).pixels, ref.pixels);
  EXPECT_EQ(fast.render(f).pixels, img.pixels);
  EXPECT_EQ(fast.render(f, nullptr, {.kernel = KernelKind::Scalar}).pixels, scalar.pixels);
}

/// The slices each scene is rendered with: one, two and three, grey and in the transfer
/// function's colours, at whole slices as the slice views place them.
std::vector<std::pair<std::string, OpaqueSlices>> slicesFor(const Volume& v) {
  const Dims& d = v.dims();
  const double w = v.maxValue() - v.minValue(), mid = 0.5 * (v.maxValue() + v.minValue());
  auto at = [&](int a, double fraction) { return std::round(fraction * double(d[a] - 1)); };
  std::vector<std::pair<std::string, OpaqueSlices>> out;
  out.push_back({"one", {{gray(0, at(0, 0.5), w, mid)}}});
  out.push_back({"two", {{gray(1, at(1, 0.4), 0.5 * w, mid), colored(2, at(2, 0.6))}}});
  out.push_back({"three",
                 {{colored(0, at(0, 0.35)), gray(1, at(1, 0.55), w, v.minValue()),
                   gray(2, at(2, 0.45), 2 * w, mid)}}});
  return out;
}

class OpaqueSlicesFastVsReference : public testing::TestWithParam<test::Scene> {};

TEST_P(OpaqueSlicesFastVsReference, WithinOneStepOf255ForEveryInstructionSetCropAndPlane) {
  const test::Scene& s = GetParam();
  const Volume v = generateVolume(s.kind, s.dims, s.type, 7);
  FrameParams f = test::frameFor(s, v);
  FastRenderer fast(v, 8);
  const glm::dvec3 lo = v.boxMin(), size = v.boxMax() - v.boxMin();
  Clip crop;
  crop.box = CropBox{lo + glm::dvec3(0.1, 0.0, 0.05) * size, lo + glm::dvec3(0.9, 0.8, 1.0) * size};
  Clip plane;
  const glm::dvec3 n(0.6, -0.5, 0.4);
  plane.planes = {{n, glm::dot(n, lo + 0.55 * size)}};
  const Image open = renderReference(v, f);
  for (const auto& [name, slices] : slicesFor(v)) {
    for (const auto& [cutName, clip] :
         {std::pair<std::string, Clip>{"", Clip{}}, {" crop", crop}, {" plane", plane}}) {
      f.slices = slices;
      f.clip = clip;
      const std::string what = std::string(s.name) + " " + name + cutName;
      const Image ref = renderReference(v, f);
      if (cutName.empty()) {
        int changed = 0;
        for (std::size_t i = 0; i < ref.pixels.size(); ++i)
          changed += ref.pixels[i] != open.pixels[i];
        if (!s.inside) {
          EXPECT_GT(changed, 50) << what << ": the slices are seen";
        }
      }
      test::expectFastMatches(fast, f, ref, what);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, OpaqueSlicesFastVsReference, testing::ValuesIn(test::kScenes),
                         [](const testing::TestParamInfo<test::Scene>& i) {
                           return std::string(i.param.name);
                         });

TEST(OpaqueSlices, EveryModesRayEndsAtTheSliceInBothRenderers) {
  for (const test::Scene& s : {test::kScenes[0], test::kScenes[2]}) {
    const Volume v = generateVolume(s.kind, s.dims, s.type, 7);
    FrameParams f = test::frameFor(s, v);
    f.slices = slicesFor(v)[1].second;
    f.iso.value = v.minValue() + 0.45 * (v.maxValue() - v.minValue());
    FastRenderer fast(v, 8);
    for (RenderMode mode :
         {RenderMode::Mip, RenderMode::MinIp, RenderMode::Average, RenderMode::Iso}) {
      f.mode = mode;
      const std::string what = std::string(s.name) + " " + renderModeName(mode);
      test::expectFastMatches(fast, f, renderReference(v, f), what);
    }
    f.mode = RenderMode::Dvr;
    f.clip = Clip{};
    f.clip.planes = {{1, 0.2, 0, 0.5 * v.boxMax().x}};
    f.clip.capped = true;
    test::expectFastMatches(fast, f, renderReference(v, f), std::string(s.name) + " capped");
    f.clip = Clip{};
    f.sampling.jitter = true;
    f.sampling.jitterSeed = 2;
    expectClose(fast.render(f), renderReference(v, f), 1.0 / 255, std::string(s.name) + " jitter");
  }
}

TEST(OpaqueSlices, AProjectionsRayReducesTheSamplesInFrontOfTheSlice) {
  // MIP of the ramp 4 x + 1 along +x with a slice at x = 6.1: the maximum of the samples in
  // front (x = 6, 25), mapped through the TF, with the slice's grey under it.
  const Volume v = makeVolume({16, 16, 16}, [](int i, int, int) { return 4.0 * i + 1; });
  FrameParams f = constantFrame(0.0, {1, 1, 1});
  f.tf.opacity = {{0.0, 0.0}, {50.0, 0.5}};
  f.mode = RenderMode::Mip;
  f.slices.planes = {gray(0, 6.1, 40, 20)};
  const RaySample s = integrateRayReference(v, f, kAlongX);
  const double a = 0.25;  // a(25)
  EXPECT_DOUBLE_EQ(s.projected, 25.0);
  for (int ch = 0; ch < 3; ++ch) expectNear(s.rgba[ch], a + (1 - a) * 25.4 / 40);
  EXPECT_EQ(s.rgba.a, 1.0);
}

TEST(OpaqueSlices, BadSlicesAreRefusedInOneSentence) {
  auto refused = [](const OpaqueSlices& s) {
    try {
      s.validate("frame");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  OpaqueSlices s;
  s.planes = {gray(3, 1, 1, 0)};
  EXPECT_EQ(refused(s), "frame: slice 1 has axis 3, must be 0 (x), 1 (y) or 2 (z)");
  s.planes = {gray(0, 1, 1, 0), gray(1, std::nan(""), 1, 0)};
  EXPECT_EQ(refused(s), "frame: slice 2's index must be a finite number");
  s.planes = {gray(0, 1, 0, 0)};
  EXPECT_EQ(refused(s), "frame: slice 1's window = 0, must be a finite number above 0");
  s.planes.assign(4, gray(0, 1, 1, 0));
  EXPECT_EQ(refused(s), "frame: 4 opaque slices, at most 3");
  s.planes.assign(3, gray(0, 1, 1, 0));
  EXPECT_EQ(refused(s), "");
}

}  // namespace
}  // namespace voxplore
