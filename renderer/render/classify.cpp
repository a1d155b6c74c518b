#include "render/classify.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <bit>
#include <glm/geometric.hpp>
#include <limits>

namespace voxplore {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}  // namespace

double markedCells(const Bvh& bvh, const BvhNode& leaf, const CellBox& box,
                   std::uint64_t occupied) {
  if (occupied == TfTables::kAllBlocks) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::max(1, int(box.hi[a]) - int(box.lo[a]));
    return cells;
  }
  // The box's cells in each block row per axis, then the blocks marked.
  const int B = bvh.blockSize();
  int inside[3][4];
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 4; ++c) {
      const int lo = std::max(int(box.lo[a]), c * B);
      const int hi = std::min({int(box.hi[a]), (c + 1) * B, bvh.brickCells(a, leaf.lo[a])});
      inside[a][c] = std::max(0, hi - lo);
    }
  std::int64_t cells = 0;
  for (; occupied; occupied &= occupied - 1) {
    const int bit = std::countr_zero(occupied);
    cells += inside[0][bit & 3] * inside[1][(bit >> 2) & 3] * inside[2][bit >> 4];
  }
  return double(cells);
}

namespace {

/// One classification pass over the tree (classifyNodes), the tables and outputs it reads and
/// writes held as members.
class Classifier {
 public:
  /// `previous`: the bins' bits (binBits) the outputs were last classified with, empty when
  /// they hold nothing to keep.
  Classifier(const Bvh& bvh, const TfTables& t, std::vector<CellBox>& boxes,
             std::vector<std::uint64_t>& occupancy, std::vector<std::uint8_t>& classes,
             std::vector<NodeBox>& nodeBoxes, std::vector<double>& nodeCells,
             const std::vector<std::uint8_t>& previous)
      : bvh_(bvh),
        t_(t),
        nodes_(bvh.nodes()),
        boxes_(boxes),
        occupancy_(occupancy),
        classes_(classes),
        nodeBoxes_(nodeBoxes),
        nodeCells_(nodeCells) {
    incremental_ = previous.size() == std::size_t(TfTables::kBins) &&
                   classes.size() == nodes_.size() && nodeCells.size() == nodes_.size();
    if (incremental_) {
      const std::vector<std::uint8_t> now = binBits(t);
      for (int b = 0; b < TfTables::kBins; ++b)
        changedBefore_[std::size_t(b) + 1] =
            changedBefore_[std::size_t(b)] + (now[std::size_t(b)] != previous[std::size_t(b)]);
      // A slab's or block's range is quantised outward to the BVH's 256 levels, so it may
      // reach up to a level beyond its leaf's range: the test widens the range by two.
      margin_ = 2.0f * (bvh.levelHigh(255) - bvh.levelLow(0)) / 255.0f;
    }
    classes.resize(nodes_.size());
    nodeBoxes.resize(nodes_.size());
    nodeCells.resize(nodes_.size());
    const auto& bricks = bvh.bricks();
    boxes.resize(std::size_t(bricks[0]) * bricks[1] * bricks[2]);
    occupancy.resize(boxes.size());
    // Quantised levels to the TF's bins, rounding outward as TfTables::empty does.
    std::array<std::uint8_t, 256> binLow{}, binHigh{};
    for (int l = 0; l < 256; ++l) {
      binLow[std::size_t(l)] = std::uint8_t(t.bin(bvh.levelLow(l), TfTables::kBins));
      binHigh[std::size_t(l)] = std::uint8_t(t.bin(bvh.levelHigh(l), TfTables::kBins));
    }
    // lastEmpty_[l]: the highest level h with [l, h] empty (l - 1 when none): a range's
    // emptiness in one lookup. Non-decreasing in l (a part of an empty range is empty), so one
    // sweep finds them all.
    for (int l = 0, h = -1; l < 256; ++l) {
      h = std::max(h, l - 1);
      while (h < 255 && t.emptyBins(binLow[std::size_t(l)], binHigh[std::size_t(h + 1)])) ++h;
      lastEmpty_[std::size_t(l)] = h;
    }
  }

  void run() {
    if (!nodes_.empty()) classify(0, 0, incremental_);
  }

 private:
  /// Whether node n's classification (and that of every node below it) can differ from the
  /// one kept: its range, widened as the quantised ranges below it may reach, meets a bin
  /// whose bits changed.
  bool changed(const BvhNode& n) const {
    const int lo = t_.bin(n.vmin - margin_, TfTables::kBins);
    const int hi = t_.bin(n.vmax + margin_, TfTables::kBins);
    return changedBefore_[std::size_t(hi) + 1] != changedBefore_[std::size_t(lo)];
  }

