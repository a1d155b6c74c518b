#include "render/leaf_blocks.h"

#include <emmintrin.h>

#include <algorithm>
#include <array>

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

/// True when the leaf's brick has the whole 4 x 4 x 4 grid of blocks: its blocks then lie in
/// Bvh::blocks in the order of their bits (x + 4 y + 16 z), so sixteen at a time take a few
/// vector operations instead of a loop over the grid.
bool fullGrid(const Bvh& bvh, const BvhNode& leaf) {
  return bvh.blocksPerAxis() == 4 && bvh.brickBlocks(0, leaf.lo[0]) == 4 &&
         bvh.brickBlocks(1, leaf.lo[1]) == 4 && bvh.brickBlocks(2, leaf.lo[2]) == 4;
}

/// Blocks 16 q .. 16 q + 15 of a full grid: their low and high levels, sixteen bytes each.
void levelsOf(const SlabRange* blocks, int q, __m128i* lo, __m128i* hi) {
  static_assert(sizeof(SlabRange) == 2, "blocks are (lo, hi) byte pairs");
  const auto* bytes = reinterpret_cast<const __m128i*>(blocks + 16 * q);
  const __m128i a = _mm_loadu_si128(bytes), b = _mm_loadu_si128(bytes + 1);
  const __m128i low = _mm_set1_epi16(0x00ff);
  *lo = _mm_packus_epi16(_mm_and_si128(a, low), _mm_and_si128(b, low));
  *hi = _mm_packus_epi16(_mm_srli_epi16(a, 8), _mm_srli_epi16(b, 8));
}

/// The bits of the sixteen bytes where x <= y (unsigned).
std::uint64_t lessEqual(__m128i x, __m128i y) {
  return std::uint64_t(std::uint32_t(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(x, y), y))));
}

/// The number of entries of a non-decreasing table of 256 that are at most v (kStrict: below
/// v): the first guessed from the end points, as the levels are evenly spaced values rounded
/// outward, then stepped to the exact count.
template <bool kStrict>
int countUpTo(const std::array<float, 256>& table, float v) {
  auto in = [&](int l) { return kStrict ? table[std::size_t(l)] < v : table[std::size_t(l)] <= v; };
  if (!in(0)) return 0;
  if (in(255)) return 256;
  const float first = table[0], span = table[255] - first;
  int n = std::clamp(static_cast<int>((v - first) / span * 255.0f), 1, 255);
  while (n > 1 && !in(n - 1)) --n;
  while (n < 256 && in(n)) ++n;
  return n;
}

}  // namespace

std::uint64_t blocksHolding(const Bvh& bvh, const BvhNode& leaf, float v, std::uint64_t all) {
  if (bvh.blocksPerAxis() == 0) return all;
  if (fullGrid(bvh, leaf)) {
    // levelLow(lo) <= v <= levelHigh(hi) and lo <= hi: lo below the count of low levels at
    // most v, hi at or past the count of high levels below it (both tables rise).
    const int low = countUpTo<false>(bvh.levelTable(true), v);
    const int high = countUpTo<true>(bvh.levelTable(false), v);
    if (low == 0 || high == 256) return 0;
    const __m128i loMax = _mm_set1_epi8(static_cast<char>(low - 1));
    const __m128i hiMin = _mm_set1_epi8(static_cast<char>(high));
    std::uint64_t mask = 0;
    for (int q = 0; q < 4; ++q) {
      __m128i lo, hi;
      levelsOf(bvh.blocks(bvh.brickIndex(leaf)), q, &lo, &hi);
      mask |= (lessEqual(lo, loMax) & lessEqual(hiMin, hi) & lessEqual(lo, hi)) << (16 * q);
    }
    return mask == ~std::uint64_t{0} ? all : mask;
  }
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
  if (fullGrid(bvh, leaf)) {
    out->all = ~std::uint64_t{0};
    out->real = 0;
    for (int q = 0; q < 4; ++q) {
      __m128i lo, hi;
      levelsOf(bvh.blocks(bvh.brickIndex(leaf)), q, &lo, &hi);
      const __m128i real = _mm_cmpeq_epi8(_mm_max_epu8(lo, hi), hi);
      // 255 - lo is lo's complement; a block without cells (lo > hi) gets 0, as below.
      const __m128i level = mip ? hi : _mm_xor_si128(lo, _mm_set1_epi8(-1));
      _mm_store_si128(reinterpret_cast<__m128i*>(out->level + 16 * q), _mm_and_si128(level, real));
      out->real |= std::uint64_t(std::uint32_t(_mm_movemask_epi8(real))) << (16 * q);
    }
    return true;
  }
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
  // Both level tables rise with the level: the least level past `held` is the count of those
  // not past it.
  return mip ? countUpTo<false>(bvh.levelTable(false), held)
             : 256 - countUpTo<true>(bvh.levelTable(true), held);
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
