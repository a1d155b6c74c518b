#include "bvh/bvh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <type_traits>

#include "core/error.h"
#include "core/timing.h"

namespace voxplore {

Bvh::Bvh(const Volume& volume, int leafSize, const Progress& progress) : leaf_(leafSize) {
  const auto start = Clock::now();
  if (leafSize < 1 || leafSize > 64) fail("leaf size = ", leafSize, ", must be 1 to 64");
  const Dims& d = volume.dims();
  for (int a = 0; a < 3; ++a) {
    maxIndex_[a] = d[a] - 1;
    const std::int64_t cells = std::max<std::int64_t>(d[a] - 1, 1);
    const std::int64_t b = (cells + leafSize - 1) / leafSize;
    if (b > 65535)
      fail("volume too large for leaf size ", leafSize, " (", b, " bricks on an axis)");
    bricks_[a] = static_cast<int>(b);
  }
  const std::size_t nb = std::size_t(bricks_[0]) * bricks_[1] * bricks_[2];
  brickMin_.resize(nb);
  brickMax_.resize(nb);
  slabWidth_ = std::max(1, (leafSize + 7) / 8);
  slabsPerAxis_ = (leafSize + slabWidth_ - 1) / slabWidth_;
  slabs_.resize(nb * 3 * std::size_t(slabsPerAxis_));
  if (leafSize >= 8) {
    blockSize_ = std::max(4, (leafSize + 3) / 4);
    blocksPerAxis_ = (leafSize + blockSize_ - 1) / blockSize_;
    blocks_.resize(nb * std::size_t(blocksPerAxis_ * blocksPerAxis_ * blocksPerAxis_));
  }
  const int B = blockSize_, nB = blocksPerAxis_;

  // 256 levels over the volume's range, each bracketed by a float at or below it and one at or
  // above it, so a range quantised outward and read back never shrinks.
  const double vmin = volume.minValue(), span = volume.maxValue() - volume.minValue();
  auto down = [](double d) {
    const float f = static_cast<float>(d);
    return double(f) > d ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
  };
  auto up = [](double d) {
    const float f = static_cast<float>(d);
    return double(f) < d ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
  };
  for (int l = 0; l < 256; ++l) {
    const double v = l == 255 ? volume.maxValue() : vmin + span * l / 255.0;
    levelLow_[std::size_t(l)] = down(v);
    levelHigh_[std::size_t(l)] = up(v);
  }
  auto quantise = [&](float lo, float hi) {
    if (!(span > 0)) return SlabRange{0, 0};
    int l = std::clamp(static_cast<int>(std::floor((double(lo) - vmin) / span * 255.0)), 0, 255);
    int h = std::clamp(static_cast<int>(std::ceil((double(hi) - vmin) / span * 255.0)), 0, 255);
    while (l > 0 && levelLow_[std::size_t(l)] > lo) --l;
    while (h < 255 && levelHigh_[std::size_t(h)] < hi) ++h;
    return SlabRange{std::uint8_t(l), std::uint8_t(h)};
  };

  // Leaf ranges over L+1 voxels per axis (the trilinear stencil), in parallel over brick rows,
  // with the range of each voxel plane of the brick on each axis, from which the slabs follow.
  std::atomic<std::int64_t> rowsDone{0};
  const std::int64_t rows = std::int64_t(bricks_[1]) * bricks_[2];
  dispatchVoxelType(volume.type(), [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    const T* v = volume.as<T>();
    const std::int64_t nx = d[0], nxy = d[0] * d[1];
    tbb::parallel_for(
        tbb::blocked_range<std::int64_t>(0, rows), [&](const tbb::blocked_range<std::int64_t>& r) {
          // Ranges in the voxels' own type for integers (no conversion per voxel; the same
          // values, converted once), in float for floats (std::min and std::max leave NaNs out).
          using A = std::conditional_t<std::is_integral_v<T>, T, float>;
          constexpr A kTop = std::is_integral_v<T> ? std::numeric_limits<A>::max()
                                                   : std::numeric_limits<A>::infinity();
          constexpr A kBottom = std::is_integral_v<T> ? std::numeric_limits<A>::lowest()
                                                      : -std::numeric_limits<A>::infinity();
          A planeLo[3][65], planeHi[3][65];
          // Per block row and column (y, z blocks), the range of each x plane's voxels in it.
          A columnLo[4][4][65], columnHi[4][4][65];
          for (std::int64_t row = r.begin(); row < r.end(); ++row) {
            const std::int64_t by = row % bricks_[1], bz = row / bricks_[1];
            const std::int64_t y0 = by * leaf_, y1 = std::min(y0 + leaf_, maxIndex_[1]);
            const std::int64_t z0 = bz * leaf_, z1 = std::min(z0 + leaf_, maxIndex_[2]);
            for (std::int64_t bx = 0; bx < bricks_[0]; ++bx) {
              const std::int64_t x0 = bx * leaf_, x1 = std::min(x0 + leaf_, maxIndex_[0]);
              const std::int64_t ext[3] = {x1 - x0, y1 - y0, z1 - z0};
              const int cells[3] = {brickCells(0, int(bx)), brickCells(1, int(by)),
                                    brickCells(2, int(bz))};
              for (int a = 0; a < 3; ++a) {
                std::fill_n(planeLo[a], ext[a] + 1, kTop);
                std::fill_n(planeHi[a], ext[a] + 1, kBottom);
              }
              // Blocks: a voxel plane r (y or z) lies in block min(r / B, last), and a plane on
              // a boundary (r = k B) also in block k - 1, as its far corners.
              int nbA[3] = {0, 0, 0};
              if (nB > 0) {
                for (int a = 0; a < 3; ++a) nbA[a] = (cells[a] + B - 1) / B;
                for (int bz = 0; bz < nbA[2]; ++bz)
                  for (int by = 0; by < nbA[1]; ++by) {
                    std::fill_n(columnLo[bz][by], ext[0] + 1, kTop);
                    std::fill_n(columnHi[bz][by], ext[0] + 1, kBottom);
                  }
              }
              // With blocks, every voxel row lies in some block's column, so the x planes'
              // ranges follow from the columns instead of a second min and max per voxel.
              const bool planesFromColumns = nB > 0 && nbA[1] > 0 && nbA[2] > 0;
              auto blocksOf = [&](int a, std::int64_t r, int* k0, int* k1) {
                *k1 = std::min(int(r / B), nbA[a] - 1);
                *k0 = r > 0 && r % B == 0 ? int(r / B) - 1 : *k1;
              };
              for (std::int64_t z = z0; z <= z1; ++z)
                for (std::int64_t y = y0; y <= y1; ++y) {
                  const T* p = v + z * nxy + y * nx;
                  A lo = kTop, hi = kBottom;
                  if (planesFromColumns) {
                    for (std::int64_t x = x0; x <= x1; ++x) {
                      lo = std::min(lo, static_cast<A>(p[x]));
                      hi = std::max(hi, static_cast<A>(p[x]));
                    }
                  } else {
                    for (std::int64_t x = x0; x <= x1; ++x) {
                      const A f = static_cast<A>(p[x]);
                      lo = std::min(lo, f);
                      hi = std::max(hi, f);
                      planeLo[0][x - x0] = std::min(planeLo[0][x - x0], f);
                      planeHi[0][x - x0] = std::max(planeHi[0][x - x0], f);
                    }
                  }
                  if (nB > 0) {
                    // The row into the columns of the (y, z) blocks it belongs to; the blocks'
                    // ranges follow from the columns once the brick is read.
                    int y0b, y1b, z0b, z1b;
                    blocksOf(1, y - y0, &y0b, &y1b);
                    blocksOf(2, z - z0, &z0b, &z1b);
                    for (int bz = z0b; bz <= z1b; ++bz)
                      for (int by = y0b; by <= y1b; ++by) {
                        A* cl = columnLo[bz][by];
                        A* ch = columnHi[bz][by];
                        for (std::int64_t x = 0; x <= ext[0]; ++x) {
                          const A f = static_cast<A>(p[x0 + x]);
                          cl[x] = std::min(cl[x], f);
                          ch[x] = std::max(ch[x], f);
                        }
                      }
                  }
                  planeLo[1][y - y0] = std::min(planeLo[1][y - y0], lo);
                  planeHi[1][y - y0] = std::max(planeHi[1][y - y0], hi);
                  planeLo[2][z - z0] = std::min(planeLo[2][z - z0], lo);
                  planeHi[2][z - z0] = std::max(planeHi[2][z - z0], hi);
                }
              if (planesFromColumns)
                for (int bz = 0; bz < nbA[2]; ++bz)
                  for (int by = 0; by < nbA[1]; ++by)
                    for (std::int64_t x = 0; x <= ext[0]; ++x) {
                      planeLo[0][x] = std::min(planeLo[0][x], columnLo[bz][by][x]);
                      planeHi[0][x] = std::max(planeHi[0][x], columnHi[bz][by][x]);
                    }
              const std::size_t i = std::size_t(bx + bricks_[0] * row);
              brickMin_[i] =
                  static_cast<float>(*std::min_element(planeLo[2], planeLo[2] + ext[2] + 1));
              brickMax_[i] =
                  static_cast<float>(*std::max_element(planeHi[2], planeHi[2] + ext[2] + 1));
              SlabRange* out = &slabs_[i * 3 * std::size_t(slabsPerAxis_)];
              for (int a = 0; a < 3; ++a)
                for (int s = 0; s < slabsPerAxis_; ++s) {
                  // Cells [c0, c0 + w) have corners on planes c0 .. c0 + w (an axis of one voxel:
                  // plane 0 alone); slabs past the brick's cells have none.
                  const std::int64_t c0 = std::int64_t(s) * slabWidth_;
                  if (c0 >= cells[a]) {
                    out[a * slabsPerAxis_ + s] = {255, 0};
                    continue;
                  }
                  const std::int64_t p1 = std::min(c0 + slabWidth_, ext[a]);
                  const float lo =
                      static_cast<float>(*std::min_element(planeLo[a] + c0, planeLo[a] + p1 + 1));
                  const float hi =
                      static_cast<float>(*std::max_element(planeHi[a] + c0, planeHi[a] + p1 + 1));
                  out[a * slabsPerAxis_ + s] = quantise(lo, hi);
                }
              if (nB > 0) {
                SlabRange* blocks = &blocks_[i * std::size_t(nB * nB * nB)];
                for (int bz = 0; bz < nB; ++bz)
                  for (int by = 0; by < nB; ++by)
                    for (int bx = 0; bx < nB; ++bx) {
                      SlabRange& out = blocks[bx + nB * (by + nB * bz)];
                      if (bx >= nbA[0] || by >= nbA[1] || bz >= nbA[2]) {
                        out = SlabRange{255, 0};
                        continue;
                      }
                      // x planes bx B .. (bx + 1) B: the corners of the block's cells.
                      const std::int64_t from = std::int64_t(bx) * B;
                      const std::int64_t to = std::min<std::int64_t>(from + B, ext[0]);
                      const A lo =
                          *std::min_element(columnLo[bz][by] + from, columnLo[bz][by] + to + 1);
                      const A hi =
                          *std::max_element(columnHi[bz][by] + from, columnHi[bz][by] + to + 1);
                      out = quantise(static_cast<float>(lo), static_cast<float>(hi));
                    }
              }
            }
          }
          const std::int64_t done = rowsDone += r.size();
          if (progress) progress(double(done) / double(rows));
        });
  });

  // Top-down median split of the brick grid; children adjacent, root at 0.
  leafCount_ = nb;
  nodes_.resize(2 * nb - 1);
  const std::uint16_t lo[3] = {0, 0, 0};
  const std::uint16_t hi[3] = {std::uint16_t(bricks_[0]), std::uint16_t(bricks_[1]),
                               std::uint16_t(bricks_[2])};
  std::uint32_t next = 1;
  // Iterative: each node, once placed, reserves its two children at `next`.
  struct Item {
    std::uint32_t index;
    std::uint16_t lo[3], hi[3];
  };
  std::vector<Item> stack;
  stack.push_back({0, {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}});
  std::vector<std::uint32_t> order;  // nodes in creation order, to fill ranges bottom-up
  order.reserve(nodes_.size());
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    BvhNode& n = nodes_[it.index];
    std::copy(it.lo, it.lo + 3, n.lo);
    std::copy(it.hi, it.hi + 3, n.hi);
    order.push_back(it.index);
    int axis = 0;
    double extent = -1;
    for (int a = 0; a < 3; ++a) {
      const double e = double(plane(a, it.hi[a])) - double(plane(a, it.lo[a]));
      if (it.hi[a] - it.lo[a] > 1 && e > extent) {
        extent = e;
        axis = a;
      }
    }
    if (extent < 0) {  // a single brick: a leaf
      n.packed = 0;
      const std::size_t b =
          std::size_t(it.lo[0] + bricks_[0] * (it.lo[1] + std::size_t(bricks_[1]) * it.lo[2]));
      n.vmin = brickMin_[b];
      n.vmax = brickMax_[b];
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
  VX_CHECK_EQ(std::size_t(next), nodes_.size());
  // Children are created after their parents: fill ranges in reverse creation order.
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    BvhNode& n = nodes_[*it];
    if (n.child() == 0) continue;
    const BvhNode& a = nodes_[n.child()];
    const BvhNode& b = nodes_[n.child() + 1];
    n.vmin = std::min(a.vmin, b.vmin);
    n.vmax = std::max(a.vmax, b.vmax);
  }
  brickMin_.clear();
  brickMin_.shrink_to_fit();
  brickMax_.clear();
  brickMax_.shrink_to_fit();
  buildMs_ = msSince(start);
}

}  // namespace voxplore
