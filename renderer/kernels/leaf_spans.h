// Where the rays of a packet meet a box (a BVH leaf or node), per ray, as traversal needs it:
// the half-open interval inside the box, its first and last samples on the uniform lattice, and
// with a leaf's block occupancy the interval trimmed to the blocks that can contribute. A SIMD
// version (leaf_spans_simd.cpp) and its scalar twin (leaf_spans_scalar.cpp) agree bit for bit
// on every target (both compiled without fused multiply-adds), all but the prefetch box.
#pragma once

#include <cstdint>

#include "kernels/march.h"

namespace voxplore {

struct LeafSpans {
  alignas(64) float tn[kPacketRays], tf[kPacketRays];         ///< the half-open [tn, tf), if hit
  alignas(64) std::int32_t ks[kPacketRays], ke[kPacketRays];  ///< first samples at/after tn, tf
  std::uint64_t hitBits;  ///< bit i: ray i asked about (below count, in `want`) has tn < tf
  /// With `samples`: the bounding box of the hits' segments, o + tn dir to o + tf dir, per
  /// axis (lo > hi when there is none), to within rounding: a prefetch hint.
  float boxLo[3], boxHi[3];
};

/// Which blocks of a leaf's cells can contribute under the transfer function: the leaf's cells
/// in blocks of `size` cells per edge, at most 4 per axis, from the index-space corner `origin`
/// of its first cell; bit x + 4 y + 16 z of `mask` is set when block (x, y, z) has a corner
/// value where the opacity can be above 0 (TfTables::leafOccupancy).
struct LeafOccupancy {
  float origin[3];
  float size;  ///< cells per block edge
  std::int32_t blocks[3];
  std::uint64_t mask;
  /// Each ray's own mask instead of `mask`, when set: bits 0-31 of ray r's in rayMask[0][r],
  /// bits 32-63 in rayMask[1][r] (MIP and MinIP: the blocks that can beat what each ray holds).
  const std::uint32_t (*rayMask)[kPacketRays] = nullptr;
  std::uint64_t maskOf(int r) const {
    return rayMask ? rayMask[0][r] | std::uint64_t{rayMask[1][r]} << 32 : mask;
  }
};

/// The margin by which a span trimmed to a leaf's occupied blocks is widened, in cells along
/// the ray's fastest axis: far above the rounding of the block crossings (a few ulps of the
/// index-space coordinates), so every sample within a block that can contribute is kept.
inline constexpr float kOccupancyMargin = 1.0f / 64.0f;

/// For the rays of [0, count) in `want` (bit i for ray i): the interval [tn, tf) of [0, len)
/// inside the box lo..hi (index space of the rebased rays; an outer face at -+inf), and with
/// `samples` the first samples at or after tn and tf on the uniform lattice (k + j) dt
/// (firstSampleAtOrAfter; 0 for rays that miss). A ray parallel to an axis (dir 0) hits when
/// its origin is in the half-open slab [lo, hi). `inv` holds 1 / dir. With `occ`, the
/// interval is then trimmed to the ray's first and last crossing of an occupied block
/// (walking the blocks from tn, each crossing computed from the last), widened by
/// kOccupancyMargin and kept inside [tn, tf); a ray that crosses no occupied block misses.
/// The arithmetic is the scalar formula's, operation for operation (no fused multiply-add),
/// on every target (but for the box, a hint). hitBits holds the hits among the wanted rays;
/// the other rays' entries are unspecified (the SIMD version skips only whole vectors without a
/// wanted ray, and may compute lanes past `count`, up to a multiple of 16: the host keeps those
/// inputs zero).
using LeafSpansFn = void (*)(const MarchRays& rays, const float (*inv)[kPacketRays], int count,
                             std::uint64_t want, const float lo[3], const float hi[3],
                             const LeafOccupancy* occ, float dt, bool samples, LeafSpans* out);
/// The widest SIMD version this CPU runs (Highway dynamic dispatch).
LeafSpansFn leafSpansSimd();
/// The scalar twin.
void leafSpansScalar(const MarchRays& rays, const float (*inv)[kPacketRays], int count,
                     std::uint64_t want, const float lo[3], const float hi[3],
                     const LeafOccupancy* occ, float dt, bool samples, LeafSpans* out);

}  // namespace voxplore
