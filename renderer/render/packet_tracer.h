// One packet's trip through the frame: its 8x8 rays set up, grouped by direction signs, the BVH
// traversed front to back (Knoll et al. 2011, Listing 1) past the nodes the transfer function
// makes empty, each leaf's (or dense node's) sample runs queued per ray and marched in batches
// by the kernels, constant sub-volumes integrated in closed form.
//
// Exactness of the skipping: leaves are bricks of a grid, so along each axis a ray's time in
// successive slabs is partitioned by the brick planes, and every sample t_k falls in exactly
// one leaf (half-open intervals, one formula per plane). An empty node's samples have opacity 0
// under the model; with pre-integration the sample just before a non-empty leaf is marched too,
// since its segment ends inside it. Within a leaf, only the box of cells that its empty slabs
// and blocks leave is marched (classifyNodes), and each ray only from its first to its last
// crossing of a block that can contribute (leafSpans); a dense node is marched whole, only over
// the box of its leaves' boxes: the samples cut off lie in cells whose corners all have
// opacity 0, as do those of an empty node.
#pragma once

#include <cstdint>
#include <vector>

#include "bvh/bvh.h"
#include "kernels/leaf_spans.h"
#include "kernels/march.h"
#include "kernels/ray_setup.h"
#include "render/frame.h"
#include "render/reference_renderer.h"
#include "render/tf_tables.h"

namespace voxplore {

inline constexpr int kPacket = 8;  ///< packets of kPacket x kPacket rays

/// Everything the packets of one frame share, read-only.
struct FrameContext {
  const Bvh* bvh;
  const TfTables* tables;
  const FrameParams* frame;
  MarchParams march;
  MarchFn kernel;
  ProjectFn project;      ///< the projection modes' kernel (docs/rendering-model.md, section 10)
  ProjectFn iso;          ///< the isosurface mode's search (section 11) ...
  IsoRefineFn isoRefine;  ///< ... and bisection
  float isoColor[3];      ///< c(V), and the surface's opacity and bisection tolerance (world units)
  float isoOpacity, isoTolerance;
  LeafSpansFn spans;
  RaySetupFn raySetup;
  RaySetupParams rays;  ///< the camera and the volume's frame for raySetup
  bool useBvh;          ///< false: every ray marches the whole volume as one leaf
  PixelRect pixels;     ///< no ray outside these pixels meets the volume's box
  float deltaP;
  float spacing[3];
  bool constantPossible;  ///< unlit, post-classified, and the TF has a plateau somewhere
  /// The frame's crop box and clip planes, null when it has none (docs/rendering-model.md,
  /// section 9).
  const Clip* clip;
  /// The frame's shading of capped cuts (clip.capped, DVR), null when it has none.
  const Shader* capShader;
  /// The frame's opaque slices, null when it has none, and the volume they cut
  /// (docs/rendering-model.md, section 12).
  const OpaqueSlices* slices;
  const Volume* volume;
  /// Per BVH node: the tables' class (for the projection modes: only what they may skip), with
  /// nodes the clip cuts away marked empty.
  const std::uint8_t* nodeClass;
  RenderMode mode;  ///< the projection modes reduce with projectSimd / projectScalar
  /// MIP: values at or below this cannot matter (at or below the top of the transfer function's
  /// transparent floor); MinIP: at or above it (the ceiling); docs/rendering-model.md, section 10.
  float pruneBound;
};

/// A constant sub-volume's closed form (Knoll et al. 5.2): the extinction and colour a run of
/// samples in it is integrated with.
struct ClosedForm {
  float sigma;
  float rgb[3];
};

/// The packet's rays plus what traversal needs per ray.
struct Packet {
  static constexpr int kMaxRuns = 24;  ///< sample runs per ray; more are merged into the last
  MarchRays rays;
  ProjectRays reduced;         ///< the projection modes' reductions
  double eye[3][kPacketRays];  ///< index-space ray origin before rebasing, for the frustum test
  double invDir[3][kPacketRays];
  alignas(64) float inv[3][kPacketRays];
  int pixel[kPacketRays];  ///< the ray's pixel from the packet's corner: x + kPacket y
  double t0[kPacketRays], t1[kPacketRays];  ///< the ray's box interval (differential lattice)
  /// The ray's part in the clipped region, in tau (0 and +inf without clipping): only samples
  /// with clipLo <= tau_k <= clipHi count (docs/rendering-model.md, section 9).
  float clipLo[kPacketRays], clipHi[kPacketRays];
  std::int32_t kEnd[kPacketRays];  ///< the first sample past clipHi: runs end there
  /// The opaque slice the ray meets first, at clipHi (its counted interval ends there), -1 for
  /// none (docs/rendering-model.md, section 12).
  std::int8_t slice[kPacketRays];
  float* lattice = nullptr;  ///< differential sampling: rows of sample taus
  std::int32_t latticeStride = 0;
  std::uint64_t live = 0;  ///< bit r: ray r exists and has not terminated
  bool done(int r) const { return !((live >> r) & 1); }  ///< for rays below count
  int runs[kPacketRays];                                 ///< runs collected per ray
  float lastExit[kPacketRays];                           ///< exit tau of the ray's last leaf ...
  std::int32_t lastEnd[kPacketRays];  ///< ... and the first sample at or after it
  std::int32_t run[kPacketRays][kMaxRuns][2];
  /// Per run: integrated in closed form (a constant sub-volume), with runForm, or marched.
  bool runClosed[kPacketRays][kMaxRuns];
  ClosedForm runForm[kPacketRays][kMaxRuns];
  int count = 0;
};

struct Counters {
  std::uint64_t rays = 0, samples = 0, lattice = 0, nodes = 0, empty = 0, leaves = 0,
                terminated = 0;
  std::uint64_t constant = 0;  ///< segments integrated in closed form
};

/// Sets up the rays of the packet whose top left pixel is (px0, py0): those of its pixels
/// inside the frame whose rays meet the volume's box, rebased to their entry.
void setupRays(const FrameContext& ctx, int px0, int py0, Packet& p, Counters& c);

/// Composites each ray's opaque slice under what it holds, once the packet is traced
/// (docs/rendering-model.md, section 12): C + (1 - A) c_slice, A = 1.
void compositeSlices(const FrameContext& ctx, Packet& p);

/// Each ray's isosurface hit, once the packet is traced (docs/rendering-model.md, section 11):
/// its crossing bisected, lit with c(V) at the surface's opacity; rays without one stay clear.
void shadeIsosurface(const FrameContext& ctx, Packet& p);

/// Differential sampling (docs/rendering-model.md, section 4): each ray's row of sample taus, into
/// `buffer`.
void buildLattice(const Sampling& s, Packet& p, std::vector<float>& buffer);

/// Traces the packet's rays through the frame (traversal, marching, closed forms), compositing
/// into p.rays.rgba; returns the lattice samples of its rays up to where each stopped (those
/// not marched were skipped).
std::uint64_t tracePacket(const FrameContext& ctx, Packet& p, Counters& c);

}  // namespace voxplore
