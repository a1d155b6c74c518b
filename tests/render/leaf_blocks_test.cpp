// What a leaf's blocks say to the projection modes and the isosurface (render/leaf_blocks.h),
// against the definitions read block by block off Bvh::blocks: the vector paths for leaves with
// the whole 4 x 4 x 4 grid and the loop for the others must give the same bits and levels.
#include "render/leaf_blocks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "procedural/procedural.h"

namespace voxplore {
namespace {

/// Calls f(block range, bit) for each block of the leaf's grid, as the definitions number them.
template <typename F>
void eachBlock(const Bvh& bvh, const BvhNode& leaf, F f) {
  const int nB = bvh.blocksPerAxis();
  const SlabRange* blocks = bvh.blocks(bvh.brickIndex(leaf));
  for (int z = 0; z < bvh.brickBlocks(2, leaf.lo[2]); ++z)
    for (int y = 0; y < bvh.brickBlocks(1, leaf.lo[1]); ++y)
      for (int x = 0; x < bvh.brickBlocks(0, leaf.lo[0]); ++x)
        f(blocks[x + nB * (y + nB * z)], x + 4 * y + 16 * z);
}

/// The values the tests probe: every level's two ends and the floats beside them, the levels'
/// outside and random values between.
std::vector<float> probes(const Bvh& bvh, std::mt19937& rng) {
  std::vector<float> v;
  for (int l = 0; l < 256; ++l)
    for (float x : {bvh.levelLow(l), bvh.levelHigh(l)}) {
      v.push_back(x);
      v.push_back(std::nextafter(x, -std::numeric_limits<float>::infinity()));
      v.push_back(std::nextafter(x, std::numeric_limits<float>::infinity()));
    }
  v.push_back(-std::numeric_limits<float>::infinity());
  v.push_back(std::numeric_limits<float>::infinity());
  std::uniform_real_distribution<float> u(bvh.levelLow(0) - 1, bvh.levelHigh(255) + 1);
  for (int i = 0; i < 200; ++i) v.push_back(u(rng));
  return v;
}

TEST(LeafBlocks, EveryLeafsBlocksMatchTheirDefinitions) {
  std::mt19937 rng(31);
  // 37 x 29 x 22 cells: leaves of 16 with whole grids and leaves cut short on each axis.
  for (VoxelType type : {VoxelType::UInt8, VoxelType::Float32}) {
    const Volume vol = generateVolume(ProceduralKind::Turbulence, {38, 30, 23}, type, 9);
    const Bvh bvh(vol, 16);
    ASSERT_EQ(bvh.blocksPerAxis(), 4);
    const std::vector<float> values = probes(bvh, rng);
    int fullLeaves = 0, partLeaves = 0;
    for (const BvhNode& n : bvh.nodes()) {
      if (n.child() != 0) continue;
      std::uint64_t grid = 0;
      eachBlock(bvh, n, [&](const SlabRange&, int bit) { grid |= std::uint64_t{1} << bit; });
      ++(grid == ~std::uint64_t{0} ? fullLeaves : partLeaves);
      const std::string where = std::string(voxelTypeName(type)) + " leaf at " +
                                std::to_string(n.lo[0]) + "," + std::to_string(n.lo[1]) + "," +
                                std::to_string(n.lo[2]);
      for (float v : values) {
        // A block holds v when levelLow(lo) <= v <= levelHigh(hi).
        std::uint64_t holding = 0;
        eachBlock(bvh, n, [&](const SlabRange& b, int bit) {
          if (b.lo <= b.hi && bvh.levelLow(b.lo) <= v && v <= bvh.levelHigh(b.hi))
            holding |= std::uint64_t{1} << bit;
        });
        const std::uint64_t all = 0xa5a5;  // (a value no mask of a whole grid can be)
        EXPECT_EQ(blocksHolding(bvh, n, v, all), holding == grid ? all : holding)
            << where << ", v " << v;
      }
      for (bool mip : {true, false}) {
        BlockLevels got;
        ASSERT_TRUE(blockLevels(bvh, n, mip, &got));
        std::uint64_t real = 0;
        eachBlock(bvh, n, [&](const SlabRange& b, int bit) {
          if (b.lo > b.hi) return;
          real |= std::uint64_t{1} << bit;
          EXPECT_EQ(int(got.level[bit]), mip ? int(b.hi) : 255 - int(b.lo)) << where;
        });
        EXPECT_EQ(got.all, grid) << where;
        EXPECT_EQ(got.real, real) << where;
      }
    }
    EXPECT_GT(fullLeaves, 0);
    EXPECT_GT(partLeaves, 0);
    for (float held : values) {
      // MIP: the least level whose high value is above held; MinIP: 256 minus the least whose
      // low value is at least held (256 when none).
      int high = 0, low = 0;
      while (high < 256 && !(bvh.levelHigh(high) > held)) ++high;
      while (low < 256 && !(bvh.levelLow(low) >= held)) ++low;
      EXPECT_EQ(beatLevel(bvh, true, held), high) << "held " << held;
      EXPECT_EQ(beatLevel(bvh, false, held), 256 - low) << "held " << held;
    }
  }
}

}  // namespace
}  // namespace voxplore
