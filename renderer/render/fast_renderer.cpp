#include "render/fast_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <limits>
#include <memory>
#include <mutex>

#include "core/error.h"
#include "core/timing.h"
#include "kernels/dispatch.h"
#include "kernels/leaf_spans.h"
#include "kernels/march.h"
#include "kernels/ray_setup.h"
#include "render/arena.h"

namespace voxplore {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kPacket = 8;  // 8x8 rays

/// Flush denormals to zero (and treat them as zero) while a render task runs.
class DenormalsAreZero {
 public:
  DenormalsAreZero() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040); }
  ~DenormalsAreZero() { _mm_setcsr(saved_); }

 private:
  unsigned saved_;
};

/// Everything the packets of one frame share, read-only.
struct FrameContext {
  const Bvh* bvh;
  const TfTables* tables;
  const FrameParams* frame;
  MarchParams march;
  MarchFn kernel;
  LeafSpansFn spans;
  RaySetupFn raySetup;
  RaySetupParams rays;  ///< the camera and the volume's frame for raySetup
  bool useBvh;
  PixelRect pixels;  ///< no ray outside these pixels meets the volume's box
  float deltaP;
  float spacing[3];
  bool constantPossible;  ///< unlit, post-classified, and the TF has a plateau somewhere
};

/// The packet's rays plus what traversal needs per ray.
struct Packet {
  static constexpr int kMaxRuns = 24;  ///< sample runs per ray; more are merged into the last
  MarchRays rays;
  double eye[3][kPacketRays];  ///< index-space ray origin before rebasing, for the frustum test
  double invDir[3][kPacketRays];
  alignas(64) float inv[3][kPacketRays];
  int pixel[kPacketRays];  ///< the ray's pixel from the packet's corner: x + kPacket y
  double t0[kPacketRays], t1[kPacketRays];  ///< the ray's box interval (differential lattice)
  float* lattice = nullptr;                 ///< differential sampling: rows of sample taus
  std::int32_t latticeStride = 0;
  std::uint64_t live = 0;  ///< bit r: ray r exists and has not terminated
  bool done(int r) const { return !((live >> r) & 1); }  ///< for rays below count
  int runs[kPacketRays];                                 ///< runs collected per ray
  float lastExit[kPacketRays];                           ///< exit tau of the ray's last leaf ...
  std::int32_t lastEnd[kPacketRays];  ///< ... and the first sample at or after it
  std::int32_t run[kPacketRays][kMaxRuns][2];
  /// Constant runs: sigma >= 0 and colour of the closed form; sigma < 0 marks a marched run.
  float runSigma[kPacketRays][kMaxRuns];
  float runRgb[kPacketRays][kMaxRuns][3];
  int count = 0;
};

struct Counters {
  std::uint64_t rays = 0, samples = 0, lattice = 0, nodes = 0, empty = 0, leaves = 0,
                terminated = 0;
  std::uint64_t constant = 0;  ///< segments integrated in closed form
};

class PacketTracer {
 public:
  PacketTracer(const FrameContext& ctx, Packet& p, Counters& c)
      : ctx_(ctx), p_(p), c_(c), march_(ctx.march) {
    march_.lattice = p.lattice;
    march_.latticeStride = p.latticeStride;
  }

  /// First sample index k of ray r with tau_k >= tau (uniform lattice or the ray's own row).
  std::int32_t firstAt(int r, float tau) const {
    if (!march_.lattice) return firstSampleAtOrAfter(tau, p_.rays.jitter[r], march_.dt);
    const float* row = march_.lattice + std::size_t(r) * std::size_t(march_.latticeStride);
    return static_cast<std::int32_t>(std::lower_bound(row, row + march_.latticeStride, tau) - row);
  }

  /// The lattice samples of the packet's rays up to where each stopped (its termination, or its
  /// end); those not marched were skipped. The rays that ran to their end take the SIMD box
  /// test against the whole volume (its first sample at or after the ray's length, as
  /// firstAt computes it, for all of them at once: one by one, 1% of the MRI frame's profile).
  std::uint64_t latticeSamples() {
    std::uint64_t total = 0, open = 0;
    for (int r = 0; r < p_.count; ++r) {
      if (p_.done(r))
        total += static_cast<std::uint64_t>(p_.rays.next[r]);
      else
        open |= std::uint64_t{1} << r;
    }
    if (march_.lattice) {  // (each ray's own row)
      for (; open; open &= open - 1) {
        const int r = std::countr_zero(open);
        total += static_cast<std::uint64_t>(firstAt(r, p_.rays.len[r]));
      }
      return total;
    }
    if (!open) return total;
    const float lo[3] = {-kInf, -kInf, -kInf}, hi[3] = {kInf, kInf, kInf};
    ctx_.spans(p_.rays, p_.inv, p_.count, open, lo, hi, nullptr, march_.dt, true, &spans_);
    for (std::uint64_t hit = open & spans_.hitBits; hit; hit &= hit - 1)
      total += static_cast<std::uint64_t>(spans_.ke[std::countr_zero(hit)]);
    return total;
  }

  void run() {
    if (!ctx_.useBvh) {
      // The whole volume as one leaf.
      int n = 0;
      for (int r = 0; r < p_.count; ++r) {
        const std::int32_t end = firstAt(r, p_.rays.len[r]);
        if (end > 0) jobs_[n++] = {r, 0, end};
      }
      march(n);
      return;
    }
    // Group rays by direction signs so front-to-back order is the same for every ray of a group.
    int groups[8][kPacketRays];
    int sizes[8] = {0};
    for (int r = 0; r < p_.count; ++r) {
      const int g = (p_.rays.dir[0][r] < 0 ? 1 : 0) | (p_.rays.dir[1][r] < 0 ? 2 : 0) |
                    (p_.rays.dir[2][r] < 0 ? 4 : 0);
      groups[g][sizes[g]++] = r;
    }
    for (int g = 0; g < 8; ++g)
      if (sizes[g] > 0) traverse(groups[g], sizes[g], g);
    flush();
  }

 private:
  /// Marches the runs collected so far, round by round: a ray's runs are in front-to-back order,
  /// so round i holds each live ray's i-th run and the SIMD lanes see long, merged runs. Rays
  /// that terminate drop out of the traversal that follows.
  void flush() {
    for (int round = 0;; ++round) {
      int n = 0;
      bool more = false;
      for (std::uint64_t live = p_.live; live; live &= live - 1) {
        const int r = std::countr_zero(live);
        if (p_.runs[r] <= round) continue;
        more = true;
        const std::int32_t k0 = std::max(p_.run[r][round][0], p_.rays.next[r]);
        const std::int32_t k1 = p_.run[r][round][1];
        if (k0 >= k1) continue;
        if (p_.runSigma[r][round] >= 0.0f)
          integrateConstant(r, k0, k1, p_.runSigma[r][round], p_.runRgb[r][round]);
        else
          jobs_[n++] = {r, k0, k1};
      }
      if (!more) break;
      march(n);
    }
    for (int r = 0; r < p_.count; ++r) p_.runs[r] = 0;
    pending_ = 0;
  }

