#include "render/leaf_blocks.h"

#include <emmintrin.h>

namespace voxplore {

namespace {

/// Calls f(block, bit) for each block of the leaf's grid, blocks past the brick's cells too.
template <typename F>
void forEachBlock(const Bvh& bvh, const BvhNode& leaf, F f) {
  const int nB = bvh.blocksPerAxis();
  const SlabRange* blocks = bvh.blocks(bvh.brickIndex(leaf));
  const int nb[3] = {bvh.brickBlocks(0, leaf.lo[0]), bvh.brickBlocks(1, leaf.lo[1]),
                     bvh.brickBlocks(2, leaf.lo[2])};
  for (int z = 0; z < nb[2]; ++z)
    for (int y = 0; y < nb[1]; ++y)
      for (int x = 0; x < nb[0]; ++x) f(blocks[x + nB * (y + nB * z)], x + 4 * y + 16 * z);
}

}  // namespace

std::uint64_t blocksHolding(const Bvh& bvh, const BvhNode& leaf, float v, std::uint64_t all) {
  if (bvh.blocksPerAxis() == 0) return all;
  std::uint64_t mask = 0, grid = 0;
  forEachBlock(bvh, leaf, [&](const SlabRange& b, int bit) {
    grid |= std::uint64_t{1} << bit;
    if (b.lo > b.hi) return;  // (past the brick's cells)
    if (bvh.levelLow(b.lo) <= v && v <= bvh.levelHigh(b.hi)) mask |= std::uint64_t{1} << bit;
  });
  return mask == grid ? all : mask;
}

bool blockLevels(const Bvh& bvh, const BvhNode& leaf, bool mip, BlockLevels* out) {
  if (bvh.blocksPerAxis() == 0) return false;
  *out = BlockLevels{};
  forEachBlock(bvh, leaf, [&](const SlabRange& b, int bit) {
    out->all |= std::uint64_t{1} << bit;
    if (b.lo > b.hi) return;  // (past the brick's cells)
    out->real |= std::uint64_t{1} << bit;
    out->level[bit] = mip ? b.hi : std::uint8_t(255 - b.lo);
  });
  return true;
}

int beatLevel(const Bvh& bvh, bool mip, float held) {
  // Both level tables rise with the level: the least level past `held`, by bisection.
  int lo = 0, hi = 256;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (mip ? bvh.levelHigh(mid) > held : bvh.levelLow(mid) >= held)
      hi = mid;
    else
      lo = mid + 1;
  }
  return mip ? lo : 256 - lo;
}

std::uint64_t blocksAtLeast(const BlockLevels& levels, int at) {
  if (at > 255) return 0;
  // Entries at least `at`: max(entry, at) == entry, sixteen at a time.
  const __m128i t = _mm_set1_epi8(static_cast<char>(at));
  std::uint64_t mask = 0;
  for (int i = 0; i < 4; ++i) {
    const __m128i l = _mm_load_si128(reinterpret_cast<const __m128i*>(levels.level + 16 * i));
    const __m128i ge = _mm_cmpeq_epi8(_mm_max_epu8(l, t), l);
    mask |= std::uint64_t(std::uint32_t(_mm_movemask_epi8(ge)) & 0xffffu) << (16 * i);
  }
  return mask & levels.real;
}

}  // namespace voxplore