  bool emptySlab(SlabRange r) const { return r.lo > r.hi || r.hi <= lastEmpty_[r.lo]; }

  /// The box of a leaf's cells outside its empty slabs, and its occupied blocks (their box
  /// shrinks it further); no occupied block leaves the box empty.
  void leafBox(const BvhNode& n, CellBox& box, std::uint64_t& occupied) const {
    const int S = bvh_.slabsPerAxis(), w = bvh_.slabWidth();
    const std::size_t brick = bvh_.brickIndex(n);
    const SlabRange* slabs = bvh_.slabs(brick);
    occupied = TfTables::kAllBlocks;
    for (int a = 0; a < 3; ++a) {
      const SlabRange* axis = slabs + a * S;
      int first = 0, last = S - 1;
      while (first < S && emptySlab(axis[first])) ++first;
      while (last >= first && emptySlab(axis[last])) --last;
      if (first > last) {
        box.lo[0] = 255;
        return;
      }
      box.lo[a] = std::uint8_t(first * w);
      box.hi[a] = std::uint8_t(std::min((last + 1) * w, bvh_.brickCells(a, n.lo[a])));
    }
    if (bvh_.blocksPerAxis() == 0) return;
    const std::uint64_t mask = occupiedBlocks(n);
    if (mask == 0) {
      box.lo[0] = 255;
      return;
    }
    shrinkToBlocks(n, mask, box);
    if (box.empty()) return;
    // The blocks the box meets; when all of them are marked the walk could trim nothing.
    const int B = bvh_.blockSize();
    std::uint64_t inBox = 0;
    for (int z = box.lo[2] / B; z <= (box.hi[2] - 1) / B; ++z)
      for (int y = box.lo[1] / B; y <= (box.hi[1] - 1) / B; ++y)
        for (int x = box.lo[0] / B; x <= (box.hi[0] - 1) / B; ++x)
          inBox |= std::uint64_t{1} << (x + 4 * y + 16 * z);
    occupied = (mask & inBox) == inBox ? TfTables::kAllBlocks : mask;
  }

  /// Bit x + 4 y + 16 z for each block (x, y, z) of the leaf that is not empty.
  std::uint64_t occupiedBlocks(const BvhNode& n) const {
    const int nB = bvh_.blocksPerAxis();
    const SlabRange* blocks = bvh_.blocks(bvh_.brickIndex(n));
    const int nb[3] = {bvh_.brickBlocks(0, n.lo[0]), bvh_.brickBlocks(1, n.lo[1]),
                       bvh_.brickBlocks(2, n.lo[2])};
    std::uint64_t mask = 0;
    for (int z = 0; z < nb[2]; ++z)
      for (int y = 0; y < nb[1]; ++y) {
        const SlabRange* row = blocks + nB * (y + nB * z);
        const int shift = 4 * y + 16 * z;
        for (int x = 0; x < nb[0]; ++x)
          if (!emptySlab(row[x])) mask |= std::uint64_t{1} << (x + shift);
      }
    return mask;
  }

  /// Shrinks a leaf's box to the box of its marked blocks (empty, lo[0] = 255, when they do
  /// not meet it).
  void shrinkToBlocks(const BvhNode& n, std::uint64_t mask, CellBox& box) const {
    const int B = bvh_.blockSize();
    // The marked blocks' box: bit c of used[a] set when a marked block has index c on axis a,
    // the mask folded onto each axis (its four 16-bit z planes ORed give (x, y), whose four
    // 4-bit rows ORed give x).
    const std::uint64_t xy = (mask | mask >> 16 | mask >> 32 | mask >> 48) & 0xffff;
    std::uint64_t used[3] = {(xy | xy >> 4 | xy >> 8 | xy >> 12) & 0xf, 0, 0};
    for (int c = 0; c < 4; ++c) {
      used[1] |= std::uint64_t(((xy >> (4 * c)) & 0xf) != 0) << c;
      used[2] |= std::uint64_t(((mask >> (16 * c)) & 0xffff) != 0) << c;
    }
    for (int a = 0; a < 3; ++a) {
      const int lo = std::countr_zero(used[a]), hi = std::bit_width(used[a]) - 1;
      box.lo[a] = std::max(box.lo[a], std::uint8_t(lo * B));
      box.hi[a] =
          std::min(box.hi[a], std::uint8_t(std::min((hi + 1) * B, bvh_.brickCells(a, n.lo[a]))));
      if (box.lo[a] >= box.hi[a]) {
        box.lo[0] = 255;
        return;
      }
    }
  }