  /// Per-axis plane of brick boundary b, with the volume's outer faces at infinity (the ray's
  /// [0, len) interval clips there), so leaf intervals partition each ray exactly.
  float lowPlane(int a, int b) const { return b == 0 ? -kInf : ctx_.bvh->plane(a, b); }
  float highPlane(int a, int b) const {
    return b == ctx_.bvh->bricks()[a] ? kInf : ctx_.bvh->plane(a, b);
  }

  /// A node's box planes per axis, the volume's outer faces at infinity.
  struct Planes {
    float lo[3], hi[3];
  };
  Planes planesOf(const BvhNode& n) const {
    Planes p;
    for (int a = 0; a < 3; ++a) {
      p.lo[a] = lowPlane(a, n.lo[a]);
      p.hi[a] = highPlane(a, n.hi[a]);
    }
    return p;
  }

  /// The ray's half-open interval [tn, tf) inside the box, clipped to [0, len).
  bool interval(int r, const Planes& pl, float* tn, float* tf) const {
    float lo = 0.0f, hi = p_.rays.len[r];
    for (int a = 0; a < 3; ++a) {
      const float o = p_.rays.o[a][r];
      const float d = p_.rays.dir[a][r];
      if (d == 0.0f) {
        if (!(o >= pl.lo[a] && o < pl.hi[a]))
          return false;  // parallel: inside the half-open slab or not
        continue;
      }
      const float inv = p_.inv[a][r];
      float t0 = (pl.lo[a] - o) * inv, t1 = (pl.hi[a] - o) * inv;
      if (d < 0) std::swap(t0, t1);
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
    }
    *tn = lo;
    *tf = hi;
    return lo < hi;
  }

  /// Interval bounds of a group's rays (unrebased): origins and inverse directions per axis.
  struct Frustum {
    double eLo[3], eHi[3], iLo[3], iHi[3];
    bool use[3];  ///< false where a ray of the group runs parallel to the axis
  };

  Frustum frustumOf(const int* ids, int m) const {
    Frustum f;
    for (int a = 0; a < 3; ++a) {
      f.eLo[a] = f.iLo[a] = std::numeric_limits<double>::infinity();
      f.eHi[a] = f.iHi[a] = -std::numeric_limits<double>::infinity();
      f.use[a] = true;
      for (int i = 0; i < m; ++i) {
        const int r = ids[i];
        const double inv = p_.invDir[a][r];
        if (!std::isfinite(inv)) f.use[a] = false;
        f.eLo[a] = std::min(f.eLo[a], p_.eye[a][r]);
        f.eHi[a] = std::max(f.eHi[a], p_.eye[a][r]);
        f.iLo[a] = std::min(f.iLo[a], inv);
        f.iHi[a] = std::max(f.iHi[a], inv);
      }
    }
    return f;
  }

  /// Interval arithmetic over the whole group: true when no ray of it can meet the node's box
  /// (widened by a margin far above single-precision error, so the cull is always safe).
  bool frustumMisses(const Frustum& f, const BvhNode& n) const {
    constexpr double kInfD = std::numeric_limits<double>::infinity();
    constexpr double kMargin = 1e-3;
    double enter = -kInfD, leave = kInfD;
    for (int a = 0; a < 3; ++a) {
      if (!f.use[a]) continue;
      // t at a plane p is (p - e) * inv over e in [eLo, eHi] and inv in [iLo, iHi] (one sign).
      auto range = [&](double p, double* tmin, double* tmax) {
        const double c[4] = {(p - f.eLo[a]) * f.iLo[a], (p - f.eLo[a]) * f.iHi[a],
                             (p - f.eHi[a]) * f.iLo[a], (p - f.eHi[a]) * f.iHi[a]};
        *tmin = std::min({c[0], c[1], c[2], c[3]});
        *tmax = std::max({c[0], c[1], c[2], c[3]});
      };
      const bool positive = f.iLo[a] > 0;
      // The outer faces of the volume do not bound a node (the ray's own [t0, t1) does).
      if (n.lo[a] != 0) {
        double tmin, tmax;
        range(ctx_.bvh->plane(a, n.lo[a]) - kMargin, &tmin, &tmax);
        if (positive)
          enter = std::max(enter, tmin);
        else
          leave = std::min(leave, tmax);
      }
      if (n.hi[a] != ctx_.bvh->bricks()[a]) {
        double tmin, tmax;
        range(ctx_.bvh->plane(a, n.hi[a]) + kMargin, &tmin, &tmax);
        if (positive)
          leave = std::min(leave, tmax);
        else
          enter = std::max(enter, tmin);
      }
    }
    return enter > leave || leave < 0.0;
  }

  /// The node box's diagonal in world units: the longest segment a ray can have inside it.
  float diagonal(const BvhNode& n) const {
    float d2 = 0;
    for (int a = 0; a < 3; ++a) {
      const float e = (ctx_.bvh->plane(a, n.hi[a]) - ctx_.bvh->plane(a, n.lo[a])) * ctx_.spacing[a];
      d2 += e * e;
    }
    return std::sqrt(d2);
  }

