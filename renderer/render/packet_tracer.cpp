#include "render/packet_tracer.h"

#include <xmmintrin.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "render/leaf_blocks.h"

namespace voxplore {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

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
  /// firstAt computes it, for all of them at once: one by one, a visible share of a frame).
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
    clipSamples();
    if (iso_) {
      // Runs reach one sample past each node (section 11): never past the ray's last sample.
      for (int r = 0; r < p_.count; ++r) {
        p_.kEnd[r] = std::min(p_.kEnd[r], firstAt(r, p_.rays.len[r]));
        p_.reduced.crossing[r] = -1;
      }
    }
    if (projecting_) {
      std::fill_n(p_.reduced.vmax, p_.count, -kInf);
      std::fill_n(p_.reduced.vmin, p_.count, kInf);
      std::fill_n(p_.reduced.vsum, p_.count, 0.0f);
      std::fill_n(p_.reduced.vcount, p_.count, 0);
    }
    if (!ctx_.useBvh) {
      // The whole volume as one leaf.
      int n = 0;
      for (std::uint64_t live = p_.live; live; live &= live - 1) {
        const int r = std::countr_zero(live);
        const std::int32_t end = std::min(firstAt(r, p_.rays.len[r]), p_.kEnd[r]);
        if (end > p_.rays.next[r]) jobs_[n++] = {r, p_.rays.next[r], end};
      }
      march(n);
      return;
    }
    if (pruning_) {
      std::fill_n(beatHeld_, p_.count, std::numeric_limits<float>::quiet_NaN());  // (none equal)
      updateHeld();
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
    if (pruning_) visitLeaves();
    flush();
  }

 private:
  /// The samples each ray counts: from the first at or after its clipLo (where it starts, as
  /// if those before had been composited) to the last at or before its clipHi (kEnd, where
  /// its runs are cut off).
  void clipSamples() {
    if (!ctx_.clip && !ctx_.slices) {
      std::fill_n(p_.kEnd, p_.count, std::numeric_limits<std::int32_t>::max());
      return;
    }
    for (int r = 0; r < p_.count; ++r) {
      if (p_.done(r)) {
        p_.kEnd[r] = 0;
        continue;
      }
      p_.rays.next[r] = firstAt(r, p_.clipLo[r]);
      p_.kEnd[r] = firstAt(r, std::nextafter(p_.clipHi[r], kInf));
    }
  }

  /// Marches the runs collected so far, round by round: a ray's runs are in front-to-back order,
  /// so round i holds each live ray's i-th run and the SIMD lanes see long, merged runs. Rays
  /// that terminate drop out of the traversal that follows. MIP, MinIP and the isosurface give
  /// the kernel every round in one call (their kernels take several jobs of a ray at once:
  /// march.h), which keeps its lanes full where the rounds' short jobs left most idle.
  void flush() {
    const bool oneCall = pruning_ || iso_;
    int n = 0;
    for (int round = 0;; ++round) {
      if (!oneCall) n = 0;
      bool more = false;
      for (std::uint64_t live = p_.live; live; live &= live - 1) {
        const int r = std::countr_zero(live);
        if (p_.runs[r] <= round) continue;
        more = true;
        const std::int32_t k0 = std::max(p_.run[r][round][0], p_.rays.next[r]);
        const std::int32_t k1 = std::min(p_.run[r][round][1], p_.kEnd[r]);
        if (k0 >= k1) continue;
        if (p_.runClosed[r][round])
          integrateConstant(r, k0, k1, p_.runForm[r][round]);
        else
          jobs_[n++] = {r, k0, k1};
      }
      if (!more) break;
      if (!oneCall) march(n);
    }
    if (oneCall) march(n);
    for (int r = 0; r < p_.count; ++r) p_.runs[r] = 0;
    pending_ = 0;
    if (ctx_.mode == RenderMode::Mip || ctx_.mode == RenderMode::MinIp) updateHeld();
  }

