// The sample-marching kernels' interface: the host side (render/kernel_binding.cpp) validates
// and owns the data; these small POD structs are all the kernels read. The SIMD kernel
// (march_simd.cpp: Highway, runtime dispatch over SSE4 / AVX2 / AVX-512) and the plain scalar
// twin (march_scalar.cpp) take the same inputs and a test holds them together for every
// instruction set compiled.
//
// A job is one ray's run of samples k in [k0, k1) on its lattice tau_k = (k + j) dt, in the
// ray's rebased frame: tau = 0 at the ray's entry into the volume, positions in voxel-index
// space q(tau) = o + tau * dir. Each sample's segment ends at min(tau_{k+1}, len)
// (docs/rendering-model.md, section 4).
#pragma once

#include <cstdint>

#include "core/lighting.h"
#include "core/volume.h"

namespace voxplore {

struct TransferFunction;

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

/// MarchStep::rgb's top bit: the entry does not hold the transfer function closely enough over
/// every value it stands for (a step, a spike or a steep ramp inside it: TfTables), so a sample
/// there takes its opacity and colour from the control points (exactSample) instead.
inline constexpr std::uint32_t kExactEntry = 1u << 31;

/// The transfer function and reference length, for exactSample and exactSegment (TfTables
/// holds a copy).
struct MarchTf {
  const TransferFunction* tf = nullptr;
  double u = 1;             ///< reference length, world units
  double lo = 0, step = 1;  ///< entry i of the tables holds the value lo + i step (in double)
};

/// What only the SIMD kernel reads: ways to the same bits that pay on some frames (the scalar
/// twin ignores them; tests hold each on and off to the same bits).
struct MarchTuning {
  /// Every value interpolated from the volume's voxels has its entry in [0, entries) without
  /// clamping (bindTables: integer voxels, tables over at least their range): the clamps are
  /// left out.
  bool entriesCover = false;
  /// The last jobs of a call (at most half the lanes busy; uniform lattice, no pre-integration)
  /// several samples of each side by side: fewer passes. False marches them a sample per lane
  /// like the others.
  bool splitDrain = true;
  /// Each vector keeps its last corners and fetches again only when some lane has left its
  /// cell: worth it at steps far below a cell (kReuseCornersAt, render/kernel_binding.cpp).
  bool reuseCorners = false;
};

struct MarchParams {
  MarchVolume vol;
  const float* rgbs = nullptr;      ///< TfTables::rgbs
  const MarchStep* step = nullptr;  ///< stepTable(tables, dt)
  const float* prefix = nullptr;    ///< TfTables::prefix
  std::int32_t entries = 0;
  float lo = 0, scale = 1;  ///< entry = round((v - lo) * scale)
  MarchTf tf;               ///< for the entries marked kExactEntry
  float dt = 1;
  float termination = 1.0f;  ///< a ray stops once A >= termination (1 - eps; > 1 = never)
  bool preIntegration = false;
  LightingMode lighting = LightingMode::Off;
  float ka = 0.2f, kd = 0.7f, ks = 0.3f, shininess = 16;  ///< ka, kd, ks >= 0 (Lighting::validate)
  float gradientFloor = 0;  ///< |grad| at or below this is unlit (docs/rendering-model.md, section
                            ///< 5), in invSpacing's units
  bool headlight = true;
  float light[3] = {0, 0, 1};       ///< world direction towards a fixed light
  float invSpacing[3] = {1, 1, 1};  ///< index-space differences to gradients (setGradientUnits)
  float lightThreshold = 1e-6f;     ///< samples contributing less are shaded unlit
  float isoValue = 0;               ///< the isosurface mode's V (isoScalar, isoSimd)
  /// Differential sampling: tau of sample k of ray r is lattice[r * latticeStride + k] (each row
  /// holds the ray's samples and one more, at or past its length); null for t_k = (k + j) dt.
  const float* lattice = nullptr;
  std::int32_t latticeStride = 0;
  MarchTuning tuning;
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

/// The projection modes' reductions of each ray's samples taken so far (docs/rendering-model.md,
/// section 10): maximum, minimum, sum and count.
struct ProjectRays {
  alignas(64) float vmax[kPacketRays];
  alignas(64) float vmin[kPacketRays];
  alignas(64) float vsum[kPacketRays];
  alignas(64) std::int32_t vcount[kPacketRays];
  /// The isosurface mode (section 11): the sample k ending the first segment found whose ends
  /// lie on different sides of the isovalue (it starts at k - 1), or -1.
  alignas(64) std::int32_t crossing[kPacketRays];
};

struct MarchJob {
  std::int32_t ray, k0, k1;
};

/// Marches the jobs (distinct rays, so at most kPacketRays) and composites into `rays`; adds the
/// samples taken.
using MarchFn = void (*)(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
                         std::uint64_t* samples);

/// The scalar twin: the reference for the SIMD kernel, and the path for volumes the SIMD
/// kernel does not take (simdSupports, kernels/dispatch.h).
void marchScalar(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
                 std::uint64_t* samples);
/// The widest SIMD kernel this CPU runs (Highway dynamic dispatch, kernels/dispatch.h).
MarchFn marchSimd();

/// A sample of value v whose entry is marked kExactEntry: its full step's opacity (of p.dt) and
/// packed colour (the mark kept) into `step`, and its extinction into `sigma`, evaluated in
/// double from the control points as the reference renderer evaluates them (both kernels call
/// it, so they agree to the bit).
void exactSample(const MarchParams& p, float v, MarchStep* step, float* sigma);

/// A pre-integrated segment from va to vb where the prefix tables are not exact (an interval of
/// theirs at va or vb touches a marked entry: the sign of its S, TfTables::prefix): the mean
/// extinction and colour as the reference renderer computes them, in double from the control
/// points; for a segment longer than an entry, from the prefix tables at the starts of its ends'
/// intervals (exact there) and the rest of each interval in closed form, so its cost does not
/// grow with the points the segment spans. Both kernels call it.
void exactSegment(const MarchParams& p, float va, float vb, float* sigma, float rgb[3]);

/// The scalar twin's trilinear value at index-space point q (clamped into the volume) and, with
/// `g`, its gradient in invSpacing's units: one point, for the isosurface's bisection.
float sampleField(const MarchParams& p, const float q[3], float* g);
/// Colour `c` lit as the scalar twin lights a sample (docs/rendering-model.md, section 5): with
/// gradient g seen along the unit world direction w; at or below the gradient floor unlit.
void lightColor(const MarchParams& p, const float g[3], const float w[3], float c[3]);

/// The projection modes' kernels (MIP, MinIP, average): each job's samples reduced into `out`
/// (no compositing, no lighting); adds the samples taken. A ray may have several jobs in one
/// call: its maximum, minimum and count then take them all (max, min and integer sums do not
/// depend on the order), its sum only when it has one job a call (float sums do).
using ProjectFn = void (*)(const MarchParams& p, const MarchRays& rays, ProjectRays& out,
                           const MarchJob* jobs, int count, std::uint64_t* samples);
/// The scalar twin, and the widest SIMD kernel this CPU runs (project_simd.cpp).
void projectScalar(const MarchParams& p, const MarchRays& rays, ProjectRays& out,
                   const MarchJob* jobs, int count, std::uint64_t* samples);
ProjectFn projectSimd();
/// The isosurface mode's kernels: each job's consecutive samples searched in order for the
/// first pair on different sides of p.isoValue (inside: at least it); a job's first sample only
/// starts its pairs. The ray's crossing is set, and its job ends, where one is found. A ray may
/// have several jobs in one call, front to back: a job whose ray already holds a crossing is
/// skipped (the SIMD kernel may already have started it), and the crossing kept is the least.
void isoScalar(const MarchParams& p, const MarchRays& rays, ProjectRays& out, const MarchJob* jobs,
               int count, std::uint64_t* samples);
ProjectFn isoSimd();

/// Rays whose isosurface crossing was found, side by side: each one's bracket [lo, hi] in tau
/// (lo's sample on side `before`: 1 inside, at least p.isoValue), rebased origin and direction;
/// the bisection writes the hit's tau and the gradient there (invSpacing's units).
struct IsoBrackets {
  alignas(64) float lo[kPacketRays], hi[kPacketRays];
  alignas(64) float o[3][kPacketRays], d[3][kPacketRays];
  alignas(64) std::int32_t before[kPacketRays];
  alignas(64) float hit[kPacketRays], g[3][kPacketRays];
  int count = 0;
};
/// Halves each bracket on the side of p.isoValue until it is at most `tolerance` long (or no
/// float lies inside it), as the model places the hit (docs/rendering-model.md, section 11); the
/// scalar twin and the widest SIMD kernel.
using IsoRefineFn = void (*)(const MarchParams& p, IsoBrackets& b, float tolerance);
void isoRefineScalar(const MarchParams& p, IsoBrackets& b, float tolerance);
IsoRefineFn isoRefineSimd();

/// The largest lattice index firstSampleAtOrAfter returns. Frames never come near it: their
/// step is raised so that no ray takes more than 2^17 + 1 samples (docs/rendering-model.md, section
/// 8), and every index below 2^24 is exact in single precision.
inline constexpr std::int32_t kMaxSampleIndex = std::int32_t{1} << 30;

/// First lattice index k >= 0 with (k + j) dt >= tau (0 when tau <= 0), as sampleTau computes
/// the lattice; kMaxSampleIndex when even that sample lies before tau.
std::int32_t firstSampleAtOrAfter(float tau, float jitter, float dt);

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
