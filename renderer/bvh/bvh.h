// The implicit min-max BVH over bricks of the volume (Knoll et al. 2011, Section 5.1).
//
// Leaves are bricks of L^3 cells; a leaf's [min, max] is taken over its L+1 voxels per axis,
// the trilinear stencil of every point inside it, so no transfer function can make a sample in
// a leaf leave that range. The tree is a median split of the brick grid on the axis of largest
// extent; split planes fall between bricks, so the two children of a node are separated by a
// plane and front-to-back order along that axis is exact. The BVH is data-only: it never
// depends on the transfer function and is built once per volume, in parallel. No leaf is
// dropped: the transfer function decides emptiness on the fly (render/tf_tables.h).
//
// Beside the tree, each leaf keeps the value ranges of its slabs: per axis, runs of
// slabWidth() cells across the whole brick. A transfer function that rules out a leaf's outer
// slabs shrinks the box its rays march (render/fast_renderer.cpp), so large leaves (few nodes
// to traverse) skip nearly as much empty space as small ones. Leaves of 8 cells and more also
// keep the ranges of their blocks (at most 4 per axis, 4 cells or more per edge): a ray's span
// in a leaf is trimmed to the blocks the transfer function leaves (kernels/march.h,
// LeafOccupancy), which catches the empty corners and edges a box cannot cut off.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/volume.h"

namespace voxplore {

/// The leaf size used unless one is asked for: on the MRI, 16 is the fastest of 2, 4, 8 and 16
/// (voxplore bench's leaf-size table), its leaf slabs skipping nearly what L = 4 skips.
inline constexpr int kDefaultLeafSize = 16;

/// One node: its box in brick indices [lo, hi) per axis, the value range, and its children at
/// child() and child() + 1 (0 for a leaf, since the root is node 0 and never a child), packed
/// with the split axis into 24 bytes.
struct BvhNode {
  std::uint16_t lo[3];
  std::uint16_t hi[3];
  float vmin, vmax;
  std::uint32_t packed;  ///< child << 2 | axis
  std::uint32_t child() const { return packed >> 2; }
  int axis() const { return static_cast<int>(packed & 3u); }
};
static_assert(sizeof(BvhNode) == 24);

/// A value range quantised outward to the 256 levels of Bvh::levelLow / levelHigh; lo > hi
/// marks a slab with no cells (past the end of a brick at the volume's far face).
struct SlabRange {
  std::uint8_t lo, hi;
};

/// Cells [lo, hi) per axis of a leaf brick, relative to its first cell; lo[0] == 255 when the
/// box is empty.
struct CellBox {
  std::uint8_t lo[3], hi[3];
  bool empty() const { return lo[0] == 255; }
};

class Bvh {
 public:
  /// Builds the tree for `volume` with leaf bricks of `leafSize`^3 cells (2, 4, 8 or 16; any
  /// size from 1 to 64 works). Progress is reported as bricks are scanned; a progress
  /// callback that returns false cancels the build, which throws Error. The callback is called
  /// from the build's worker threads, one at a time.
  Bvh(const Volume& volume, int leafSize, const Progress& progress = {});

  const std::vector<BvhNode>& nodes() const { return nodes_; }
  int leafSize() const { return leaf_; }
  /// Bricks per axis.
  const std::array<int, 3>& bricks() const { return bricks_; }
  std::size_t leafCount() const { return leafCount_; }
  /// All the BVH keeps: the node array and the slab and block tables (the bricks' ranges are
  /// freed once the tree holds them).
  std::size_t bytes() const {
    return nodeBytes() + (slabs_.size() + blocks_.size()) * sizeof(SlabRange);
  }
  /// What bytes() will be for a volume of `dims` with leaves of `leafSize` (before building
  /// it: the memory a volume will take); throws as the constructor does for a bad leaf size.
  static std::uint64_t bytesFor(const Dims& dims, int leafSize);
  /// The bricks (leaves) of the tree of a volume of `dims` with leaves of `leafSize`.
  static std::uint64_t bricksFor(const Dims& dims, int leafSize);
  std::size_t nodeBytes() const { return nodes_.size() * sizeof(BvhNode); }
  double buildMs() const { return buildMs_; }
  /// The voxel-index plane of brick boundary b on axis a: min(b * L, n - 1).
  float plane(int axis, int b) const {
    const std::int64_t p = std::int64_t(b) * leaf_;
    return float(p < maxIndex_[axis] ? p : maxIndex_[axis]);
  }
  std::int64_t maxIndex(int axis) const { return maxIndex_[axis]; }
  /// Cells of brick b on an axis: L, fewer in the last brick, and 1 on an axis of one voxel
  /// (a "cell" of no width, its corners all on plane 0).
  int brickCells(int axis, int b) const {
    const int c = static_cast<int>(plane(axis, b + 1)) - static_cast<int>(plane(axis, b));
    return c > 1 ? c : 1;
  }

