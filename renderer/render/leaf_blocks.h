// What a BVH leaf's blocks (Bvh::blocks: 4 x 4 x 4 per leaf at most, their value ranges
// quantised to 256 levels) say to the projection modes and the isosurface
// (docs/rendering-model.md, sections 10 and 11): which blocks hold an isovalue, and which can
// beat what a MIP or MinIP ray holds. Bits are x + 4 y + 16 z of the block in its leaf.
#pragma once

#include <cstdint>

#include "bvh/bvh.h"

namespace voxplore {

/// The bits of the leaf's blocks whose range holds v, `all` when every block does or the leaf
/// has no blocks.
std::uint64_t blocksHolding(const Bvh& bvh, const BvhNode& leaf, float v, std::uint64_t all);

/// A leaf's blocks as MIP (their high levels) or MinIP (255 minus their low levels) rank them:
/// a block can beat a ray exactly when its entry is at least the ray's beatLevel.
struct BlockLevels {
  alignas(16) std::uint8_t level[64];
  std::uint64_t real = 0;  ///< the blocks with cells
  std::uint64_t all = 0;   ///< every block of the leaf's grid
};
/// False when the BVH has no blocks.
bool blockLevels(const Bvh& bvh, const BvhNode& leaf, bool mip, BlockLevels* out);

/// The least BlockLevels entry that can beat `held` (a ray's maximum for MIP, its minimum for
/// MinIP), 256 when none can: MIP, the least high level whose value is above it; MinIP, 256
/// minus the least low level whose value is at least it.
int beatLevel(const Bvh& bvh, bool mip, float held);

/// The blocks whose entry is at least `at` (none when at > 255).
std::uint64_t blocksAtLeast(const BlockLevels& levels, int at);

}  // namespace voxplore
