#include "bvh/bvh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <type_traits>

#include "core/error.h"
#include "core/timing.h"

namespace voxplore {

/// The construction of a Bvh in its steps: the brick grid and its tables' sizes, the 256
/// levels ranges are quantised to, the scan of every brick's voxels (its range, its slabs' and
/// blocks' ranges), and the tree over the bricks.
class BvhBuilder {
 public:
  BvhBuilder(Bvh& bvh, const Volume& volume) : b_(bvh), volume_(volume) {}

  /// Bricks per axis and the slab and block tables' sizes.
  void layout(int leafSize) {
    if (leafSize < 1 || leafSize > 64) fail("leaf size = ", leafSize, ", must be 1 to 64");
    const Dims& d = volume_.dims();
    for (int a = 0; a < 3; ++a) {
      b_.maxIndex_[a] = d[a] - 1;
      const std::int64_t cells = std::max<std::int64_t>(d[a] - 1, 1);
      const std::int64_t n = (cells + leafSize - 1) / leafSize;
      // (So the tree has at most 3 x 16 levels below its root: traversal's stack holds them.)
      if (n > 65535)
        fail("volume too large for leaf size ", leafSize, " (", n, " bricks on an axis)");
      b_.bricks_[a] = static_cast<int>(n);
    }
    const std::size_t nb = brickCount();
    b_.brickMin_.resize(nb);
    b_.brickMax_.resize(nb);
    b_.slabWidth_ = std::max(1, (leafSize + 7) / 8);
    b_.slabsPerAxis_ = (leafSize + b_.slabWidth_ - 1) / b_.slabWidth_;
    b_.slabs_.resize(nb * 3 * std::size_t(b_.slabsPerAxis_));
    if (leafSize >= 8) {
      b_.blockSize_ = std::max(4, (leafSize + 3) / 4);
      b_.blocksPerAxis_ = (leafSize + b_.blockSize_ - 1) / b_.blockSize_;
      b_.blocks_.resize(nb *
                        std::size_t(b_.blocksPerAxis_ * b_.blocksPerAxis_ * b_.blocksPerAxis_));
    }
  }

  /// 256 levels over the volume's range, each bracketed by a float at or below it and one at
  /// or above it, so a range quantised outward and read back never shrinks.
  void levels() {
    vmin_ = volume_.minValue();
    span_ = volume_.maxValue() - volume_.minValue();
    auto down = [](double d) {
      const float f = static_cast<float>(d);
      return double(f) > d ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
    };
    auto up = [](double d) {
      const float f = static_cast<float>(d);
      return double(f) < d ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
    };
    for (int l = 0; l < 256; ++l) {
      const double v = l == 255 ? volume_.maxValue() : vmin_ + span_ * l / 255.0;
      b_.levelLow_[std::size_t(l)] = down(v);
      b_.levelHigh_[std::size_t(l)] = up(v);
    }
    // Integer voxels take at most 65536 values: each value's levels, looked up instead of
    // worked out for every slab and block (the same levels quantise gives).
    dispatchVoxelType(volume_.type(), [&](auto* tag) {
      using T = std::remove_pointer_t<decltype(tag)>;
      if constexpr (std::is_integral_v<T>) {
        const std::size_t values = std::size_t{1} << (8 * sizeof(T));
        lowLevel_.resize(values);
        highLevel_.resize(values);
        for (std::size_t i = 0; i < values; ++i) {
          const float v = float(std::int64_t(i) + std::numeric_limits<T>::min());
          const SlabRange r = quantise(v, v);
          lowLevel_[i] = r.lo;
          highLevel_[i] = r.hi;
        }
      }
    });
  }

  /// quantise of a range of voxel values of type A (the scan's ranges): by table for integers.
  template <typename A>
  SlabRange quantiseValues(A lo, A hi) const {
    if constexpr (std::is_integral_v<A>) {
      constexpr std::int64_t kMin = std::numeric_limits<A>::min();
      return SlabRange{lowLevel_[std::size_t(std::int64_t(lo) - kMin)],
                       highLevel_[std::size_t(std::int64_t(hi) - kMin)]};
    } else {
      return quantise(lo, hi);
    }
  }