  /// The brick of a leaf node, as an index x + bricks_x (y + bricks_y z).
  std::size_t brickIndex(const BvhNode& leaf) const {
    return leaf.lo[0] +
           std::size_t(bricks_[0]) * (leaf.lo[1] + std::size_t(bricks_[1]) * leaf.lo[2]);
  }
  /// Cells per slab, max(1, L / 8) rounded up, and slabs per axis of a brick (at most 8).
  int slabWidth() const { return slabWidth_; }
  int slabsPerAxis() const { return slabsPerAxis_; }
  /// The slabs of a brick: [axis * slabsPerAxis() + s] holds the range of every voxel of the
  /// brick's trilinear stencil whose index on `axis` lies in [s w, (s + 1) w] (brick-relative,
  /// w = slabWidth()): all the corners of the slab's cells.
  const SlabRange* slabs(std::size_t brick) const {
    return &slabs_[brick * 3 * std::size_t(slabsPerAxis_)];
  }
  /// Cells per block edge, max(4, L / 4) rounded up, and blocks per axis of a whole brick
  /// (at most 4); 0 and 0 for leaves below 8 cells, which have no blocks.
  int blockSize() const { return blockSize_; }
  int blocksPerAxis() const { return blocksPerAxis_; }
  /// The blocks of a brick: [x + n (y + n z)] (n = blocksPerAxis()) holds the range of every
  /// voxel of the brick's trilinear stencil whose indices lie in [s b, (s + 1) b] on each axis
  /// (brick-relative, s the block's index, b = blockSize()): all the corners of the block's
  /// cells; lo > hi past the brick's cells.
  const SlabRange* blocks(std::size_t brick) const {
    return &blocks_[brick * std::size_t(blocksPerAxis_ * blocksPerAxis_ * blocksPerAxis_)];
  }
  /// Blocks of brick b on an axis (fewer in the last brick).
  int brickBlocks(int axis, int b) const {
    return blockSize_ == 0 ? 0 : (brickCells(axis, b) + blockSize_ - 1) / blockSize_;
  }
  /// Conservative values of a quantised level: levelLow(l) <= every value quantised to l as a
  /// range's low end, levelHigh(l) >= every value quantised to l as a high end.
  float levelLow(int level) const { return levelLow_[std::size_t(level)]; }
  float levelHigh(int level) const { return levelHigh_[std::size_t(level)]; }
  /// All of levelLow (with `low`) or levelHigh, from level 0 up.
  const std::array<float, 256>& levelTable(bool low) const { return low ? levelLow_ : levelHigh_; }

 private:
  friend class BvhBuilder;  // the construction's steps (bvh.cpp)
  std::vector<BvhNode> nodes_;
  std::vector<float> brickMin_, brickMax_;
  std::vector<SlabRange> slabs_;
  std::vector<SlabRange> blocks_;
  std::array<float, 256> levelLow_{}, levelHigh_{};
  int slabWidth_ = 1, slabsPerAxis_ = 8;
  int blockSize_ = 0, blocksPerAxis_ = 0;
  std::array<int, 3> bricks_{1, 1, 1};
  std::array<std::int64_t, 3> maxIndex_{0, 0, 0};
  int leaf_ = 8;
  std::size_t leafCount_ = 0;
  double buildMs_ = 0.0;
};

}  // namespace voxplore
