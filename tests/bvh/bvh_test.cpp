#include <random>

#include <gtest/gtest.h>

#include "bvh/bvh.h"
#include "procedural/procedural.h"
#include "render/tf_tables.h"
#include "test_util.h"

namespace voxplore {
namespace {

TEST(Bvh, LeafRangesCoverTheirTrilinearStencil) {
  const Volume v = generateVolume(ProceduralKind::Turbulence, {37, 29, 22}, VoxelType::UInt16, 5);
  for (int L : {2, 4, 8, 16}) {
    const Bvh bvh(v, L);
    std::size_t leaves = 0;
    for (const BvhNode& n : bvh.nodes()) {
      if (n.child() != 0) {
        const BvhNode& a = bvh.nodes()[n.child()];
        const BvhNode& b = bvh.nodes()[n.child() + 1];
        EXPECT_EQ(n.vmin, std::min(a.vmin, b.vmin));
        EXPECT_EQ(n.vmax, std::max(a.vmax, b.vmax));
        continue;
      }
      ++leaves;
      float lo = 1e30f, hi = -1e30f;
      const std::int64_t x0 = n.lo[0] * L, y0 = n.lo[1] * L, z0 = n.lo[2] * L;
      for (std::int64_t z = z0; z <= std::min(z0 + L, v.dims()[2] - 1); ++z)
        for (std::int64_t y = y0; y <= std::min(y0 + L, v.dims()[1] - 1); ++y)
          for (std::int64_t x = x0; x <= std::min(x0 + L, v.dims()[0] - 1); ++x) {
            lo = std::min(lo, float(v.at(x, y, z)));
            hi = std::max(hi, float(v.at(x, y, z)));
          }
      EXPECT_EQ(n.vmin, lo);
      EXPECT_EQ(n.vmax, hi);
    }
    EXPECT_EQ(leaves, bvh.leafCount()) << "no leaf is dropped";
    EXPECT_EQ(bvh.nodes().size(), 2 * leaves - 1);
  }
}

TEST(Bvh, ChildrenAreSeparatedByTheirSplitPlane) {
  const Volume v = generateVolume(ProceduralKind::Sphere, {50, 23, 31}, VoxelType::UInt8);
  const Bvh bvh(v, 4);
  for (const BvhNode& n : bvh.nodes()) {
    if (n.child() == 0) continue;
    const BvhNode& a = bvh.nodes()[n.child()];
    const BvhNode& b = bvh.nodes()[n.child() + 1];
    const int ax = n.axis();
    EXPECT_EQ(a.hi[ax], b.lo[ax]);
    EXPECT_EQ(a.lo[ax], n.lo[ax]);
    EXPECT_EQ(b.hi[ax], n.hi[ax]);
  }
}

TEST(Bvh, MemoryIsAFractionOfTheVolume) {
  const Volume v = generateVolume(ProceduralKind::Sphere, {129, 129, 129}, VoxelType::UInt8);
  EXPECT_LE(Bvh(v, 8).bytes(), v.bytes() / 8);
  EXPECT_LE(Bvh(v, 4).bytes(), v.bytes() * 2);
}

TEST(Classification, NodesCalledEmptyNeverContributeUnderRandomTransferFunctions) {
  const unsigned seed = 20261213;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    TransferFunction tf;
    const int points = 1 + int(u01(rng) * 6);
    double v = -50 + u01(rng) * 20;
    for (int i = 0; i < points; ++i) {
      v += u01(rng) * 40;
      tf.opacity.push_back({v, u01(rng) < 0.5 ? 0.0 : u01(rng)});
    }
    const TfTables t = buildTfTables(tf, 1.0, -50, 250);
    for (int q = 0; q < 50; ++q) {
      double a = -50 + u01(rng) * 300, b = -50 + u01(rng) * 300;
      if (a > b) std::swap(a, b);
      if (!t.empty(float(a), float(b))) continue;
      for (int s = 0; s <= 200; ++s) {
        const double x = a + (b - a) * s / 200.0;
        ASSERT_EQ(tf.opacityAt(x), 0.0) << "seed " << seed << " trial " << trial << " range " << a << " " << b;
      }
    }
  }
}

}  // namespace
}  // namespace voxplore