  /// Every brick's range over its L+1 voxels per axis (the trilinear stencil), its slabs' and
  /// blocks' ranges, in parallel over brick rows. A progress callback that returns false stops
  /// the scan (the rows not yet begun are skipped) and throws Error. The callback is called by
  /// one thread at a time, so it need not be thread-safe itself.
  void scanBricks(const Progress& progress) {
    std::atomic<std::int64_t> rowsDone{0};
    std::atomic<bool> cancelled{false};
    std::mutex reporting;
    const std::int64_t rows = std::int64_t(b_.bricks_[1]) * b_.bricks_[2];
    dispatchVoxelType(volume_.type(), [&](auto* tag) {
      using T = std::remove_pointer_t<decltype(tag)>;
      tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, rows),
                        [&](const tbb::blocked_range<std::int64_t>& r) {
                          if (cancelled.load(std::memory_order_relaxed)) return;
                          BrickScan<T> scan(*this);
                          for (std::int64_t row = r.begin(); row < r.end(); ++row)
                            for (std::int64_t bx = 0; bx < b_.bricks_[0]; ++bx) scan.brick(bx, row);
                          const std::int64_t done = rowsDone += r.size();
                          if (!progress) return;
                          const std::lock_guard lock(reporting);
                          if (!progress(double(done) / double(rows))) cancelled = true;
                        });
    });
    if (cancelled) fail("building the BVH was cancelled");
  }

  /// The tree: a top-down median split of the brick grid, children adjacent, root at 0.
  void tree();

 private:
  std::size_t brickCount() const {
    return std::size_t(b_.bricks_[0]) * b_.bricks_[1] * b_.bricks_[2];
  }

  /// A range in the levels, rounded outward (levelLow(lo) <= lo, levelHigh(hi) >= hi).
  SlabRange quantise(float lo, float hi) const {
    if (!(span_ > 0)) return SlabRange{0, 0};
    int l = std::clamp(static_cast<int>(std::floor((double(lo) - vmin_) / span_ * 255.0)), 0, 255);
    int h = std::clamp(static_cast<int>(std::ceil((double(hi) - vmin_) / span_ * 255.0)), 0, 255);
    while (l > 0 && b_.levelLow_[std::size_t(l)] > lo) --l;
    while (h < 255 && b_.levelHigh_[std::size_t(h)] < hi) ++h;
    return SlabRange{std::uint8_t(l), std::uint8_t(h)};
  }

  /// One thread's scan of bricks, its working ranges reused brick after brick: per axis the
  /// range of each voxel plane of the brick, from which its range and slabs follow, and per
  /// block row and column (y, z blocks) the range of each x plane's voxels in it, from which
  /// the blocks follow. Ranges are kept in the voxels' own type for integers (no conversion per
  /// voxel; the same values, converted once), in float for floats (std::min and std::max leave
  /// NaNs out).
  template <typename T>
  class BrickScan {
   public:
    explicit BrickScan(const BvhBuilder& builder)
        : B_(builder), b_(builder.b_), voxels_(builder.volume_.as<T>()) {}

    void brick(std::int64_t bx, std::int64_t row) {
      const std::int64_t by = row % b_.bricks_[1], bz = row / b_.bricks_[1];
      const std::int64_t L = b_.leaf_;
      x0_ = bx * L;
      y0_ = by * L;
      z0_ = bz * L;
      ext_[0] = std::min(x0_ + L, b_.maxIndex_[0]) - x0_;
      ext_[1] = std::min(y0_ + L, b_.maxIndex_[1]) - y0_;
      ext_[2] = std::min(z0_ + L, b_.maxIndex_[2]) - z0_;
      cells_[0] = b_.brickCells(0, int(bx));
      cells_[1] = b_.brickCells(1, int(by));
      cells_[2] = b_.brickCells(2, int(bz));
      read();
      const std::size_t i = std::size_t(bx + b_.bricks_[0] * row);
      b_.brickMin_[i] =
          static_cast<float>(*std::min_element(planeLo_[2], planeLo_[2] + ext_[2] + 1));
      b_.brickMax_[i] =
          static_cast<float>(*std::max_element(planeHi_[2], planeHi_[2] + ext_[2] + 1));
      slabs(i);
      if (b_.blocksPerAxis_ > 0) blocks(i);
    }

   private:
    using A = std::conditional_t<std::is_integral_v<T>, T, float>;
    static constexpr A kTop =
        std::is_integral_v<T> ? std::numeric_limits<A>::max() : std::numeric_limits<A>::infinity();
    static constexpr A kBottom = std::is_integral_v<T> ? std::numeric_limits<A>::lowest()
                                                       : -std::numeric_limits<A>::infinity();

    /// The brick's voxels into the planes' and columns' ranges. (Everything the loops read is
    /// a local: the ranges are stored as the voxels' type, which for bytes may alias any
    /// member, so members would be read again at every store.)
    void read() {
      const int B = b_.blockSize_, nB = b_.blocksPerAxis_;
      const std::int64_t x0 = x0_, y0 = y0_, z0 = z0_;
      const std::int64_t ext[3] = {ext_[0], ext_[1], ext_[2]};
      A(*planeLo)[65] = planeLo_;
      A(*planeHi)[65] = planeHi_;
      for (int a = 0; a < 3; ++a) {
        std::fill_n(planeLo[a], ext[a] + 1, kTop);
        std::fill_n(planeHi[a], ext[a] + 1, kBottom);
      }
      int nbA[3] = {0, 0, 0};
      if (nB > 0) {
        for (int a = 0; a < 3; ++a) nbA[a] = (cells_[a] + B - 1) / B;
        for (int bz = 0; bz < nbA[2]; ++bz)
          for (int by = 0; by < nbA[1]; ++by) {
            std::fill_n(columnLo_[bz][by], ext[0] + 1, kTop);
            std::fill_n(columnHi_[bz][by], ext[0] + 1, kBottom);
          }
      }
      for (int a = 0; a < 3; ++a) nbA_[a] = nbA[a];
      // Blocks: a voxel plane r (y or z) lies in block min(r / B, last), and a plane on a
      // boundary (r = k B) also in block k - 1, as its far corners; [a][r] gives the first and
      // the last, worked out once a brick rather than with two divisions a row.
      std::uint8_t firstBlock[3][65], lastBlock[3][65];
      if (nB > 0)
        for (int a = 1; a < 3; ++a)
          for (std::int64_t r = 0; r <= ext[a]; ++r) {
            const int k1 = std::min(int(r / B), nbA[a] - 1);
            lastBlock[a][r] = std::uint8_t(k1);
            firstBlock[a][r] = std::uint8_t(r > 0 && r % B == 0 ? int(r / B) - 1 : k1);
          }
      // No row's range is reduced across x (a horizontal minimum and maximum a row cost more
      // than its loads): each row goes elementwise into the range of its y plane's rows (over
      // z) and of its z plane's rows (over y), and each plane is reduced once.
      const Dims& d = B_.volume_.dims();
      const std::int64_t nx = d[0], nxy = d[0] * d[1];
      const std::int64_t n0 = ext[0] + 1;
      A(*yRowsLo)[65] = yRowsLo_;
      A(*yRowsHi)[65] = yRowsHi_;
      for (std::int64_t y = 0; y <= ext[1]; ++y) {
        std::fill_n(yRowsLo[y], n0, kTop);
        std::fill_n(yRowsHi[y], n0, kBottom);
      }
      const T* const voxels = voxels_ + x0;
      for (std::int64_t z = z0; z <= z0 + ext[2]; ++z) {
        A zLo[65], zHi[65];
        std::fill_n(zLo, n0, kTop);
        std::fill_n(zHi, n0, kBottom);
        for (std::int64_t y = y0; y <= y0 + ext[1]; ++y) {
          const T* p = voxels + z * nxy + y * nx;
          if (n0 == kFullRow)
            rowInto<kFullRow>(p, n0, yRowsLo[y - y0], yRowsHi[y - y0], zLo, zHi);
          else
            rowInto<0>(p, n0, yRowsLo[y - y0], yRowsHi[y - y0], zLo, zHi);
          if (nB > 0) {
            // The row into the columns of the (y, z) blocks it belongs to; the blocks' ranges
            // follow from the columns once the brick is read.
            const int y0b = firstBlock[1][y - y0], y1b = lastBlock[1][y - y0];
            const int z0b = firstBlock[2][z - z0], z1b = lastBlock[2][z - z0];
            for (int bz = z0b; bz <= z1b; ++bz)
              for (int by = y0b; by <= y1b; ++by) {
                if (n0 == kFullRow)
                  rowInto<kFullRow>(p, n0, columnLo_[bz][by], columnHi_[bz][by]);
                else
                  rowInto<0>(p, n0, columnLo_[bz][by], columnHi_[bz][by]);
              }
          }
        }
        planeLo[2][z - z0] = *std::min_element(zLo, zLo + n0);
        planeHi[2][z - z0] = *std::max_element(zHi, zHi + n0);
      }
      for (std::int64_t y = 0; y <= ext[1]; ++y) {
        planeLo[1][y] = *std::min_element(yRowsLo[y], yRowsLo[y] + n0);
        planeHi[1][y] = *std::max_element(yRowsHi[y], yRowsHi[y] + n0);
        for (std::int64_t x = 0; x < n0; ++x) {
          planeLo[0][x] = std::min(planeLo[0][x], yRowsLo[y][x]);
          planeHi[0][x] = std::max(planeHi[0][x], yRowsHi[y][x]);
        }
      }
    }

    /// A row of the default leaf's whole bricks (its cells' corners): rowInto's trip count
    /// known at compile time, its loops unrolled.
    static constexpr std::int64_t kFullRow = kDefaultLeafSize + 1;

    /// The n voxels at p into the elementwise ranges lo/hi (and lo2/hi2 when given); N > 0
    /// when n == N. The ranges never overlap the voxels nor one another.
    template <std::int64_t N>
    static void rowInto(const T* __restrict p, std::int64_t n, A* __restrict lo, A* __restrict hi,
                        A* __restrict lo2 = nullptr, A* __restrict hi2 = nullptr) {
      const std::int64_t count = N > 0 ? N : n;
      for (std::int64_t x = 0; x < count; ++x) {
        const A f = static_cast<A>(p[x]);
        lo[x] = std::min(lo[x], f);
        hi[x] = std::max(hi[x], f);
      }
      if (!lo2) return;
      for (std::int64_t x = 0; x < count; ++x) {
        const A f = static_cast<A>(p[x]);
        lo2[x] = std::min(lo2[x], f);
        hi2[x] = std::max(hi2[x], f);
      }
    }

    /// The slabs of brick i from its planes' ranges.
    void slabs(std::size_t i) {
      const int S = b_.slabsPerAxis_, w = b_.slabWidth_;
      SlabRange* out = &b_.slabs_[i * 3 * std::size_t(S)];
      for (int a = 0; a < 3; ++a)
        for (int s = 0; s < S; ++s) {
          // Cells [c0, c0 + w) have corners on planes c0 .. c0 + w (an axis of one voxel:
          // plane 0 alone); slabs past the brick's cells have none.
          const std::int64_t c0 = std::int64_t(s) * w;
          if (c0 >= cells_[a]) {
            out[a * S + s] = {255, 0};
            continue;
          }
          const std::int64_t p1 = std::min(c0 + w, ext_[a]);
          const A lo = *std::min_element(planeLo_[a] + c0, planeLo_[a] + p1 + 1);
          const A hi = *std::max_element(planeHi_[a] + c0, planeHi_[a] + p1 + 1);
          out[a * S + s] = B_.quantiseValues(lo, hi);
        }
    }

    /// The blocks of brick i from its columns' ranges.
    void blocks(std::size_t i) {
      const int B = b_.blockSize_, nB = b_.blocksPerAxis_;
      SlabRange* blocks = &b_.blocks_[i * std::size_t(nB * nB * nB)];
      for (int bz = 0; bz < nB; ++bz)
        for (int by = 0; by < nB; ++by)
          for (int bx = 0; bx < nB; ++bx) {
            SlabRange& out = blocks[bx + nB * (by + nB * bz)];
            if (bx >= nbA_[0] || by >= nbA_[1] || bz >= nbA_[2]) {
              out = SlabRange{255, 0};
              continue;
            }
            // x planes bx B .. (bx + 1) B: the corners of the block's cells.
            const std::int64_t from = std::int64_t(bx) * B;
            const std::int64_t to = std::min<std::int64_t>(from + B, ext_[0]);
            const A lo = *std::min_element(columnLo_[bz][by] + from, columnLo_[bz][by] + to + 1);
            const A hi = *std::max_element(columnHi_[bz][by] + from, columnHi_[bz][by] + to + 1);
            out = B_.quantiseValues(lo, hi);
          }
    }

    const BvhBuilder& B_;
    Bvh& b_;
    const T* voxels_;
    std::int64_t x0_ = 0, y0_ = 0, z0_ = 0;
    std::int64_t ext_[3] = {0, 0, 0};  ///< the brick's last voxel plane, relative, per axis
    int cells_[3] = {1, 1, 1};
    int nbA_[3] = {0, 0, 0};  ///< blocks per axis of this brick
    A planeLo_[3][65], planeHi_[3][65];
    A yRowsLo_[65][65], yRowsHi_[65][65];  ///< per y plane, the range over z of each x
    A columnLo_[4][4][65], columnHi_[4][4][65];
  };

  Bvh& b_;
  const Volume& volume_;
  double vmin_ = 0, span_ = 0;
  std::vector<std::uint8_t> lowLevel_, highLevel_;  ///< per integer value: quantise's levels
};