  void traverse(const int* ids, int m, int signs) {
    struct Entry {
      std::uint32_t node;
      int first;
    };
    Entry stack[64];
    int depth = 0;
    std::uint32_t node = 0;
    int first = 0;
    const auto& nodes = ctx_.bvh->nodes();
    const TfTables& T = *ctx_.tables;
    const std::uint8_t* cls = T.nodeClass.data();
    const Frustum frustum = frustumOf(ids, m);
    group_ = 0;
    for (int i = 0; i < m; ++i) {
      group_ |= std::uint64_t{1} << ids[i];
      index_[ids[i]] = i;
    }
    while (true) {
      bool visit = true;
      ++c_.nodes;
      if (cls[node] & TfTables::kNodeEmpty) {
        ++c_.empty;
        visit = false;
      }
      // Speculative descent through nodes with one empty child.
      while (visit && nodes[node].child() != 0) {
        const std::uint32_t c = nodes[node].child();
        const bool e0 = cls[c] & TfTables::kNodeEmpty, e1 = cls[c + 1] & TfTables::kNodeEmpty;
        if (e0 && e1) {
          c_.empty += 2;
          visit = false;
        } else if (e0) {
          ++c_.empty;
          node = c + 1;
        } else if (e1) {
          ++c_.empty;
          node = c;
        } else {
          break;
        }
      }
      if (visit) {
        const BvhNode& n = nodes[node];
        const Planes pl = planesOf(n);
        // First active ray: the stored one if it still hits; if not, the frustum test may
        // discard the whole group, else the next ray that hits.
        first = nextLive(ids, m, first);
        if (first < m && !hits(ids[first], pl)) {
          if (frustumMisses(frustum, n)) {
            first = m;
          } else {
            // Every ray against the box at once (the same arithmetic as hits()).
            ctx_.spans(p_.rays, p_.inv, p_.count, groupFrom(ids, m, first + 1) & p_.live, pl.lo,
                       pl.hi, nullptr, march_.dt, false, &spans_);
            first = nextLive(ids, m, first + 1, spans_.hitBits);
          }
        }
        if (first < m) {
          // A constant sub-volume is integrated in closed form (unlit, post-classified frames).
          float sigma, rgb[3];
          if (constantAllowed_ &&
              T.constant(n.vmin, n.vmax, diagonal(n), ctx_.deltaP, &sigma, rgb)) {
            leaf(ids, m, first, pl, sigma, rgb);
            first = nextLive(ids, m, first);
            goto next;
          }
          // A node with no empty part, or too little to pay for descending, is marched whole.
          if (n.child() != 0 &&
              (constantAllowed_ || !(cls[node] & (TfTables::kNodeFull | TfTables::kNodeDense)))) {
            const int axis = n.axis();
            const std::uint32_t front = (signs >> axis) & 1 ? n.child() + 1 : n.child();
            const std::uint32_t back = front == n.child() ? n.child() + 1 : n.child();
            stack[depth++] = {back, first};
            node = front;
            continue;
          }
          if (n.child() != 0) {
            // Over the box of its leaves' boxes (outside it every cell's corners have opacity 0).
            leaf(ids, m, first, boxPlanes(n, pl, T.nodeBox[node]));
          } else {
            // A leaf is marched only over the box of cells its empty slabs and blocks leave
            // (never empty here: such a leaf is classified empty), each ray's span trimmed to
            // the blocks that can contribute where the box meets some that cannot.
            const std::size_t brick = ctx_.bvh->brickIndex(n);
            const std::uint64_t occupied = T.leafOccupancy[brick];
            const bool trim = occupied != TfTables::kAllBlocks;
            LeafOccupancy occ;
            if (trim) occ = occupancyOf(n, occupied);
            leaf(ids, m, first, boxPlanes(n, pl, T.nodeBox[node]), -1.0f, nullptr,
                 trim ? &occ : nullptr);
          }
          // Drop terminated rays from the front of the group.
          first = nextLive(ids, m, first);
        }
      }
    next:
      // Pop the next subtree that still has a live ray.
      do {
        if (depth == 0) return;
        --depth;
        node = stack[depth].node;
        first = nextLive(ids, m, stack[depth].first);
      } while (first >= m);
    }
  }

  /// The leafSpans view of a leaf's blocks under occupancy bits `mask`.
  LeafOccupancy occupancyOf(const BvhNode& n, std::uint64_t mask) const {
    const Bvh& bvh = *ctx_.bvh;
    LeafOccupancy occ;
    for (int a = 0; a < 3; ++a) {
      occ.origin[a] = bvh.plane(a, n.lo[a]);
      occ.blocks[a] = bvh.brickBlocks(a, n.lo[a]);
    }
    occ.size = float(bvh.blockSize());
    occ.mask = mask;
    return occ;
  }

  /// A node's planes shrunk to its box (TfTables::nodeBox: for a leaf the box of cells its empty
  /// slabs and blocks leave, for an inner node that of its leaves' boxes); faces the box shares
  /// with the node keep the node's planes (infinite at the volume's outer faces).
  Planes boxPlanes(const BvhNode& n, const Planes& node, const NodeBox& box) const {
    Planes p = node;
    for (int a = 0; a < 3; ++a) {
      if (box.lo[a] > ctx_.bvh->plane(a, n.lo[a])) p.lo[a] = box.lo[a];
      if (box.hi[a] < ctx_.bvh->plane(a, n.hi[a])) p.hi[a] = box.hi[a];
    }
    return p;
  }

