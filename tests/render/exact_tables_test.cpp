// The fast renderer's transfer-function tables are exact at the control points
// (docs/rendering-model.md, section 7): a step (two opacity points at one value) and spikes
// narrower than one table entry, on noisy float32, full-range int16 and uint16 volumes, give the
// reference renderer's image within 1/255, lit and unlit, post-classified and pre-integrated, on
// every instruction set compiled in;
// the classification never calls such a spike empty.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>

#include "render/classify.h"
#include "render/fast_renderer.h"
#include "render/reference_renderer.h"
#include "render/tf_tables.h"
#include "render_test_util.h"

namespace voxplore {
namespace {

using test::expectFastMatches;

/// A noisy volume of `type` spanning [lo, hi]: a smooth field sweeping the whole range plus
/// white noise, with the two extremes set in two corner voxels so the range is exactly [lo, hi].
Volume noisyVolume(VoxelType type, double lo, double hi, unsigned seed) {
  const Dims dims{30, 28, 26};
  Volume v(dims, type);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const double smooth = 0.5 + 0.5 * std::sin(0.31 * i + 0.17 * j) * std::cos(0.23 * k);
        double x = lo + (hi - lo) * (0.75 * smooth + 0.25 * u01(rng));
        if (i + j + k == 0) x = lo;
        if (i == dims[0] - 1 && j == dims[1] - 1 && k == dims[2] - 1) x = hi;
        const std::size_t at =
            std::size_t(i) + std::size_t(dims[0]) * (j + std::size_t(dims[1]) * k);
        switch (type) {
          case VoxelType::Float32:
            v.as<float>()[at] = float(x);
            break;
          case VoxelType::Int16:
            v.as<std::int16_t>()[at] = std::int16_t(std::lround(x));
            break;
          case VoxelType::UInt16:
            v.as<std::uint16_t>()[at] = std::uint16_t(std::lround(x));
            break;
          default:
            ADD_FAILURE() << "unexpected type";
        }
      }
  v.finalize();
  return v;
}

/// Opacity steps from 0 to 0.9 at 0.62 of the range and back down to 0.05 at 0.8; colour steps
/// from red to blue at 0.62.
TransferFunction stepTf(double lo, double hi) {
  auto at = [&](double x) { return lo + x * (hi - lo); };
  TransferFunction tf;
  tf.opacity = {{at(0.0), 0.0}, {at(0.62), 0.0}, {at(0.62), 0.9}, {at(0.8), 0.9}, {at(0.8), 0.05}};
  tf.color = {{at(0.0), {0.9, 0.2, 0.1}}, {at(0.62), {0.9, 0.2, 0.1}}, {at(0.62), {0.1, 0.3, 1.0}}};
  return tf;
}

/// Three spikes to 0.8, each 0.9 of one entry of the widest table the renderer builds (16384
/// entries) wide, coloured unlike their surroundings, over a faint floor. (Much narrower spikes
/// fall below what single-precision sample values of a noisy volume resolve, tables or not.)
TransferFunction spikeTf(double lo, double hi) {
  auto at = [&](double x) { return lo + x * (hi - lo); };
  TransferFunction tf;
  const double w = 0.45 / 16383;
  tf.opacity = {{at(0.0), 0.01}};
  for (double c : {0.35, 0.5, 0.65}) {
    tf.opacity.push_back({at(c - w), 0.01});
    tf.opacity.push_back({at(c), 0.8});
    tf.opacity.push_back({at(c + w), 0.01});
  }
  tf.color = {{at(0.0), {0.2, 0.8, 0.3}},
              {at(0.5 - w), {0.2, 0.8, 0.3}},
              {at(0.5), {1.0, 0.1, 0.6}},
              {at(0.5 + w), {0.2, 0.8, 0.3}}};
  return tf;
}

struct TypeCase {
  const char* name;
  VoxelType type;
  double lo, hi;
};

const TypeCase kTypes[] = {
    {"float32", VoxelType::Float32, -1000.25, 3071.5},
    {"int16", VoxelType::Int16, -32768, 32767},
    {"uint16", VoxelType::UInt16, 0, 65535},
};

FrameParams frameOf(const Volume& v, const TransferFunction& tf, LightingMode lighting) {
  FrameParams f;
  f.width = 48;
  f.height = 40;
  f.tf = tf;
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 35, 25, 48.0 / 40.0, Projection::Perspective);
  f.lighting.mode = lighting;
  f.sampling.step = 0.5;
  return f;
}

class ExactTables : public testing::TestWithParam<TypeCase> {};

TEST_P(ExactTables, StepsAndNarrowSpikesMatchTheReferenceForEveryInstructionSet) {
  const TypeCase& c = GetParam();
  const unsigned seed = 20261225;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Volume v = noisyVolume(c.type, c.lo, c.hi, seed);
  FastRenderer fast(v, 8);
  for (const auto& [tfName, tf] :
       {std::pair{"step", stepTf(c.lo, c.hi)}, std::pair{"spikes", spikeTf(c.lo, c.hi)}})
    for (LightingMode lighting : {LightingMode::Off, LightingMode::Phong})
      for (bool pre : {false, true}) {
        FrameParams f = frameOf(v, tf, lighting);
        f.sampling.preIntegration = pre;
        const Image ref = renderReference(v, f);
        expectFastMatches(fast, f, ref,
                          std::string(c.name) + " " + tfName +
                              (lighting == LightingMode::Off ? " unlit" : " Phong") +
                              (pre ? " pre-integrated" : ""));
      }
}

INSTANTIATE_TEST_SUITE_P(Types, ExactTables, testing::ValuesIn(kTypes),
                         [](const testing::TestParamInfo<TypeCase>& i) {
                           return std::string(i.param.name);
                         });

TEST(ExactTablesClassification, ASpikeNarrowerThanABinIsNeverEmpty) {
  // One spike 1e-6 of the range wide, far below one of the 256 classification bins, placed
  // inside a bin, on its edge, and at the ends of the range: every value range that holds it
  // has opacity above 0, and ranges beside it (the floor is 0) are empty.
  const double lo = -32768, hi = 32767, span = hi - lo;
  for (double c : {0.0, 0.3, 0.5, 1.0 / 256, 77.0 / 256, 1.0}) {
    const double at = lo + c * span, w = 0.5e-6 * span;
    TransferFunction tf;
    tf.opacity = {{at - w, 0.0}, {at, 0.5}, {at + w, 0.0}};
    const TfTables t = buildTfTables(tf, 1.0, lo, hi);
    const std::string what = "spike at " + std::to_string(c);
    EXPECT_FALSE(t.empty(float(at), float(at))) << what;
    EXPECT_FALSE(t.empty(float(at - 3 * w), float(at + 3 * w))) << what;
    EXPECT_FALSE(t.empty(float(lo), float(hi))) << what;
    EXPECT_FALSE(t.full(float(at - w), float(at + w))) << what;
    if (c > 0.1 && c < 0.9) {
      EXPECT_TRUE(t.empty(float(lo), float(at - 0.05 * span))) << what;
      EXPECT_TRUE(t.empty(float(at + 0.05 * span), float(hi))) << what;
    }
  }
}

}  // namespace
}  // namespace voxplore