void BvhBuilder::tree() {
  const std::size_t nb = brickCount();
  b_.leafCount_ = nb;
  auto& nodes = b_.nodes_;
  nodes.resize(2 * nb - 1);
  const std::uint16_t lo[3] = {0, 0, 0};
  const std::uint16_t hi[3] = {std::uint16_t(b_.bricks_[0]), std::uint16_t(b_.bricks_[1]),
                               std::uint16_t(b_.bricks_[2])};
  std::uint32_t next = 1;
  // Iterative: each node, once placed, reserves its two children at `next`.
  struct Item {
    std::uint32_t index;
    std::uint16_t lo[3], hi[3];
  };
  std::vector<Item> stack;
  stack.push_back({0, {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}});
  std::vector<std::uint32_t> order;  // nodes in creation order, to fill ranges bottom-up
  order.reserve(nodes.size());
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    BvhNode& n = nodes[it.index];
    std::copy(it.lo, it.lo + 3, n.lo);
    std::copy(it.hi, it.hi + 3, n.hi);
    order.push_back(it.index);
    int axis = 0;
    double extent = -1;
    for (int a = 0; a < 3; ++a) {
      const double e = double(b_.plane(a, it.hi[a])) - double(b_.plane(a, it.lo[a]));
      if (it.hi[a] - it.lo[a] > 1 && e > extent) {
        extent = e;
        axis = a;
      }
    }
    if (extent < 0) {  // a single brick: a leaf
      n.packed = 0;
      const std::size_t b = std::size_t(
          it.lo[0] + b_.bricks_[0] * (it.lo[1] + std::size_t(b_.bricks_[1]) * it.lo[2]));
      n.vmin = b_.brickMin_[b];
      n.vmax = b_.brickMax_[b];
      continue;
    }
    n.packed = next << 2 | std::uint32_t(axis);
    next += 2;
    const std::uint16_t mid = std::uint16_t((it.lo[axis] + it.hi[axis]) / 2);
    Item left = it, right = it;
    left.index = n.child();
    left.hi[axis] = mid;
    right.index = n.child() + 1;
    right.lo[axis] = mid;
    stack.push_back(right);
    stack.push_back(left);
  }
  VX_CHECK_EQ(std::size_t(next), nodes.size());
  // Children are created after their parents: fill ranges in reverse creation order.
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    BvhNode& n = nodes[*it];
    if (n.child() == 0) continue;
    const BvhNode& a = nodes[n.child()];
    const BvhNode& b = nodes[n.child() + 1];
    n.vmin = std::min(a.vmin, b.vmin);
    n.vmax = std::max(a.vmax, b.vmax);
  }
  b_.brickMin_.clear();
  b_.brickMin_.shrink_to_fit();
  b_.brickMax_.clear();
  b_.brickMax_.shrink_to_fit();
}