  /// The box of a leaf whose opacity is above 0 all over its range: the whole brick.
  void wholeBrick(const BvhNode& n, CellBox& box, std::uint64_t& occupied) const {
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = 0;
      box.hi[a] = std::uint8_t(bvh_.brickCells(a, n.lo[a]));
    }
    occupied = TfTables::kAllBlocks;
  }

  double cellsOf(const BvhNode& n) const {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a)
      cells *= std::max(1.0f, bvh_.plane(a, n.hi[a]) - bvh_.plane(a, n.lo[a]));
    return cells;
  }

  /// Below a full node every node is full (its range is a part of the node's) and so dense,
  /// and every leaf's box is its whole brick: no range or slab need be looked at.
  void fill(std::uint32_t i) {
    const BvhNode& n = nodes_[i];
    nodeCells_[i] = cellsOf(n);
    for (int a = 0; a < 3; ++a) {
      nodeBoxes_[i].lo[a] = bvh_.plane(a, n.lo[a]);
      nodeBoxes_[i].hi[a] = bvh_.plane(a, n.hi[a]);
    }
    if (n.child() == 0) {
      classes_[i] = TfTables::kNodeFull;
      const std::size_t brick = bvh_.brickIndex(n);
      wholeBrick(n, boxes_[brick], occupancy_[brick]);
      return;
    }
    classes_[i] = TfTables::kNodeFull | TfTables::kNodeDense;
    fill(n.child());
    fill(n.child() + 1);
  }

  /// A leaf's class from its box (empty when its slabs and blocks rule out every cell); its
  /// node box; returns the cells its rays march.
  double classifyLeaf(std::uint32_t i, bool full, bool* empty) {
    const BvhNode& n = nodes_[i];
    const std::size_t brick = bvh_.brickIndex(n);
    CellBox& box = boxes_[brick];
    if (full) {
      wholeBrick(n, box, occupancy_[brick]);
    } else {
      leafBox(n, box, occupancy_[brick]);
    }
    *empty = box.empty();
    for (int a = 0; a < 3; ++a) {
      nodeBoxes_[i].lo[a] = *empty ? kInf : bvh_.plane(a, n.lo[a]) + float(box.lo[a]);
      nodeBoxes_[i].hi[a] = *empty ? -kInf : bvh_.plane(a, n.lo[a]) + float(box.hi[a]);
    }
    return *empty ? 0.0 : markedCells(bvh_, n, box, occupancy_[brick]);
  }

  /// Depth first, children before their parent, the two subtrees of each node of the top
  /// kParallelDepth levels in parallel; a node empty by its range ends the descent (no
  /// traversal reads below it). Returns the cells inside the boxes of the leaves under node i
  /// (kept in nodeCells). `kept`: node i's outputs are those of the last classification (it
  /// was reachable then), so when no bin of its range changed they stand, with all below.
  double classify(std::uint32_t i, int depth, bool kept) {
    const BvhNode& n = nodes_[i];
    if (kept && !changed(n)) return nodeCells_[i];
    // Below a node that was empty nothing was classified last time.
    const bool keptBelow = kept && !(classes_[i] & TfTables::kNodeEmpty);
    const double boxed = classifyNode(i, depth, keptBelow);
    nodeCells_[i] = boxed;
    return boxed;
  }

  double classifyNode(std::uint32_t i, int depth, bool keptBelow) {
    const BvhNode& n = nodes_[i];
    const bool full = t_.full(n.vmin, n.vmax);
    bool empty = t_.empty(n.vmin, n.vmax), dense = false;
    double boxed = 0.0;
    if (empty) {
      // Nothing below is read, nothing below is classified.
    } else if (full && depth >= kParallelDepth) {
      // (Nearer the root a full node still splits, so its subtrees fill in parallel.)
      fill(i);
      return cellsOf(n);
    } else if (n.child() == 0) {
      boxed = classifyLeaf(i, full, &empty);
    } else {
      const std::uint32_t c = n.child();
      double b0 = 0.0, b1 = 0.0;
      if (depth < kParallelDepth) {
        tbb::parallel_invoke([&] { b0 = classify(c, depth + 1, keptBelow); },
                             [&] { b1 = classify(c + 1, depth + 1, keptBelow); });
      } else {
        b0 = classify(c, depth + 1, keptBelow);
        b1 = classify(c + 1, depth + 1, keptBelow);
      }
      boxed = b0 + b1;
      empty = classes_[c] & classes_[c + 1] & TfTables::kNodeEmpty;
      NodeBox& b = nodeBoxes_[i];
      for (int a = 0; a < 3; ++a) {
        b.lo[a] = kInf;
        b.hi[a] = -kInf;
        for (std::uint32_t ch : {c, c + 1}) {
          if (classes_[ch] & TfTables::kNodeEmpty) continue;
          b.lo[a] = std::min(b.lo[a], nodeBoxes_[ch].lo[a]);
          b.hi[a] = std::max(b.hi[a], nodeBoxes_[ch].hi[a]);
        }
      }
      dense = !empty && boxed >= TfTables::kDenseFraction * cellsOf(n);
      if (empty) boxed = 0.0;
    }
    classes_[i] =
        std::uint8_t((empty ? TfTables::kNodeEmpty : 0) | (full ? TfTables::kNodeFull : 0) |
                     (dense ? TfTables::kNodeDense : 0));
    return boxed;
  }

  static constexpr int kParallelDepth = 6;
  const Bvh& bvh_;
  const TfTables& t_;
  const std::vector<BvhNode>& nodes_;
  std::vector<CellBox>& boxes_;
  std::vector<std::uint64_t>& occupancy_;
  std::vector<std::uint8_t>& classes_;
  std::vector<NodeBox>& nodeBoxes_;
  std::vector<double>& nodeCells_;
  std::array<int, 256> lastEmpty_{};
  bool incremental_ = false;
  std::array<std::int32_t, TfTables::kBins + 1> changedBefore_{};
  float margin_ = 0.0f;
};

}  // namespace

