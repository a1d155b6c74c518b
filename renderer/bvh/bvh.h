// The implicit min-max BVH over bricks of the volume (Knoll et al. 2011, Section 5.1).
//
// Leaves are bricks of L^3 cells; a leaf's [min, max] is taken over its L+1 voxels per axis,
// the trilinear stencil of every point inside it, so no transfer function can make a sample in
// a leaf leave that range. The tree is a median split of the brick grid on the axis of largest
// extent; split planes fall between bricks, so the two children of a node are separated by a
// plane and front-to-back order along that axis is exact. The BVH is data-only: it never
// depends on the transfer function and is built once per volume, in parallel. No leaf is
// dropped: the transfer function decides emptiness on the fly (render/tf_tables.h).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/volume.h"

namespace voxplore {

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

class Bvh {
 public:
  /// Builds the tree for `volume` with leaf bricks of `leafSize`^3 cells (2, 4, 8 or 16; any
  /// size from 1 to 64 works). Progress is reported as bricks are scanned.
  Bvh(const Volume& volume, int leafSize, const Progress& progress = {});

  const std::vector<BvhNode>& nodes() const { return nodes_; }
  int leafSize() const { return leaf_; }
  /// Bricks per axis.
  const std::array<int, 3>& bricks() const { return bricks_; }
  std::size_t leafCount() const { return leafCount_; }
  std::size_t bytes() const { return nodes_.size() * sizeof(BvhNode); }
  double buildMs() const { return buildMs_; }
  /// The voxel-index plane of brick boundary b on axis a: min(b * L, n - 1).
  float plane(int axis, int b) const {
    const std::int64_t p = std::int64_t(b) * leaf_;
    return float(p < maxIndex_[axis] ? p : maxIndex_[axis]);
  }
  std::int64_t maxIndex(int axis) const { return maxIndex_[axis]; }

 private:
  std::vector<BvhNode> nodes_;
  std::vector<float> brickMin_, brickMax_;
  std::array<int, 3> bricks_{1, 1, 1};
  std::array<std::int64_t, 3> maxIndex_{0, 0, 0};
  int leaf_ = 8;
  std::size_t leafCount_ = 0;
  double buildMs_ = 0.0;
};

}  // namespace voxplore