Bvh::Bvh(const Volume& volume, int leafSize, const Progress& progress) : leaf_(leafSize) {
  const auto start = Clock::now();
  BvhBuilder build(*this, volume);
  build.layout(leafSize);
  build.levels();
  build.scanBricks(progress);
  build.tree();
  buildMs_ = msSince(start);
}

std::uint64_t Bvh::bricksFor(const Dims& dims, int leafSize) {
  if (leafSize < 1 || leafSize > 64) fail("leaf size = ", leafSize, ", must be 1 to 64");
  std::uint64_t nb = 1;
  for (int a = 0; a < 3; ++a)
    nb *= std::uint64_t((std::max<std::int64_t>(dims[std::size_t(a)] - 1, 1) + leafSize - 1) /
                        leafSize);
  return nb;
}

std::uint64_t Bvh::bytesFor(const Dims& dims, int leafSize) {
  // The sizes layout() and tree() give the tables.
  const std::uint64_t nb = bricksFor(dims, leafSize);
  const std::uint64_t slabWidth = std::uint64_t(std::max(1, (leafSize + 7) / 8));
  const std::uint64_t slabs = (std::uint64_t(leafSize) + slabWidth - 1) / slabWidth;
  std::uint64_t blocks = 0;
  if (leafSize >= 8) {
    const std::uint64_t size = std::uint64_t(std::max(4, (leafSize + 3) / 4));
    const std::uint64_t perAxis = (std::uint64_t(leafSize) + size - 1) / size;
    blocks = perAxis * perAxis * perAxis;
  }
  return (2 * nb - 1) * sizeof(BvhNode) + nb * (3 * slabs + blocks) * sizeof(SlabRange);
}

}  // namespace voxplore