  /// What every live ray of the packet already holds: the least maximum (MIP) or the greatest
  /// minimum (MinIP); a node that cannot beat it is not visited (docs/rendering-model.md,
  /// section 10).
  void updateHeld() {
    const bool mip = ctx_.mode == RenderMode::Mip;
    float held = mip ? kInf : -kInf;
    for (std::uint64_t live = p_.live; live; live &= live - 1) {
      const int r = std::countr_zero(live);
      held = mip ? std::min(held, p_.reduced.vmax[r]) : std::max(held, p_.reduced.vmin[r]);
    }
    held_ = held;
    for (std::uint64_t live = p_.live; live; live &= live - 1) {
      const int r = std::countr_zero(live);
      const float v = mip ? p_.reduced.vmax[r] : p_.reduced.vmin[r];
      if (v == beatHeld_[r]) continue;  // (unchanged since its level was found)
      beatHeld_[r] = v;
      beat_[r] = static_cast<std::int16_t>(beatLevel(r));
    }
  }

  /// MIP and MinIP: the leaves the traversal found, most promising first (the highest maximum,
  /// or lowest minimum, whose samples raise what the rays hold soonest, so that more of the
  /// rest cannot beat it), each marched by the rays that cross it and hold less than it can
  /// give, only from the first to the last of its blocks that can beat what each one holds.
  /// A leaf no live ray can gain from ends the list: those after it cannot either.
  void visitLeaves() {
    const auto& nodes = ctx_.bvh->nodes();
    const bool mip = ctx_.mode == RenderMode::Mip;
    auto key = [&](const LeafVisit& v) { return mip ? nodes[v.node].vmax : -nodes[v.node].vmin; };
    std::sort(visits_, visits_ + visitCount_,
              [&](const LeafVisit& a, const LeafVisit& b) { return key(a) > key(b); });
    for (int i = 0; i < visitCount_; ++i) {
      const BvhNode& n = nodes[visits_[i].node];
      if (cannotChange(n)) break;
      std::uint64_t rays = visits_[i].rays & p_.live;
      for (std::uint64_t b = rays; b; b &= b - 1) {
        const int r = std::countr_zero(b);
        if (mip ? p_.reduced.vmax[r] >= n.vmax : p_.reduced.vmin[r] <= n.vmin)
          rays &= ~(std::uint64_t{1} << r);
      }
      if (!rays) continue;
      LeafOccupancy occ;
      if (!march_.lattice && rayBlocks(n, rays, &occ))
        queueRuns(rays, planesOf(n), nullptr, &occ);
      else
        queueRuns(rays, planesOf(n));
    }
    visitCount_ = 0;
  }

  /// MIP and MinIP on the uniform lattice: each ray's mask of the leaf's blocks whose range can
  /// beat what it holds and the transfer function's bound (FrameContext::pruneBound; beat_);
  /// rays that none can leave `rays`. False when the leaf has no blocks or every ray keeps all
  /// of them (nothing to trim).
  bool rayBlocks(const BvhNode& n, std::uint64_t& rays, LeafOccupancy* occ) {
    BlockLevels levels;
    if (!blockLevels(*ctx_.bvh, n, ctx_.mode == RenderMode::Mip, &levels)) return false;
    bool trims = false;
    int at = -1;  // (neighbouring rays often hold the same level: its mask is kept)
    std::uint64_t mask = 0;
    for (std::uint64_t b = rays; b; b &= b - 1) {
      const int r = std::countr_zero(b);
      if (beat_[r] != at) {
        at = beat_[r];
        mask = blocksAtLeast(levels, at);
      }
      if (mask == 0) rays &= ~(std::uint64_t{1} << r);
      if (mask != levels.all) trims = true;
      rayMask_[0][r] = static_cast<std::uint32_t>(mask);
      rayMask_[1][r] = static_cast<std::uint32_t>(mask >> 32);
    }
    if (!trims || !rays) return false;
    *occ = occupancyOf(n, 0);
    occ->rayMask = rayMask_;
    return true;
  }

  /// What ray r holds as beatLevel takes it: its maximum (minimum) or the transfer function's
  /// bound, whichever prunes more.
  int beatLevel(int r) const {
    const bool mip = ctx_.mode == RenderMode::Mip;
    const float held = mip ? std::max(p_.reduced.vmax[r], ctx_.pruneBound)
                           : std::min(p_.reduced.vmin[r], ctx_.pruneBound);
    return voxplore::beatLevel(*ctx_.bvh, mip, held);
  }