std::vector<std::uint8_t> binBits(const TfTables& t) {
  std::vector<std::uint8_t> bits(std::size_t(TfTables::kBins));
  for (std::size_t b = 0; b < bits.size(); ++b)
    bits[b] = std::uint8_t((t.positiveBefore[b + 1] != t.positiveBefore[b] ? 1 : 0) |
                           (t.fullBefore[b + 1] != t.fullBefore[b] ? 2 : 0));
  return bits;
}

void classifyNodes(const Bvh& bvh, const TfTables& t, std::vector<CellBox>& boxes,
                   std::vector<std::uint64_t>& occupancy, std::vector<std::uint8_t>& classes,
                   std::vector<NodeBox>& nodeBoxes) {
  std::vector<double> cells;
  Classifier(bvh, t, boxes, occupancy, classes, nodeBoxes, cells, {}).run();
}

void reclassifyNodes(const Bvh& bvh, TfTables& t, std::vector<CellBox>& boxes) {
  Classifier(bvh, t, boxes, t.leafOccupancy, t.nodeClass, t.nodeBox, t.nodeCells, t.classifiedBins)
      .run();
  t.classifiedBins = binBits(t);
}

std::vector<std::uint8_t> clipNodeClasses(const Bvh& bvh, const Volume& volume,
                                          const std::vector<std::uint8_t>& classes,
                                          const Clip& clip) {
  std::vector<std::uint8_t> out = classes;
  const auto& nodes = bvh.nodes();
  const glm::dvec3 origin = volume.origin(), spacing = volume.spacing();
  // Far above the rounding of a sample's position (single precision along the ray), far below
  // a voxel.
  const double margin = 1e-4 * glm::length(volume.boxMax() - volume.boxMin()) + 1e-30;
  std::vector<std::uint32_t> stack{0};
  while (!stack.empty()) {
    const std::uint32_t i = stack.back();
    stack.pop_back();
    if (out[i] & TfTables::kNodeEmpty) continue;  // (nothing below is read)
    const BvhNode& n = nodes[i];
    glm::dvec3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = origin[a] + double(bvh.plane(a, n.lo[a])) * spacing[a];
      hi[a] = origin[a] + double(bvh.plane(a, n.hi[a])) * spacing[a];
    }
    const ClipSide side = classifyBox(clip, lo, hi, margin);
    if (side == ClipSide::Outside)
      out[i] |= TfTables::kNodeEmpty;
    else if (side == ClipSide::Straddles && n.child() != 0) {
      stack.push_back(n.child());
      stack.push_back(n.child() + 1);
    }
  }
  return out;
}

std::vector<std::uint8_t> projectionNodeClasses(const Bvh& bvh, RenderMode mode, double threshold) {
  const auto& nodes = bvh.nodes();
  std::vector<std::uint8_t> out(nodes.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const double lo = nodes[i].vmin, hi = nodes[i].vmax;
    const bool skip = mode == RenderMode::Mip     ? hi <= threshold
                      : mode == RenderMode::MinIp ? lo >= threshold
                      : mode == RenderMode::Iso   ? !(lo <= threshold && threshold <= hi)
                                                  : false;
    if (skip) out[i] = TfTables::kNodeEmpty;
  }
  return out;
}

}  // namespace voxplore