  /// Asks for the voxels the packet's live rays read inside a box, as their runs are queued:
  /// the kernel reads them at the next flush, by when they have arrived, instead of stalling
  /// its gathers on them (without it the MRI frame takes 17% longer). The box is the one
  /// around the rays' segments in it (entry and exit points, and the trilinear stencil's far
  /// corner), so a packet crossing a large node asks only for its own part.
  void prefetchSpans(const Planes& pl) const {
    Planes box;
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = spans_.boxLo[a];  // (leafSpans finds the box with the spans)
      box.hi[a] = spans_.boxHi[a];
    }
    if (!(box.lo[0] <= box.hi[0])) return;
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = std::max(box.lo[a], pl.lo[a]);
      box.hi[a] = std::min(box.hi[a] + 1.0f, pl.hi[a]);
    }
    prefetch(box);
  }

  /// Asks for a box's voxels with prefetcht0 (into L1, and L2 on the way; rows lo..hi per axis);
  /// boxes of more than kPrefetchRows rows are left to the hardware. With prefetcht1 (L2 only on
  /// this CPU) the MRI frame took 3–5% longer, though a flush's boxes add up to more than L1
  /// holds: measured, not explained.
  void prefetch(const Planes& pl) const {
    const MarchVolume& v = ctx_.march.vol;
    int lo[3], hi[3];
    std::int64_t rows = 1;
    for (int a = 0; a < 3; ++a) {
      // Infinite planes stand for the volume's outer faces; the stencil's far corner included.
      lo[a] = static_cast<int>(std::max(pl.lo[a], 0.0f));
      hi[a] = static_cast<int>(std::min(pl.hi[a], v.maxIndex[a]));
      if (a > 0) rows *= hi[a] - lo[a] + 1;
    }
    if (rows > kPrefetchRows) return;
    const std::int64_t size = static_cast<std::int64_t>(voxelSize(v.type));
    const std::int64_t bytes = (hi[0] - lo[0] + 1) * size;
    const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(v.data);
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y) {
        const std::uintptr_t row =
            base + std::uintptr_t((z * v.stride[2] + y * v.stride[1] + lo[0]) * size);
        if (bytes <= 64) {
          // The row's first and last byte: its one or two cache lines without a branch that
          // mispredicts row by row.
          _mm_prefetch(reinterpret_cast<const char*>(row), _MM_HINT_T0);
          _mm_prefetch(reinterpret_cast<const char*>(row + std::uintptr_t(bytes - 1)), _MM_HINT_T0);
          continue;
        }
        for (std::uintptr_t line = row & ~std::uintptr_t{63}; line < row + std::uintptr_t(bytes);
             line += 64)
          _mm_prefetch(reinterpret_cast<const char*>(line), _MM_HINT_T0);
      }
  }

  bool hits(int r, const Planes& pl) const {
    float tn, tf;
    return interval(r, pl, &tn, &tf);
  }

  /// The closed form of a constant sub-volume over the segments of samples [k0, k1):
  /// alpha = 1 - exp(-sigma * length), colour c * alpha (renderer-notes.md).
  void integrateConstant(int r, std::int32_t k0, std::int32_t k1, float sigma, const float rgb[3]) {
    const float j = p_.rays.jitter[r];
    const float length =
        std::min(sampleTau(march_, r, k1, j), p_.rays.len[r]) - sampleTau(march_, r, k0, j);
    const float alpha = -std::expm1(-sigma * length);
    float& A = p_.rays.rgba[3][r];
    const float w = (1.0f - A) * alpha;
    for (int c = 0; c < 3; ++c) p_.rays.rgba[c][r] += w * rgb[c];
    A += w;
    p_.rays.next[r] = k1;
    ++c_.constant;
    if (A >= ctx_.march.termination && !p_.done(r)) finish(r);
  }

  /// Adds samples [k0, k1) to the ray's runs (marched when sigma < 0, else a constant run),
  /// merging marched runs that touch, or (post-classified) that only kMergeGap samples of
  /// empty space part; marches what is pending when the ray has no room left.
  void addRun(int r, std::int32_t k0, std::int32_t k1, float sigma = -1.0f,
              const float* rgb = nullptr) {
    int& n = p_.runs[r];
    if (sigma < 0 && n > 0 && p_.runSigma[r][n - 1] < 0 && k0 <= p_.run[r][n - 1][1] + mergeGap_) {
      p_.run[r][n - 1][1] = std::max(p_.run[r][n - 1][1], k1);
      return;
    }
    if (n == Packet::kMaxRuns) {
      flush();
      if (p_.done(r)) return;
    }
    p_.run[r][n][0] = k0;
    p_.run[r][n][1] = k1;
    p_.runSigma[r][n] = sigma;
    if (rgb)
      for (int c = 0; c < 3; ++c) p_.runRgb[r][n][c] = rgb[c];
    ++n;
  }

  /// Queues the runs of the group's live rays in a box (sigma < 0: marched, else a constant
  /// run); with `occ` (uniform lattice only) the spans are trimmed to the leaf's occupied
  /// blocks.
  void leaf(const int* ids, int m, int first, const Planes& pl, float sigma = -1.0f,
            const float* rgb = nullptr, const LeafOccupancy* occ = nullptr) {
    if (sigma < 0) ++c_.leaves;
    if (!march_.lattice) {
      // Uniform lattice: every ray's span at once (SIMD), then the live ones' runs.
      const std::uint64_t want = groupFrom(ids, m, first) & p_.live;
      ctx_.spans(p_.rays, p_.inv, p_.count, want, pl.lo, pl.hi, occ, march_.dt, true, &spans_);
      std::uint64_t rays = want & spans_.hitBits;
      if (sigma < 0) prefetchSpans(pl);
      for (; rays; rays &= rays - 1) {
        const int r = std::countr_zero(rays);
        if (p_.done(r)) continue;  // (a flush in addRun may end rays)
        const std::int32_t ks = spans_.ks[r], ke = spans_.ke[r];
        // With pre-integration the sample before the leaf has its segment end inside it.
        const std::int32_t k0 = ctx_.march.preIntegration ? std::max(ks - 1, 0) : ks;
        if (k0 < ke) {
          addRun(r, k0, ke, sigma, rgb);
          pending_ += sigma < 0 ? ke - k0 : 1;
        }
      }
      if (pending_ >= kFlushSamples) flush();
      return;
    }
    if (sigma < 0) prefetch(pl);
    for (std::uint64_t rays = groupFrom(ids, m, first) & p_.live; rays; rays &= rays - 1) {
      const int r = std::countr_zero(rays);
      float tn, tf;
      if (p_.done(r) || !interval(r, pl, &tn, &tf)) continue;  // (a flush may end rays)
      // Leaves along a ray meet at one plane time: the last leaf's end is this one's start.
      const std::int32_t ks = tn == p_.lastExit[r] ? p_.lastEnd[r] : firstAt(r, tn);
      const std::int32_t ke = firstAt(r, tf);
      p_.lastExit[r] = tf;
      p_.lastEnd[r] = ke;
      // With pre-integration the sample before the leaf has its segment end inside it.
      const std::int32_t k0 = ctx_.march.preIntegration ? std::max(ks - 1, 0) : ks;
      if (k0 < ke) {
        addRun(r, k0, ke, sigma, rgb);
        pending_ += sigma < 0 ? ke - k0 : 1;
      }
    }
    // Enough work for full SIMD lanes: march now, so terminated rays stop traversing.
    if (pending_ >= kFlushSamples) flush();
  }

  /// Ray r has reached the termination opacity: it leaves the traversal.
  void finish(int r) {
    p_.live &= ~(std::uint64_t{1} << r);
    ++c_.terminated;
  }

  /// Rays of the current group at index `first` of its list and after (the list is ascending).
  std::uint64_t groupFrom(const int* ids, int m, int first) const {
    return first < m ? group_ & ~((std::uint64_t{1} << ids[first]) - 1) : 0;
  }

  /// The first index at or after `first` in the group's list whose ray is live and in `also`.
  int nextLive(const int* ids, int m, int first, std::uint64_t also = ~std::uint64_t{0}) const {
    const std::uint64_t bits = groupFrom(ids, m, first) & p_.live & also;
    return bits ? index_[std::countr_zero(bits)] : m;
  }

  void march(int count) {
    if (count == 0) return;
    ctx_.kernel(march_, p_.rays, jobs_, count, &c_.samples);
    for (int i = 0; i < count; ++i) {
      const int r = jobs_[i].ray;
      if (p_.rays.rgba[3][r] >= ctx_.march.termination && !p_.done(r)) finish(r);
    }
  }

  const FrameContext& ctx_;
  Packet& p_;
  Counters& c_;
  MarchParams march_;  ///< the frame's, pointed at this packet's lattice
  MarchJob jobs_[kPacketRays];
  LeafSpans spans_;
  std::uint64_t group_ = 0;      ///< the rays of the group being traversed
  int index_[kPacketRays] = {};  ///< each of them: its index in the group's list
  std::int64_t pending_ = 0;
  const bool constantAllowed_ = ctx_.constantPossible;
  /// Samples queued before a flush marches them: 8192 (with the L1 prefetch) left the MRI
  /// frame 1–3% faster than 4096, 16384 4% slower (its rays learn later that they terminated).
  static constexpr std::int64_t kFlushSamples = 128 * kPacketRays;
  /// Marching the samples of a short stretch of empty space between two runs of a ray costs
  /// less than a second job for it (a lane refill, and another round of small kernel calls):
  /// with 64 the MRI frame's samples grow 4% and its time drops 4% lit, 2% unlit. Those
  /// samples add nothing: they lie in nodes, slabs and blocks whose opacity is 0 over their
  /// whole range (post-classification: the sample's own value). Pre-integrated segments span
  /// two samples, and one across the gap could see the opacity between their values: not
  /// merged there.
  static constexpr std::int32_t kMergeGap = 64;
  const std::int32_t mergeGap_ = ctx_.march.preIntegration ? 0 : kMergeGap;
  /// (y, z) rows of the largest box prefetched: a leaf of L = 16 has 289, the part of a dense
  /// node a packet crosses a few times that.
  static constexpr std::int64_t kPrefetchRows = 2048;
};

