#include "bvh/bvh.h"

#include <gtest/gtest.h>

#include <atomic>
#include <random>

#include "core/error.h"
#include "procedural/procedural.h"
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

TEST(Bvh, SlabAndBlockRangesHoldEveryVoxelOfTheirCells) {
  // Signed floats, 16-bit data, an axis of one voxel, partial bricks at the far faces.
  const Volume volumes[] = {
      generateVolume(ProceduralKind::Turbulence, {37, 29, 22}, VoxelType::UInt16, 5),
      generateVolume(ProceduralKind::Potential, {21, 1, 35}, VoxelType::Float32, 2),
      generateVolume(ProceduralKind::Shells, {18, 40, 9}, VoxelType::UInt8, 4)};
  for (const Volume& v : volumes) {
    for (int L : {2, 5, 8, 16, 24}) {
      SCOPED_TRACE(testing::Message() << "dims " << v.dims()[0] << "x" << v.dims()[1] << "x"
                                      << v.dims()[2] << " L " << L);
      const Bvh bvh(v, L);
      const int w = bvh.slabWidth(), S = bvh.slabsPerAxis();
      EXPECT_LE(S, 8);
      EXPECT_GE(S * w, L) << "the slabs cover the brick";
      const auto& bricks = bvh.bricks();
      for (const BvhNode& n : bvh.nodes()) {
        if (n.child() != 0) continue;
        const SlabRange* slabs = bvh.slabs(bvh.brickIndex(n));
        std::int64_t x0[3], x1[3];
        for (int a = 0; a < 3; ++a) {
          x0[a] = std::int64_t(n.lo[a]) * L;
          x1[a] = std::min<std::int64_t>(x0[a] + L, v.dims()[a] - 1);
        }
        for (int a = 0; a < 3; ++a)
          for (int s = 0; s < S; ++s) {
            const SlabRange r = slabs[a * S + s];
            const std::int64_t cells = std::max<std::int64_t>(x1[a] - x0[a], 1);
            if (s * w >= cells) {
              EXPECT_GT(r.lo, r.hi) << "a slab past the brick's cells is marked so";
              continue;
            }
            ASSERT_LE(r.lo, r.hi);
            const float lo = bvh.levelLow(r.lo), hi = bvh.levelHigh(r.hi);
            std::int64_t from[3] = {x0[0], x0[1], x0[2]}, to[3] = {x1[0], x1[1], x1[2]};
            from[a] = x0[a] + s * w;
            to[a] = std::min(x0[a] + (s + 1) * w, x1[a]);
            for (std::int64_t z = from[2]; z <= to[2]; ++z)
              for (std::int64_t y = from[1]; y <= to[1]; ++y)
                for (std::int64_t x = from[0]; x <= to[0]; ++x) {
                  const float f = float(v.at(x, y, z));
                  ASSERT_LE(lo, f)
                      << "axis " << a << " slab " << s << " voxel " << x << "," << y << "," << z;
                  ASSERT_GE(hi, f)
                      << "axis " << a << " slab " << s << " voxel " << x << "," << y << "," << z;
                }
          }
      }
      // Blocks (leaves of 8 cells and more): at most 4 per axis of at least 4 cells, each
      // holding every voxel of its cells' corners.
      const int B = bvh.blockSize(), nB = bvh.blocksPerAxis();
      if (L < 8) {
        EXPECT_EQ(B, 0);
        EXPECT_EQ(nB, 0);
      } else {
        EXPECT_GE(B, 4);
        EXPECT_LE(nB, 4);
        EXPECT_GE(nB * B, L) << "the blocks cover the brick";
      }
      for (const BvhNode& n : bvh.nodes()) {
        if (n.child() != 0 || nB == 0) continue;
        const SlabRange* blocks = bvh.blocks(bvh.brickIndex(n));
        std::int64_t x0[3], x1[3], cells[3];
        for (int a = 0; a < 3; ++a) {
          x0[a] = std::int64_t(n.lo[a]) * L;
          x1[a] = std::min<std::int64_t>(x0[a] + L, v.dims()[a] - 1);
          cells[a] = std::max<std::int64_t>(x1[a] - x0[a], 1);
          EXPECT_EQ(bvh.brickBlocks(a, n.lo[a]), (cells[a] + B - 1) / B);
        }
        for (int bz = 0; bz < nB; ++bz)
          for (int by = 0; by < nB; ++by)
            for (int bx = 0; bx < nB; ++bx) {
              const SlabRange r = blocks[bx + nB * (by + nB * bz)];
              const int c[3] = {bx, by, bz};
              bool exists = true;
              std::int64_t from[3], to[3];
              for (int a = 0; a < 3; ++a) {
                exists = exists && c[a] * B < cells[a];
                from[a] = x0[a] + c[a] * B;
                to[a] = std::min(from[a] + B, x1[a]);
              }
              if (!exists) {
                EXPECT_GT(r.lo, r.hi) << "a block past the brick's cells is marked so";
                continue;
              }
              ASSERT_LE(r.lo, r.hi);
              const float lo = bvh.levelLow(r.lo), hi = bvh.levelHigh(r.hi);
              for (std::int64_t z = from[2]; z <= to[2]; ++z)
                for (std::int64_t y = from[1]; y <= to[1]; ++y)
                  for (std::int64_t x = from[0]; x <= to[0]; ++x) {
                    const float f = float(v.at(x, y, z));
                    ASSERT_LE(lo, f) << "block " << bx << "," << by << "," << bz;
                    ASSERT_GE(hi, f) << "block " << bx << "," << by << "," << bz;
                  }
            }
      }
      EXPECT_EQ(bvh.bytes() - bvh.nodeBytes(), std::size_t(bricks[0]) * bricks[1] * bricks[2] *
                                                   (3 * S + nB * nB * nB) * sizeof(SlabRange));
    }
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
  // The paper's figures for the tree: L = 8 an eighth of the volume, L = 4 about as much.
  EXPECT_LE(Bvh(v, 8).nodeBytes(), v.bytes() / 8);
  EXPECT_LE(Bvh(v, 4).bytes(), v.bytes() * 2);
  // The default leaf size, tree and slabs together.
  EXPECT_LE(Bvh(v, kDefaultLeafSize).bytes(), v.bytes() / 16);
}

TEST(Bvh, ItsSizeIsKnownBeforeItIsBuilt) {
  for (const Dims& d : {Dims{129, 129, 129}, Dims{50, 23, 31}, Dims{2, 1, 1}, Dims{300, 7, 1}})
    for (const int leaf : {1, 2, 4, 8, 16, 31, 64}) {
      const Volume v = generateVolume(ProceduralKind::Sphere, d, VoxelType::UInt8);
      EXPECT_EQ(Bvh::bytesFor(d, leaf), Bvh(v, leaf).bytes())
          << d[0] << "x" << d[1] << "x" << d[2] << " leaf " << leaf;
    }
}

TEST(Bvh, AProgressCallbackThatSaysStopCancelsTheBuild) {
  const Volume v = generateVolume(ProceduralKind::Sphere, {130, 130, 130}, VoxelType::UInt8);
  std::atomic<int> calls{0};
  try {
    Bvh bvh(v, 4, [&](double) {
      ++calls;
      return false;
    });
    ADD_FAILURE() << "the build was not cancelled";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "building the BVH was cancelled");
  }
  // Stopped early: far fewer reports than the build's 33 x 33 rows of bricks would give.
  EXPECT_GE(calls.load(), 1);
  EXPECT_LT(calls.load(), 33 * 33 / 4);
  // A callback that lets it run builds it whole.
  int ran = 0;
  const Bvh whole(v, 4, [&](double) {
    ++ran;
    return true;
  });
  EXPECT_GT(ran, 0);
  EXPECT_EQ(whole.leafCount(), std::size_t(33 * 33 * 33));
}

}  // namespace
}  // namespace voxplore