  /// True when no sample of the node can change the reduction of any ray (MIP, MinIP).
  bool cannotChange(const BvhNode& n) const {
    if (ctx_.mode == RenderMode::Mip) return n.vmax <= held_;
    if (ctx_.mode == RenderMode::MinIp) return n.vmin >= held_;
    return false;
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
    // One entry per level at most: the tree's depth is about log2 of its bricks (about 40 for
    // the largest volume memory can hold), far below the stack's size, which is still checked.
    constexpr int kStackSize = 64;
    Entry stack[kStackSize];
    int depth = 0;
    std::uint32_t node = 0;
    int first = 0;
    const auto& nodes = ctx_.bvh->nodes();
    const TfTables& T = *ctx_.tables;
    const std::uint8_t* cls = ctx_.nodeClass;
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
      if (visit && pruning_ && cannotChange(nodes[node])) {
        ++c_.empty;
        visit = false;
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
          ClosedForm form;
          if (constantAllowed_ &&
              T.constant(n.vmin, n.vmax, diagonal(n), ctx_.deltaP, &form.sigma, form.rgb)) {
            queueRuns(groupFrom(ids, m, first), pl, &form);
            first = nextLive(ids, m, first);
            goto next;
          }
          // A node with no empty part, or too little to pay for descending, is marched whole.
          if (n.child() != 0 &&
              (constantAllowed_ || !(cls[node] & (TfTables::kNodeFull | TfTables::kNodeDense)))) {
            const int axis = n.axis();
            const std::uint32_t front = (signs >> axis) & 1 ? n.child() + 1 : n.child();
            const std::uint32_t back = front == n.child() ? n.child() + 1 : n.child();
            if (depth == kStackSize) [[unlikely]]
              fail("the BVH is deeper than the traversal's stack of ", kStackSize, " levels");
            stack[depth++] = {back, first};
            node = front;
            continue;
          }
          if (pruning_) {
            // MIP: the leaves are marched once the traversal has found them all, the most
            // promising first (visitLeaves).
            visits_[visitCount_++] = {node, groupFrom(ids, m, first) & p_.live};
            // MinIP marches in front-to-back order: its rays find low values (the air around
            // a scan) in the first leaves, which prune all behind; MIP, best first.
            if (visitCount_ == kMaxVisits || ctx_.mode == RenderMode::MinIp) visitLeaves();
          } else if (iso_ && !march_.lattice) {
            // Only from the first to the last block whose range holds the isovalue: a segment
            // whose ends straddle it crosses it in such a block, and runs reach a sample
            // past each side (section 11).
            const std::uint64_t holding =
                blocksHolding(*ctx_.bvh, n, march_.isoValue, TfTables::kAllBlocks);
            if (holding == TfTables::kAllBlocks) {
              queueRuns(groupFrom(ids, m, first), pl);
            } else if (holding != 0) {
              const LeafOccupancy occ = occupancyOf(n, holding);
              queueRuns(groupFrom(ids, m, first), pl, nullptr, &occ);
            }
          } else if (projecting_ || iso_) {
            // Every sample counts: the leaf whole (the boxes and blocks are the TF's emptiness).
            queueRuns(groupFrom(ids, m, first), pl);
          } else if (n.child() != 0) {
            // Over the box of its leaves' boxes (outside it every cell's corners have opacity 0).
            queueRuns(groupFrom(ids, m, first), boxPlanes(n, pl, T.nodeBox[node]));
          } else {
            // A leaf is marched only over the box of cells its empty slabs and blocks leave
            // (never empty here: such a leaf is classified empty), each ray's span trimmed to
            // the blocks that can contribute where the box meets some that cannot.
            const std::size_t brick = ctx_.bvh->brickIndex(n);
            const std::uint64_t occupied = T.leafOccupancy[brick];
            const bool trim = occupied != TfTables::kAllBlocks;
            LeafOccupancy occ;
            if (trim) occ = occupancyOf(n, occupied);
            queueRuns(groupFrom(ids, m, first), boxPlanes(n, pl, T.nodeBox[node]), nullptr,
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
  /// its gathers on them (docs/architecture.md, tuning). The box is the one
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
  /// boxes of more than kPrefetchRows rows are left to the hardware. prefetcht1 (L2 only on
  /// some CPUs) made frames slower, though a flush's boxes add up to more than L1 holds:
  /// measured, not explained (docs/architecture.md, tuning).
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
  /// alpha = 1 - exp(-sigma * length), colour c * alpha (docs/rendering-model.md, section 4).
  void integrateConstant(int r, std::int32_t k0, std::int32_t k1, const ClosedForm& form) {
    const float j = p_.rays.jitter[r];
    const float length =
        std::min(sampleTau(march_, r, k1, j), p_.rays.len[r]) - sampleTau(march_, r, k0, j);
    const float alpha = -std::expm1(-form.sigma * length);
    float& A = p_.rays.rgba[3][r];
    const float w = (1.0f - A) * alpha;
    for (int c = 0; c < 3; ++c) p_.rays.rgba[c][r] += w * form.rgb[c];
    A += w;
    p_.rays.next[r] = k1;
    ++c_.constant;
    if (A >= ctx_.march.termination && !p_.done(r)) finish(r);
  }

  /// Adds samples [k0, k1) to the ray's runs (marched, or with `closed` integrated in closed
  /// form), merging marched runs that touch, or (post-classified) that only kMergeGap samples
  /// of empty space part; marches what is pending when the ray has no room left.
  void addRun(int r, std::int32_t k0, std::int32_t k1, const ClosedForm* closed) {
    if (k0 >= p_.kEnd[r]) return;  // past the clipped region: nothing to count
    int& n = p_.runs[r];
    // (MIP and MinIP queue a ray's runs out of order: a run before the last is not merged.)
    if (!closed && n > 0 && !p_.runClosed[r][n - 1] && k0 >= p_.run[r][n - 1][0] &&
        k0 <= p_.run[r][n - 1][1] + mergeGap_) {
      p_.run[r][n - 1][1] = std::max(p_.run[r][n - 1][1], k1);
      return;
    }
    if (n == Packet::kMaxRuns) {
      flush();
      if (p_.done(r)) return;
    }
    p_.run[r][n][0] = k0;
    p_.run[r][n][1] = k1;
    p_.runClosed[r][n] = closed != nullptr;
    if (closed) p_.runForm[r][n] = *closed;
    ++n;
  }

  /// Queues the runs of the live rays of `group` in a box: marched, or with `closed` (a
  /// constant sub-volume) integrated in closed form; with `occ` (uniform lattice only) the spans
  /// are trimmed to the leaf's occupied blocks.
  void queueRuns(std::uint64_t group, const Planes& pl, const ClosedForm* closed = nullptr,
                 const LeafOccupancy* occ = nullptr) {
    if (!march_.lattice) {
      // Uniform lattice: every ray's span at once (SIMD), then the live ones' runs.
      // (DVR's leaf occupancy leaves few rays out of a leaf's blocks: the box test cost about what
      // it saved there.)
      const bool near = occ && (iso_ || pruning_);
      const std::uint64_t want = near ? nearOccupied(group & p_.live, *occ) : group & p_.live;
      if (near && !want) return;  // (no ray comes near a block that can contribute)
      if (!closed) ++c_.leaves;
      ctx_.spans(p_.rays, p_.inv, p_.count, want, pl.lo, pl.hi, occ, march_.dt, true, &spans_);
      std::uint64_t rays = want & spans_.hitBits;
      if (!closed) prefetchSpans(pl);
      for (; rays; rays &= rays - 1) {
        const int r = std::countr_zero(rays);
        if (p_.done(r)) continue;  // (a flush in addRun may end rays)
        const std::int32_t ks = spans_.ks[r], ke = spans_.ke[r] + (iso_ ? 1 : 0);
        // With pre-integration the sample before the leaf has its segment end inside it; an
        // isosurface's segments reach a sample past the leaf on each side (section 11).
        const std::int32_t k0 = ctx_.march.preIntegration || iso_ ? std::max(ks - 1, 0) : ks;
        if (k0 < ke) {
          addRun(r, k0, ke, closed);
          pending_ += closed ? 1 : ke - k0;
        }
      }
      if (pending_ >= flushSamples_) flush();
      return;
    }
    if (!closed) ++c_.leaves;
    if (!closed) prefetch(pl);
    for (std::uint64_t rays = group & p_.live; rays; rays &= rays - 1) {
      const int r = std::countr_zero(rays);
      float tn, tf;
      if (p_.done(r) || !interval(r, pl, &tn, &tf)) continue;  // (a flush may end rays)
      // Leaves along a ray meet at one plane time: the last leaf's end is this one's start.
      const std::int32_t ks = tn == p_.lastExit[r] ? p_.lastEnd[r] : firstAt(r, tn);
      const std::int32_t kf = firstAt(r, tf), ke = kf + (iso_ ? 1 : 0);
      p_.lastExit[r] = tf;
      p_.lastEnd[r] = kf;
      // With pre-integration the sample before the leaf has its segment end inside it; an
      // isosurface's segments reach a sample past the leaf on each side (section 11).
      const std::int32_t k0 = ctx_.march.preIntegration || iso_ ? std::max(ks - 1, 0) : ks;
      if (k0 < ke) {
        addRun(r, k0, ke, closed);
        pending_ += closed ? 1 : ke - k0;
      }
    }
    // Enough work for full SIMD lanes: march now, so terminated rays stop traversing (and, for
    // MIP and MinIP, so that what the rays hold prunes the nodes behind).
    if (pending_ >= flushSamples_) flush();
  }

  /// The rays of `want` that come near a block of `occ` that can contribute (any ray's, with
  /// per-ray masks): the others would cross none in leafSpans' walk, which costs far more than
  /// this box test. The box of those blocks is widened by kNearBlocks cells, far above the
  /// rounding of the walk's block crossings, so no ray the walk would keep is dropped.
  std::uint64_t nearOccupied(std::uint64_t want, const LeafOccupancy& occ) {
    std::uint64_t mask = occ.mask;
    if (occ.rayMask)
      for (std::uint64_t b = want; b; b &= b - 1) mask |= occ.maskOf(std::countr_zero(b));
    if (!mask) return 0;
    // The blocks' extent per axis: bit x + 4 y + 16 z; a quarter's, then a nibble's bits.
    const std::uint64_t q = mask | mask >> 16 | mask >> 32 | mask >> 48;
    const std::uint64_t yz = (q | q >> 4 | q >> 8 | q >> 12) & 0xf;
    unsigned used[3] = {static_cast<unsigned>(yz), 0, 0};
    for (int i = 0; i < 4; ++i) {
      if ((q >> (4 * i)) & 0xf) used[1] |= 1u << i;
      if ((mask >> (16 * i)) & 0xffff) used[2] |= 1u << i;
    }
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = occ.origin[a] + float(std::countr_zero(used[a])) * occ.size - kNearBlocks;
      hi[a] = occ.origin[a] + float(std::bit_width(used[a])) * occ.size + kNearBlocks;
    }
    ctx_.spans(p_.rays, p_.inv, p_.count, want, lo, hi, nullptr, march_.dt, false, &near_);
    return want & near_.hitBits;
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
    if (projecting_) {  // (nothing composited: no ray terminates)
      ctx_.project(march_, p_.rays, p_.reduced, jobs_, count, &c_.samples);
      return;
    }
    if (iso_) {  // a ray that found its crossing is done
      ctx_.iso(march_, p_.rays, p_.reduced, jobs_, count, &c_.samples);
      for (int i = 0; i < count; ++i) {
        const int r = jobs_[i].ray;
        if (p_.reduced.crossing[r] >= 0 && !p_.done(r)) finish(r);
      }
      return;
    }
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
  MarchJob jobs_[kPacketRays * Packet::kMaxRuns];  ///< (every round's, with one call a flush)
  LeafSpans spans_;
  LeafSpans near_;               ///< (nearOccupied's box test)
  std::uint64_t group_ = 0;      ///< the rays of the group being traversed
  int index_[kPacketRays] = {};  ///< each of them: its index in the group's list
  std::int64_t pending_ = 0;
  const bool constantAllowed_ = ctx_.constantPossible;
  const bool projecting_ = projects(ctx_.mode);
  const bool iso_ = ctx_.mode == RenderMode::Iso;
  const bool pruning_ = ctx_.mode == RenderMode::Mip || ctx_.mode == RenderMode::MinIp;
  /// MIP: the least maximum of the live rays; MinIP: their greatest minimum (updateHeld).
  float held_ = ctx_.mode == RenderMode::Mip ? -kInf : kInf;
  /// MIP and MinIP: the leaves found and the live rays of the group that found each (visitLeaves),
  /// and each ray's mask of a leaf's blocks (rayBlocks).
  struct LeafVisit {
    std::uint32_t node;
    std::uint64_t rays;
  };
  static constexpr int kMaxVisits = 512;
  LeafVisit visits_[kMaxVisits];
  int visitCount_ = 0;
  alignas(64) std::uint32_t rayMask_[2][kPacketRays] = {};
  /// Each ray's beatLevel, as of the last flush (updateHeld).
  std::int16_t beat_[kPacketRays] = {};
  float beatHeld_[kPacketRays];  ///< what each ray held when beat_ was found
  /// Samples queued before a flush marches them: 8192 (with the L1 prefetch) was faster than
  /// 4096 and than 16384, whose rays learn later that they terminated (docs/architecture.md,
  /// tuning).
  static constexpr std::int64_t kFlushSamples = 128 * kPacketRays;
  /// MIP and MinIP march sooner: a packet's rays learn what they hold, which prunes the leaves
  /// and blocks after (docs/architecture.md, tuning).
  static constexpr std::int64_t kPruningFlushSamples = 8 * kPacketRays;
  /// The isosurface marches sooner too: a ray that found its crossing stops traversing.
  static constexpr std::int64_t kIsoFlushSamples = 4 * kPacketRays;
  const std::int64_t flushSamples_ = ctx_.mode == RenderMode::Mip || ctx_.mode == RenderMode::MinIp
                                         ? kPruningFlushSamples
                                     : iso_ ? kIsoFlushSamples
                                            : kFlushSamples;
  /// Marching the samples of a short stretch of empty space between two runs of a ray costs
  /// less than a second job for it (a lane refill, and another round of small kernel calls):
  /// with 64, a few percent more samples for a few percent less time (docs/architecture.md,
  /// tuning). Those samples add nothing: they lie in nodes, slabs and blocks whose opacity is 0
  /// over their whole range (post-classification: the sample's own value). Pre-integrated segments
  /// span two samples, and one across the gap could see the opacity between their values: not
  /// merged there.
  static constexpr std::int32_t kMergeGap = 64;
  const std::int32_t mergeGap_ = ctx_.march.preIntegration ? 0 : kMergeGap;
  /// (y, z) rows of the largest box prefetched: a leaf of L = 16 has 289, the part of a dense
  /// node a packet crosses a few times that.
  static constexpr std::int64_t kPrefetchRows = 2048;
  /// nearOccupied's margin, in cells.
  static constexpr float kNearBlocks = 1.0f / 8.0f;
};

}  // namespace

std::uint64_t tracePacket(const FrameContext& ctx, Packet& p, Counters& c) {
  PacketTracer tracer(ctx, p, c);
  tracer.run();
  if (ctx.mode == RenderMode::Iso) shadeIsosurface(ctx, p);
  if (projects(ctx.mode)) {
    // Each ray's value through the transfer function, from its control points
    // (docs/rendering-model.md, section 10).
    for (int r = 0; r < p.count; ++r) {
      glm::dvec4 px(0.0);
      if (p.reduced.vcount[r] > 0) {
        const double v = ctx.mode == RenderMode::Mip ? double(p.reduced.vmax[r])
                         : ctx.mode == RenderMode::MinIp
                             ? double(p.reduced.vmin[r])
                             : double(p.reduced.vsum[r]) / p.reduced.vcount[r];
        px = projectedPixel(ctx.frame->tf, v);
      }
      for (int ch = 0; ch < 4; ++ch) p.rays.rgba[ch][r] = static_cast<float>(px[ch]);
    }
  }
  if (ctx.slices) compositeSlices(ctx, p);
  return tracer.latticeSamples();
}

}  // namespace voxplore