/// At most how many cell faces a step dt crosses: dt |w / spacing|_1 over unit world
/// directions w, at most dt |1 / spacing|_2.
double cellsPerStepAtMost(double dt, const glm::dvec3& spacing) {
  return dt * glm::length(1.0 / spacing);
}

/// Steps of at most this many cells reuse the corners of the cells a vector's lanes stay in
/// (MarchParams::reuseCorners). The MRI frame, one thread, on this machine's AVX-512: step 1/32
/// 185 -> 139 ms, 1/16 95 -> 87, 1/8 (0.22 cells) 52.8 -> 51.7, 1/4 and 1/2 no faster (at 1/2
/// 1% slower: the comparison in every pass and some lane always leaving its cell).
constexpr double kReuseCornersAt = 0.25;

void setupRays(const FrameContext& ctx, int px0, int py0, Packet& p, Counters& c) {
  const FrameParams& f = *ctx.frame;
  p.count = 0;
  RayRow row;
  for (int y = py0; y < std::min(py0 + kPacket, f.height); ++y) {
    ctx.raySetup(ctx.rays, px0, y, &row);
    // The row's rays that meet the box go to the packet's arrays field by field: a whole row
    // array to array, a partial one through the list of its hits (copied ray by ray across all
    // the fields, this was 2.0% of the MRI frame's profile; field by field 0.75%).
    int at[kPacket], n = 0;
    for (int i = 0; i < kPacket && px0 + i < f.width; ++i)
      if (row.hit[i]) at[n++] = i;
    const bool whole = n == kPacket;
    auto take = [&](auto* dst, const auto* src) {
      if (whole)
        std::copy_n(src, kPacket, dst);
      else
        for (int k = 0; k < n; ++k) dst[k] = src[at[k]];
    };
    const int r0 = p.count;
    p.count += n;
    c.rays += std::uint64_t(n);
    take(p.t0 + r0, row.t0);
    take(p.t1 + r0, row.t1);
    take(p.rays.len + r0, row.len);
    for (int a = 0; a < 3; ++a) {
      take(p.eye[a] + r0, row.eye[a]);
      take(p.invDir[a] + r0, row.invDir[a]);
      take(p.rays.o[a] + r0, row.o[a]);
      take(p.rays.dir[a] + r0, row.dir[a]);
      take(p.rays.w[a] + r0, row.w[a]);
      take(p.inv[a] + r0, row.inv[a]);
    }
    auto set = [&](auto* dst, auto value) { std::fill_n(dst, n, value); };
    for (int ch = 0; ch < 4; ++ch) set(p.rays.rgba[ch] + r0, 0.0f);
    set(p.rays.next + r0, 0);
    set(p.runs + r0, 0);
    set(p.lastExit + r0, -1.0f);
    set(p.lastEnd + r0, 0);
    for (int k = 0; k < n; ++k) {
      const int x = px0 + at[k];
      p.pixel[r0 + k] = (y - py0) * kPacket + at[k];
      p.rays.jitter[r0 + k] =
          f.sampling.jitter ? static_cast<float>(pixelJitter(x, y, f.sampling.jitterSeed)) : 0.0f;
    }
  }
  p.live = p.count == kPacketRays ? ~std::uint64_t{0} : (std::uint64_t{1} << p.count) - 1;
  // Lanes past the last ray are computed by whole-vector code (leafSpans): keep them defined.
  for (int r = p.count; r < kPacketRays; ++r) {
    for (int a = 0; a < 3; ++a) p.rays.o[a][r] = p.rays.dir[a][r] = p.inv[a][r] = 0.0f;
    p.rays.len[r] = p.rays.jitter[r] = 0.0f;
  }
}

}  // namespace

MarchVolume marchVolumeOf(const Volume& v) {
  MarchVolume m;
  m.data = v.data();
  m.type = v.type();
  for (int a = 0; a < 3; ++a) {
    m.n[a] = static_cast<std::int32_t>(v.dims()[a]);
    m.maxIndex[a] = float(v.dims()[a] - 1);
    m.maxCell[a] = float(std::max<std::int64_t>(v.dims()[a] - 2, 0));
  }
  m.stride[0] = 1;
  m.stride[1] = v.dims()[0];
  m.stride[2] = v.dims()[0] * v.dims()[1];
  return m;
}

void bindTables(MarchParams& p, const TfTables& t, const std::vector<MarchStep>& step,
                const Volume& v) {
  p.rgbs = t.rgbs.data();
  p.prefix = t.prefix.data();
  p.step = step.data();
  p.entries = t.entries;
  p.lo = t.lo;
  p.scale = t.scale;
  // The kernel's entry of value x is trunc(fma(x - lo, scale, 0.5)), monotonic in x. Its
  // trilinear steps, fma(t, b - a, a) with t in [0, 1], stray outside the voxels' range by a few
  // ulps at most; 32 ulps of margin.
  p.tuning.entriesCover = false;
  if (v.type() != VoxelType::Float32) {
    const float vmin = float(v.minValue()), vmax = float(v.maxValue());
    const float margin = std::max(std::abs(vmin), std::abs(vmax)) * 0x1p-18f;
    auto entry = [&](float x) { return std::fma(x - p.lo, p.scale, 0.5f); };
    p.tuning.entriesCover = entry(vmin - margin) > -1.0f && entry(vmax + margin) < float(p.entries);
  }
  setGradientUnits(p, v);
}

void setGradientUnits(MarchParams& p, const Volume& v) {
  // Gradients in units of the value range per smallest spacing (scale clamped to 2^+-100), so
  // that neither they nor their squares overflow or flush to zero in single precision for any
  // data scale (values of 1e-20 or 1e20) or spacing; the floor of model section 5,
  // 1e-6 * range / minSpacing, becomes 1e-6 in these units.
  const double range = v.maxValue() - v.minValue();
  const double scale = std::clamp(range > 0 ? 1.0 / range : 0x1p100, 0x1p-100, 0x1p100);
  for (int a = 0; a < 3; ++a) p.invSpacing[a] = float(v.minSpacing() / v.spacing()[a] * scale);
  p.gradientFloor = float(gradientFloor(v) * v.minSpacing() * scale);
}

