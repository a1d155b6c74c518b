// The sample-marching kernels: the host side (render/fast_renderer.cpp) validates and owns the
// data; this small POD interface is all the kernels read. The SIMD kernel (Highway, runtime
// dispatch over SSE4 / AVX2 / AVX-512) and the plain scalar twin take the same inputs and a
// test holds them together for every instruction set compiled.
//
// A job is one ray's run of samples k in [k0, k1) on its lattice tau_k = (k + j) dt, in the
// ray's rebased frame: tau = 0 at the ray's entry into the volume, positions in voxel-index
// space q(tau) = o + tau * dir. Each sample's segment ends at min(tau_{k+1}, len) (model 4).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/volume.h"

namespace voxplore {

inline constexpr int kPacketRays = 64;  ///< an 8x8 packet

struct MarchVolume {
  const std::uint8_t* data = nullptr;
  VoxelType type = VoxelType::UInt8;
  std::int32_t n[3] = {1, 1, 1};
  std::int64_t stride[3] = {1, 1, 1};  ///< in voxels: 1, nx, nx*ny
  float maxIndex[3] = {0, 0, 0};       ///< n - 1
  float maxCell[3] = {0, 0, 0};        ///< max(n - 2, 0): the last cell's lower corner
};

/// A full step's entry of the sample table: the opacity of one step dt and the colour packed
/// 10:10:10 (r in the low bits), side by side so the kernel fetches both with one 64-bit load.
struct MarchStep {
  float alpha;
  std::uint32_t rgb;
};

struct MarchParams {
  MarchVolume vol;
  const float* rgbs = nullptr;      ///< TfTables::rgbs
  const MarchStep* step = nullptr;  ///< stepTable(tables, dt)
  const float* prefix = nullptr;    ///< TfTables::prefix
  std::int32_t entries = 0;
  float lo = 0, scale = 1;  ///< entry = round((v - lo) * scale)
  /// Every value interpolated from the volume's voxels has its entry in [0, entries) without
  /// clamping (bindTables: integer voxels, tables over at least their range); the SIMD kernel
  /// then leaves the clamps out.
  bool entriesCover = false;
  float dt = 1;
  float termination = 1.0f;  ///< a ray stops once A >= termination (1 - eps; > 1 = never)
  bool preIntegration = false;
  int lighting = 0;                                       ///< 0 off, 1 diffuse, 2 Phong
  float ka = 0.2f, kd = 0.7f, ks = 0.3f, shininess = 16;  ///< ka, kd, ks >= 0 (Lighting::validate)
  float gradientFloor = 0;  ///< |grad| at or below this is unlit (model 5), in invSpacing's units
  bool headlight = true;
  float light[3] = {0, 0, 1};       ///< world direction towards a fixed light
  float invSpacing[3] = {1, 1, 1};  ///< index-space differences to gradients (setGradientUnits)
  float lightThreshold = 1e-6f;     ///< samples contributing less are shaded unlit
  /// The SIMD kernel's last jobs of a call (at most half its lanes busy; uniform lattice, no
  /// pre-integration) several samples of each side by side: the same bits, fewer passes. False
  /// marches them a sample per lane like the others (tests hold the two equal).
  bool splitDrain = true;
  /// The SIMD kernel keeps each vector's last corners and fetches again only when some lane has
  /// left its cell: the same bits, worth it at steps far below a cell (kReuseCornersAt,
  /// fast_renderer.cpp).
  bool reuseCorners = false;
  /// Differential sampling: tau of sample k of ray r is lattice[r * latticeStride + k] (each row
  /// holds the ray's samples and one more, at or past its length); null for t_k = (k + j) dt.
  const float* lattice = nullptr;
  std::int32_t latticeStride = 0;
};

/// Rays of a packet, structure of arrays. Colour and opacity accumulate in place.
struct MarchRays {
  alignas(64) float o[3][kPacketRays];
  alignas(64) float dir[3][kPacketRays];
  alignas(64) float w[3][kPacketRays];  ///< unit world direction, for lighting
  alignas(64) float len[kPacketRays];
  alignas(64) float jitter[kPacketRays];
  alignas(64) float rgba[4][kPacketRays];
  alignas(64) std::int32_t next[kPacketRays];  ///< next sample not yet composited
};

struct MarchJob {
  std::int32_t ray, k0, k1;
};

/// Marches the jobs (distinct rays, so at most kPacketRays) and composites into `rays`; adds the
/// samples taken.
using MarchFn = void (*)(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
                         std::uint64_t* samples);

/// Where the rays of a packet meet a box (a BVH leaf), per ray, as traversal needs it.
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
LeafSpansFn leafSpansSimd();
void leafSpansScalar(const MarchRays& rays, const float (*inv)[kPacketRays], int count,
                     std::uint64_t want, const float lo[3], const float hi[3],
                     const LeafOccupancy* occ, float dt, bool samples, LeafSpans* out);

/// First lattice index k >= 0 with (k + j) dt >= tau (0 when tau <= 0; at most 2e9).
std::int32_t firstSampleAtOrAfter(float tau, float jitter, float dt);

/// The scalar twin: the reference for the SIMD kernel, and the path for volumes the SIMD
/// kernel does not take (an x size of 1, or more than 2 GB of voxels).
void marchScalar(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
                 std::uint64_t* samples);

/// The widest SIMD kernel this CPU runs (Highway dynamic dispatch).
MarchFn marchSimd();
/// Name of the instruction set marchSimd() uses now ("AVX3", "AVX2", "SSE4", ...).
std::string simdTargetName();
/// The name of a Highway target bit.
std::string simdTargetNameOf(std::int64_t target);
/// Instruction sets compiled in that this CPU supports, as Highway target bits.
std::vector<std::int64_t> simdTargets();
/// Restricts dispatch to one target (tests force each target); 0 restores the default.
void forceSimdTarget(std::int64_t target);
/// The Highway target bit for a name as simdTargetName() prints it ("AVX3", "AVX2", "SSE4",
/// ...), case-insensitive; 0 when no compiled, supported target has that name.
std::int64_t simdTargetByName(const std::string& name);
/// Whether the SIMD kernel can march this volume.
bool simdSupports(const MarchVolume& v);

/// tau of sample k (the one formula both the host and the kernels use).
inline float sampleTau(std::int32_t k, float jitter, float dt) {
  return (float(k) + jitter) * dt;
}
/// tau of sample k of ray r under the frame's lattice (uniform or differential).
inline float sampleTau(const MarchParams& p, int r, std::int32_t k, float jitter) {
  return p.lattice ? p.lattice[std::size_t(r) * std::size_t(p.latticeStride) + std::size_t(k)]
                   : sampleTau(k, jitter, p.dt);
}

}  // namespace voxplore