namespace {
/// Differential sampling (model section 4): each ray's samples t_{k+1} = t_k + clamp(rda t_k,
/// dtMin, dtMax) from t_0 = t0 + j clamp(rda t0, ...), the reference renderer's recurrence in
/// double, stored as taus with one more entry past the end and the row padded with +inf.
void buildLattice(const Sampling& s, Packet& p, std::vector<float>& buffer) {
  auto stepAt = [&](double t) { return std::clamp(s.rda * t, s.dtMin, s.dtMax); };
  std::int64_t longest = 1;
  for (int r = 0; r < p.count; ++r) {
    std::int64_t n = 1;
    for (double t = p.t0[r] + p.rays.jitter[r] * stepAt(p.t0[r]); t < p.t1[r]; t += stepAt(t)) ++n;
    longest = std::max(longest, n);
  }
  if (longest * kPacketRays > (std::int64_t{1} << 26))
    fail("differential sampling would take ", longest, " samples on a ray; raise dtMin");
  p.latticeStride = static_cast<std::int32_t>(longest);
  buffer.resize(std::size_t(p.count) * std::size_t(longest));
  for (int r = 0; r < p.count; ++r) {
    float* row = buffer.data() + std::size_t(r) * std::size_t(longest);
    std::int64_t k = 0;
    double t = p.t0[r] + p.rays.jitter[r] * stepAt(p.t0[r]);
    for (; t < p.t1[r]; t += stepAt(t)) row[k++] = static_cast<float>(t - p.t0[r]);
    row[k++] = static_cast<float>(t - p.t0[r]);
    std::fill(row + k, row + longest, std::numeric_limits<float>::infinity());
  }
  p.lattice = buffer.data();
}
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

void classifyNodes(const Bvh& bvh, const TfTables& t, std::vector<CellBox>& boxes,
                   std::vector<std::uint64_t>& occupancy, std::vector<std::uint8_t>& classes,
                   std::vector<NodeBox>& nodeBoxes) {
  const auto& nodes = bvh.nodes();
  classes.resize(nodes.size());
  nodeBoxes.resize(nodes.size());
  const auto& bricks = bvh.bricks();
  boxes.resize(std::size_t(bricks[0]) * bricks[1] * bricks[2]);
  occupancy.resize(boxes.size());
  const int S = bvh.slabsPerAxis(), w = bvh.slabWidth();
  // Quantised levels to the TF's bins, rounding outward as TfTables::empty does.
  std::array<std::uint8_t, 256> binLow{}, binHigh{};
  for (int l = 0; l < 256; ++l) {
    binLow[std::size_t(l)] = std::uint8_t(t.bin(bvh.levelLow(l), TfTables::kBins));
    binHigh[std::size_t(l)] = std::uint8_t(t.bin(bvh.levelHigh(l), TfTables::kBins));
  }
  // lastEmpty[l]: the highest level h with [l, h] empty (l - 1 when none): a range's
  // emptiness in one lookup. Non-decreasing in l (a part of an empty range is empty), so one
  // sweep finds them all.
  std::array<int, 256> lastEmpty{};
  for (int l = 0, h = -1; l < 256; ++l) {
    h = std::max(h, l - 1);
    while (h < 255 && t.emptyBins(binLow[std::size_t(l)], binHigh[std::size_t(h + 1)])) ++h;
    lastEmpty[std::size_t(l)] = h;
  }
  auto emptySlab = [&](SlabRange r) { return r.lo > r.hi || r.hi <= lastEmpty[r.lo]; };
  const int B = bvh.blockSize(), nB = bvh.blocksPerAxis();
  // The box of a leaf's cells outside its empty slabs, and its occupied blocks (their box
  // shrinks it further); no occupied block leaves the box empty.
  auto leafBox = [&](const BvhNode& n, CellBox& box, std::uint64_t& occupied) {
    const std::size_t brick = bvh.brickIndex(n);
    const SlabRange* slabs = bvh.slabs(brick);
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
      box.hi[a] = std::uint8_t(std::min((last + 1) * w, bvh.brickCells(a, n.lo[a])));
    }
    if (nB == 0) return;
    const SlabRange* blocks = bvh.blocks(brick);
    const int nb[3] = {bvh.brickBlocks(0, n.lo[0]), bvh.brickBlocks(1, n.lo[1]),
                       bvh.brickBlocks(2, n.lo[2])};
    std::uint64_t mask = 0;
    for (int z = 0; z < nb[2]; ++z)
      for (int y = 0; y < nb[1]; ++y) {
        const SlabRange* row = blocks + nB * (y + nB * z);
        const int shift = 4 * y + 16 * z;
        for (int x = 0; x < nb[0]; ++x)
          if (!emptySlab(row[x])) mask |= std::uint64_t{1} << (x + shift);
      }
    if (mask == 0) {
      box.lo[0] = 255;
      return;
    }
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
          std::min(box.hi[a], std::uint8_t(std::min((hi + 1) * B, bvh.brickCells(a, n.lo[a]))));
      if (box.lo[a] >= box.hi[a]) {
        box.lo[0] = 255;
        return;
      }
    }
    // The blocks the box meets; when all of them are marked the walk could trim nothing.
    std::uint64_t inBox = 0;
    for (int z = box.lo[2] / B; z <= (box.hi[2] - 1) / B; ++z)
      for (int y = box.lo[1] / B; y <= (box.hi[1] - 1) / B; ++y)
        for (int x = box.lo[0] / B; x <= (box.hi[0] - 1) / B; ++x)
          inBox |= std::uint64_t{1} << (x + 4 * y + 16 * z);
    occupied = (mask & inBox) == inBox ? TfTables::kAllBlocks : mask;
  };
  // The box of a leaf whose opacity is above 0 all over its range: the whole brick.
  auto wholeBrick = [&](const BvhNode& n, CellBox& box, std::uint64_t& occupied) {
    for (int a = 0; a < 3; ++a) {
      box.lo[a] = 0;
      box.hi[a] = std::uint8_t(bvh.brickCells(a, n.lo[a]));
    }
    occupied = TfTables::kAllBlocks;
  };
  auto cellsOf = [&](const BvhNode& n) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a)
      cells *= std::max(1.0f, bvh.plane(a, n.hi[a]) - bvh.plane(a, n.lo[a]));
    return cells;
  };
  // Below a full node every node is full (its range is a part of the node's) and so dense,
  // and every leaf's box is its whole brick: no range or slab need be looked at.
  auto fill = [&](auto&& self, std::uint32_t i) -> void {
    const BvhNode& n = nodes[i];
    for (int a = 0; a < 3; ++a) {
      nodeBoxes[i].lo[a] = bvh.plane(a, n.lo[a]);
      nodeBoxes[i].hi[a] = bvh.plane(a, n.hi[a]);
    }
    if (n.child() == 0) {
      classes[i] = TfTables::kNodeFull;
      const std::size_t brick = bvh.brickIndex(n);
      wholeBrick(n, boxes[brick], occupancy[brick]);
      return;
    }
    classes[i] = TfTables::kNodeFull | TfTables::kNodeDense;
    self(self, n.child());
    self(self, n.child() + 1);
  };
  // Depth first, children before their parent, the two subtrees of each node of the top
  // kParallelDepth levels in parallel; a node empty by its range ends the descent (no traversal
  // reads below it). Returns the cells inside the boxes of the leaves under node i.
  constexpr int kParallelDepth = 6;
  auto classify = [&](auto&& self, std::uint32_t i, int depth) -> double {
    const BvhNode& n = nodes[i];
    const bool full = t.full(n.vmin, n.vmax);
    bool empty = t.empty(n.vmin, n.vmax), dense = false;
    double boxed = 0.0;
    if (empty) {
      // Nothing below is read, nothing below is classified.
    } else if (full && depth >= kParallelDepth) {
      // (Nearer the root a full node still splits, so its subtrees fill in parallel.)
      fill(fill, i);
      return cellsOf(n);
    } else if (n.child() == 0) {
      const std::size_t brick = bvh.brickIndex(n);
      CellBox& box = boxes[brick];
      if (full) {
        wholeBrick(n, box, occupancy[brick]);
      } else {
        leafBox(n, box, occupancy[brick]);
      }
      empty = box.empty();
      if (!empty) boxed = markedCells(bvh, n, box, occupancy[brick]);
      for (int a = 0; a < 3; ++a) {
        nodeBoxes[i].lo[a] = empty ? kInf : bvh.plane(a, n.lo[a]) + float(box.lo[a]);
        nodeBoxes[i].hi[a] = empty ? -kInf : bvh.plane(a, n.lo[a]) + float(box.hi[a]);
      }
    } else {
      const std::uint32_t c = n.child();
      double b0 = 0.0, b1 = 0.0;
      if (depth < kParallelDepth) {
        tbb::parallel_invoke([&] { b0 = self(self, c, depth + 1); },
                             [&] { b1 = self(self, c + 1, depth + 1); });
      } else {
        b0 = self(self, c, depth + 1);
        b1 = self(self, c + 1, depth + 1);
      }
      boxed = b0 + b1;
      empty = classes[c] & classes[c + 1] & TfTables::kNodeEmpty;
      NodeBox& b = nodeBoxes[i];
      for (int a = 0; a < 3; ++a) {
        b.lo[a] = kInf;
        b.hi[a] = -kInf;
        for (std::uint32_t ch : {c, c + 1}) {
          if (classes[ch] & TfTables::kNodeEmpty) continue;
          b.lo[a] = std::min(b.lo[a], nodeBoxes[ch].lo[a]);
          b.hi[a] = std::max(b.hi[a], nodeBoxes[ch].hi[a]);
        }
      }
      dense = !empty && boxed >= TfTables::kDenseFraction * cellsOf(n);
      if (empty) boxed = 0.0;
    }
    classes[i] =
        std::uint8_t((empty ? TfTables::kNodeEmpty : 0) | (full ? TfTables::kNodeFull : 0) |
                     (dense ? TfTables::kNodeDense : 0));
    return boxed;
  };
  if (!nodes.empty()) classify(classify, 0, 0);
}

FastRenderer::FastRenderer(const Volume& volume, int leafSize, const Progress& progress)
    : volume_(volume), bvh_(volume, leafSize, progress) {}

std::shared_ptr<const TfTables> FastRenderer::tablesFor(const TransferFunction& tf, double u,
                                                        double* buildMs) {
  *buildMs = 0.0;
  if (!tables_ || tablesU_ != u || !(tf == tablesTf_)) {
    // Rebuilt in place unless a frame plan still reads the old tables.
    if (!tables_ || tables_.use_count() > 1) tables_ = std::make_shared<TfTables>();
    // The last plan that read the old tables released them with an acq_rel decrement; this
    // fence orders its reads before the rebuild below.
    std::atomic_thread_fence(std::memory_order_acquire);
    rebuildTfTables(*tables_, tf, u, volume_.minValue(), volume_.maxValue());
    const auto start = Clock::now();
    classifyNodes(bvh_, *tables_, leafBoxes_, tables_->leafOccupancy, tables_->nodeClass,
                  tables_->nodeBox);
    tables_->buildMs += msSince(start);
    tablesTf_ = tf;
    tablesU_ = u;
    *buildMs = tables_->buildMs;
  }
  return tables_;
}

/// A frame ready to render: its own copy of the parameters and of the step-opacity table, the
/// shared TF tables, and the context every packet reads.
struct FramePlan {
  FrameParams frame;
  std::shared_ptr<const TfTables> tables;
  std::vector<MarchStep> step;
  FrameContext ctx{};
  double tablesMs = 0.0;
};

std::shared_ptr<const FramePlan> FastRenderer::plan(const FrameParams& f, bool useBvh,
                                                    KernelKind kernel) {
  f.validate("frame");
  std::lock_guard lock(planMutex_);
  auto plan = std::make_shared<FramePlan>();
  plan->frame = f;
  const glm::dvec3 sp = volume_.spacing();
  const double u = referenceLength(f, volume_);
  plan->tables = tablesFor(f.tf, u, &plan->tablesMs);
  const TfTables& tables = *plan->tables;

  FrameContext& ctx = plan->ctx;
  ctx.bvh = &bvh_;
  ctx.tables = &tables;
  ctx.frame = &plan->frame;
  ctx.useBvh = useBvh;
  const CameraFrame camera = cameraFrame(f.camera);
  const glm::dvec3 boxMin = volume_.boxMin(), boxMax = volume_.boxMax();
  ctx.pixels = boxPixels(f.camera, camera, boxMin, boxMax, f.width, f.height);
  ctx.deltaP = float(f.sampling.deltaP);
  for (int a = 0; a < 3; ++a) ctx.spacing[a] = float(sp[a]);
  MarchParams& m = ctx.march;
  m.vol = marchVolumeOf(volume_);
  m.dt = float(f.sampling.step * u);
  m.tuning.reuseCorners = cellsPerStepAtMost(m.dt, sp) <= kReuseCornersAt;
  if (stepDt_ != double(m.dt) || plan->tablesMs > 0) {
    step_ = stepTable(tables, m.dt);
    stepDt_ = m.dt;
  }
  plan->step = step_;
  bindTables(m, tables, plan->step, volume_);
  m.termination = f.sampling.earlyTermination > 0 ? float(1.0 - f.sampling.earlyTermination) : 2.0f;
  m.preIntegration = f.sampling.preIntegration;
  m.lighting = f.lighting.mode;
  m.ka = float(f.lighting.ka);
  m.kd = float(f.lighting.kd);
  m.ks = float(f.lighting.ks);
  m.shininess = float(f.lighting.shininess);
  setGradientUnits(m, volume_);
  m.headlight = f.lighting.headlight;
  if (!f.lighting.headlight) {
    const glm::dvec3 l = fixedLightDirection(f.lighting, camera);
    for (int a = 0; a < 3; ++a) m.light[a] = float(l[a]);
  }
  // Constant sub-volumes need an unlit, post-classified frame and a TF with a plateau that
  // even a single leaf can sit on; otherwise nodes without empty parts are marched whole.
  ctx.constantPossible = false;
  if (m.lighting == LightingMode::Off && !m.preIntegration && ctx.deltaP > 0) {
    const float L = float(bvh_.leafSize());
    const float leafDiagonal =
        L * std::sqrt(ctx.spacing[0] * ctx.spacing[0] + ctx.spacing[1] * ctx.spacing[1] +
                      ctx.spacing[2] * ctx.spacing[2]);
    float sigma, rgb[3];
    for (int b = 0; b < TfTables::kBins && !ctx.constantPossible; ++b) {
      const float v = tables.binLo + (float(b) + 0.5f) / tables.binScale;
      ctx.constantPossible = tables.constant(v, v, leafDiagonal, ctx.deltaP, &sigma, rgb);
    }
  }
  const bool simd = kernel == KernelKind::Simd && simdSupports(m.vol);
  ctx.kernel = simd ? marchSimd() : &marchScalar;
  ctx.spans = simd ? leafSpansSimd() : &leafSpansScalar;
  ctx.raySetup = kernel == KernelKind::Simd ? raySetupSimd() : &raySetupScalar;
  RaySetupParams& rs = ctx.rays;
  rs.camera = f.camera;
  rs.frame = camera;
  rs.width = f.width;
  rs.height = f.height;
  for (int a = 0; a < 3; ++a) {
    rs.boxMin[a] = boxMin[a];
    rs.boxMax[a] = boxMax[a];
    rs.origin[a] = volume_.origin()[a];
    rs.invSpacing[a] = 1.0 / sp[a];
  }
  return plan;
}

void FastStats::add(const FastStats& o) {
  rays += o.rays;
  samples += o.samples;
  samplesSkipped += o.samplesSkipped;
  nodesVisited += o.nodesVisited;
  nodesEmpty += o.nodesEmpty;
  leavesMarched += o.leavesMarched;
  segmentsConstant += o.segmentsConstant;
  raysTerminated += o.raysTerminated;
}

bool FastRenderer::renderTile(const FramePlan& plan, int x0, int y0, int w, int h, Image& tile,
                              FastStats* stats, const std::atomic<bool>* cancel) {
  const FrameContext& ctx = plan.ctx;
  const FrameParams& f = plan.frame;
  if (x0 % kPacket || y0 % kPacket || x0 < 0 || y0 < 0 || w < 0 || h < 0)
    fail("a tile must start at a multiple of ", kPacket, " pixels");
  w = std::min(w, f.width - x0);
  h = std::min(h, f.height - y0);
  if (tile.width != w || tile.height != h)
    tile = Image(w, h);
  else  // rays that miss stay clear (memset: std::fill of vec4 compiled to a loop of stores)
    std::memset(static_cast<void*>(tile.pixels.data()), 0, tile.pixels.size() * sizeof(glm::vec4));
  DenormalsAreZero ftz;
  Counters c;
  Packet packet;
  std::vector<float> lattice;  // differential sampling only
  bool complete = true;
  for (int py = y0; py < y0 + h && complete; py += kPacket) {
    for (int px = x0; px < x0 + w; px += kPacket) {
      if (cancel && cancel->load(std::memory_order_relaxed)) {
        complete = false;
        break;
      }
      // Packets wholly outside the box's projection have no ray to set up.
      if (!ctx.pixels.overlaps(px, py, px + kPacket - 1, py + kPacket - 1)) continue;
      setupRays(ctx, px, py, packet, c);
      if (f.sampling.rda > 0) buildLattice(f.sampling, packet, lattice);
      PacketTracer tracer(ctx, packet, c);
      tracer.run();
      for (int r = 0; r < packet.count; ++r) {
        const int gx = px + packet.pixel[r] % kPacket, gy = py + packet.pixel[r] / kPacket;
        tile.at(gx - x0, gy - y0) =
            glm::vec4(packet.rays.rgba[0][r], packet.rays.rgba[1][r], packet.rays.rgba[2][r],
                      std::min(packet.rays.rgba[3][r], 1.0f));
      }
      c.lattice += tracer.latticeSamples();
    }
  }
  if (stats) {
    FastStats s;
    s.rays = c.rays;
    s.samples = c.samples;
    s.nodesVisited = c.nodes;
    s.nodesEmpty = c.empty;
    s.leavesMarched = c.leaves;
    s.raysTerminated = c.terminated;
    s.samplesSkipped = c.lattice > c.samples ? c.lattice - c.samples : 0;
    s.segmentsConstant = c.constant;
    stats->add(s);
  }
  return complete;
}

Image FastRenderer::render(const FrameParams& f, FastStats* stats, bool useBvh, KernelKind kernel) {
  Image image;
  render(f, image, stats, useBvh, kernel);
  return image;
}

void FastRenderer::render(const FrameParams& f, Image& image, FastStats* stats, bool useBvh,
                          KernelKind kernel) {
  const auto start = Clock::now();
  const std::shared_ptr<const FramePlan> plan = this->plan(f, useBvh, kernel);
  // Tiles of 8x8 rays in rows; the same packets whatever the thread count or tiling, so the
  // image is identical for any of them. The tiles cover the image: no pixel needs clearing.
  if (image.width != f.width || image.height != f.height ||
      image.pixels.size() != std::size_t(f.width) * std::size_t(f.height))
    image = Image(f.width, f.height);
  const int px = (f.width + kPacket - 1) / kPacket, py = (f.height + kPacket - 1) / kPacket;
  tbb::combinable<FastStats> counters;
  arenaFor(f.threads).execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, px * py),
                      [&](const tbb::blocked_range<int>& range) {
                        FastStats& c = counters.local();
                        Image tile;
                        for (int t = range.begin(); t < range.end(); ++t) {
                          const int x0 = (t % px) * kPacket, y0 = (t / px) * kPacket;
                          renderTile(*plan, x0, y0, kPacket, kPacket, tile, &c);
                          for (int y = 0; y < tile.height; ++y)
                            std::copy_n(&tile.at(0, y), tile.width, &image.at(x0, y0 + y));
                        }
                      });
  });
  if (stats) {
    *stats = FastStats{};
    counters.combine_each([&](const FastStats& c) { stats->add(c); });
    stats->tablesMs = plan->tablesMs;
    stats->renderMs = msSince(start);
  }
}

}  // namespace voxplore
