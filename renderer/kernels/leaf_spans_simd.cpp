// The SIMD twin of leaf_spans_scalar.cpp: where the rays of a packet meet a box, a vector of
// rays at a time, bit for bit the scalar twin's arithmetic (compiled without fused
// multiply-adds, see renderer/CMakeLists.txt), for every x86 target Highway knows.

// foreach_target.h re-includes this file once per target and must come first, the per-target
// Highway headers after it.
// clang-format off
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/leaf_spans_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
#include "kernels/simd_util-inl.h"
// clang-format on

#include <algorithm>
#include <cstring>
#include <limits>

#include "kernels/leaf_spans.h"

HWY_BEFORE_NAMESPACE();
namespace voxplore {
namespace HWY_NAMESPACE {

/// trimToOccupied (march_scalar.cpp) lane by lane, for the lanes in `hit`: the same walk, the
/// same roundings, min and max as the same selects on <. Lanes stay in the loop until the last
/// one's walk ends; what the others compute meanwhile is not used.
HWY_INLINE void TrimToOccupied(const LeafOccupancy& occ, int i, const VF* o, const VF* d,
                               const VF* iv, VF* tn, VF* tf, hn::Mask<DF>* hit) {
  const DF df;
  const DI di;
  using DU = hn::RebindToUnsigned<DF>;
  const DU du;
  const VF zero = hn::Zero(df), inf = hn::Set(df, std::numeric_limits<float>::infinity());
  const VI ione = hn::Set(di, 1);
  auto minOf = [](VF a, VF b) { return hn::IfThenElse(hn::Lt(b, a), b, a); };
  auto maxOf = [](VF a, VF b) { return hn::IfThenElse(hn::Lt(a, b), b, a); };
  VI b[3], step[3], blocks[3];
  VF next[3], delta[3];
  VF margin = inf;
  const VF invSize = hn::Set(df, 1.0f / occ.size);
  for (int a = 0; a < 3; ++a) {
    const VF p = hn::Add(o[a], hn::Mul(*tn, d[a]));
    const VF u = hn::Floor(hn::Mul(hn::Sub(p, hn::Set(df, occ.origin[a])), invSize));
    b[a] = TruncInRange(minOf(maxOf(u, zero), hn::Set(df, float(occ.blocks[a] - 1))));
    blocks[a] = hn::Set(di, occ.blocks[a]);
    const VF speed = hn::Abs(iv[a]);
    margin = minOf(margin, speed);
    delta[a] = hn::Mul(hn::Set(df, occ.size), speed);
    const auto pos = hn::Gt(d[a], zero), neg = hn::Lt(d[a], zero);
    const VI up = hn::IfThenElseZero(hn::RebindMask(di, pos), ione);
    step[a] = hn::Sub(up, hn::IfThenElseZero(hn::RebindMask(di, neg), ione));
    const VF plane = hn::Add(hn::Set(df, occ.origin[a]),
                             hn::Mul(hn::ConvertTo(df, hn::Add(b[a], up)), hn::Set(df, occ.size)));
    next[a] = hn::IfThenElse(hn::Or(pos, neg), hn::Mul(hn::Sub(plane, o[a]), iv[a]), inf);
  }
  margin = hn::Mul(margin, hn::Set(df, kOccupancyMargin));
  // The lanes' masks: the leaf's, or each ray's own (rays i, i + 1, ...).
  const auto lo32 = occ.rayMask ? hn::LoadU(du, occ.rayMask[0] + i)
                                : hn::Set(du, static_cast<std::uint32_t>(occ.mask));
  const auto hi32 = occ.rayMask ? hn::LoadU(du, occ.rayMask[1] + i)
                                : hn::Set(du, static_cast<std::uint32_t>(occ.mask >> 32));
  VF cur = *tn, first = inf, last = hn::Neg(inf);
  auto active = *hit;
  const int steps = occ.blocks[0] + occ.blocks[1] + occ.blocks[2];
  for (int s = 0; s < steps && !hn::AllFalse(df, active); ++s) {
    const VF exit = minOf(minOf(next[0], next[1]), next[2]);
    const VI idx = hn::Add(b[0], hn::Add(hn::ShiftLeft<2>(b[1]), hn::ShiftLeft<4>(b[2])));
    const auto word = hn::IfThenElse(hn::RebindMask(du, hn::Gt(idx, hn::Set(di, 31))), hi32, lo32);
    const auto bit =
        hn::And(hn::Shr(word, hn::BitCast(du, hn::And(idx, hn::Set(di, 31)))), hn::Set(du, 1));
    const auto occupied = hn::And(active, hn::RebindMask(df, hn::Ne(bit, hn::Zero(du))));
    first = hn::IfThenElse(occupied, minOf(first, cur), first);
    last = hn::IfThenElse(occupied, maxOf(last, exit), last);
    const auto x = hn::And(hn::Le(next[0], next[1]), hn::Le(next[0], next[2]));
    const auto y = hn::AndNot(x, hn::Le(next[1], next[2]));
    const hn::Mask<DF> axis[3] = {x, y, hn::Not(hn::Or(x, y))};
    auto inside = active;
    for (int a = 0; a < 3; ++a) {
      b[a] = hn::Add(b[a], hn::IfThenElseZero(hn::RebindMask(di, axis[a]), step[a]));
      next[a] = hn::IfThenElse(axis[a], hn::Add(next[a], delta[a]), next[a]);
      const auto in = hn::And(hn::Gt(b[a], hn::Set(di, -1)), hn::Lt(b[a], blocks[a]));
      inside = hn::And(inside, hn::RebindMask(df, in));
    }
    cur = exit;
    active = hn::And(inside, hn::Lt(cur, *tf));
  }
  first = hn::IfThenElse(active, minOf(first, cur), first);
  last = hn::IfThenElse(active, inf, last);
  const auto found = hn::And(*hit, hn::Ne(first, inf));
  *tn = hn::IfThenElse(found, maxOf(*tn, hn::Sub(first, margin)), *tn);
  *tf = hn::IfThenElse(found, minOf(*tf, hn::Add(last, margin)), *tf);
  *hit = hn::And(found, hn::Lt(*tn, *tf));
}

/// leafSpansScalar, lane by lane: std::max(a, b) as (a < b ? b : a) and std::min(a, b) as
/// (b < a ? b : a), so signed zeros and every rounding match.
void LeafSpansImpl(const MarchRays& rays, const float (*inv)[kPacketRays], int count,
                   std::uint64_t want, const float lo[3], const float hi[3],
                   const LeafOccupancy* occ, float dt, bool samples, LeafSpans* out) {
  const DF df;
  const DI di;
  const int N = static_cast<int>(hn::Lanes(df));
  const VF zero = hn::Zero(df);
  const VF vdt = hn::Set(df, dt), invDt = hn::Set(df, 1.0f / dt);
  const VI izero = hn::Zero(di), ione = hn::Set(di, 1);
  auto tauOf = [&](VI k, VF j) { return UniformTau(k, j, vdt); };
  out->hitBits = 0;
  const VF inf = hn::Set(df, std::numeric_limits<float>::infinity());
  VF boxLo[3] = {inf, inf, inf}, boxHi[3] = {hn::Neg(inf), hn::Neg(inf), hn::Neg(inf)};
  for (int i = 0; i < count; i += N) {  // N divides kPacketRays: the last vector stays inside
    const int valid = std::min(N, count - i);
    const std::uint64_t wanted = (want >> i) & ((std::uint64_t{1} << valid) - 1);
    if (wanted == 0) continue;
    VF tn = zero, tf = hn::Load(df, rays.len + i);
    auto outside = hn::Lt(zero, zero);  // all false
    for (int a = 0; a < 3; ++a) {
      const VF o = hn::Load(df, rays.o[a] + i);
      const VF d = hn::Load(df, rays.dir[a] + i);
      const VF iv = hn::Load(df, inv[a] + i);
      const auto parallel = hn::Eq(d, zero);
      const auto inSlab = hn::And(hn::Ge(o, hn::Set(df, lo[a])), hn::Lt(o, hn::Set(df, hi[a])));
      outside = hn::Or(outside, hn::AndNot(inSlab, parallel));
      const VF t0 = hn::Mul(hn::Sub(hn::Set(df, lo[a]), o), iv);
      const VF t1 = hn::Mul(hn::Sub(hn::Set(df, hi[a]), o), iv);
      const auto negative = hn::Lt(d, zero);
      const VF near = hn::IfThenElse(negative, t1, t0), far = hn::IfThenElse(negative, t0, t1);
      tn = hn::IfThenElse(hn::AndNot(parallel, hn::Lt(tn, near)), near, tn);
      tf = hn::IfThenElse(hn::AndNot(parallel, hn::Lt(far, tf)), far, tf);
    }
    auto hit = hn::AndNot(outside, hn::Lt(tn, tf));
    if (occ && !hn::AllFalse(df, hit)) {
      VF o[3], d[3], iv[3];
      for (int a = 0; a < 3; ++a) {
        o[a] = hn::Load(df, rays.o[a] + i);
        d[a] = hn::Load(df, rays.dir[a] + i);
        iv[a] = hn::Load(df, inv[a] + i);
      }
      TrimToOccupied(*occ, i, o, d, iv, &tn, &tf, &hit);
    }
    const auto hitI = hn::RebindMask(di, hit);
    const VF j = hn::Load(df, rays.jitter + i);
    hn::Store(tn, df, out->tn + i);
    hn::Store(tf, df, out->tf + i);
    std::uint8_t bytes[8] = {0};
    hn::StoreMaskBits(df, hit, bytes);
    std::uint64_t bits = 0;
    std::memcpy(&bits, bytes, sizeof(bits));
    out->hitBits |= (bits & wanted) << i;  // as the scalar twin: wanted rays below count only
    // First sample at or after tau: the estimate, a few corrections, the scalar loop for any
    // lane still unsettled.
    auto first = [&](VF tau, std::int32_t* dst) {
      const auto positive = hn::RebindMask(di, hn::Gt(tau, zero));
      const VF guess = hn::Ceil(hn::Sub(hn::Mul(tau, invDt), j));  // corrected below
      VI k = hn::IfThenElseZero(
          positive,
          TruncInRange(hn::Min(hn::Max(guess, zero), hn::Set(df, float(kMaxSampleIndex)))));
      // One step down and one up: while k is far below 2^23 the estimate is within one step;
      // lanes where that is not enough (a huge k, say) fail the check below and go scalar.
      const auto down =
          hn::And(hn::Gt(k, izero), hn::RebindMask(di, hn::Ge(tauOf(hn::Sub(k, ione), j), tau)));
      k = hn::Sub(k, hn::IfThenElseZero(down, ione));
      k = hn::Add(k, hn::IfThenElseZero(hn::RebindMask(di, hn::Lt(tauOf(k, j), tau)), ione));
      const auto unsettled = hn::Or(
          hn::And(hn::Gt(k, izero), hn::RebindMask(di, hn::Ge(tauOf(hn::Sub(k, ione), j), tau))),
          hn::RebindMask(di, hn::Lt(tauOf(k, j), tau)));
      hn::Store(hn::IfThenElseZero(hitI, k), di, dst);
      if (!hn::AllFalse(di, hn::And(unsettled, hitI))) {
        HWY_ALIGN float taus[kPacketRays];
        hn::Store(tau, df, taus);
        for (int l = 0; l < N && i + l < count; ++l)
          if ((out->hitBits >> (i + l)) & 1)
            dst[l] = firstSampleAtOrAfter(taus[l], rays.jitter[i + l], dt);
      }
    };
    if (!samples) continue;
    first(tn, out->ks + i);
    first(tf, out->ke + i);
    const std::uint64_t taken = bits & wanted;
    std::memcpy(bytes, &taken, sizeof(bytes));
    const auto take = hn::LoadMaskBits(df, bytes);
    for (int a = 0; a < 3; ++a) {
      const VF o = hn::Load(df, rays.o[a] + i), d = hn::Load(df, rays.dir[a] + i);
      const VF q0 = hn::MulAdd(tn, d, o), q1 = hn::MulAdd(tf, d, o);
      boxLo[a] = hn::IfThenElse(take, hn::Min(boxLo[a], hn::Min(q0, q1)), boxLo[a]);
      boxHi[a] = hn::IfThenElse(take, hn::Max(boxHi[a], hn::Max(q0, q1)), boxHi[a]);
    }
  }
  for (int a = 0; a < 3; ++a) {
    out->boxLo[a] = hn::GetLane(hn::MinOfLanes(df, boxLo[a]));
    out->boxHi[a] = hn::GetLane(hn::MaxOfLanes(df, boxHi[a]));
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace voxplore
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace voxplore {

HWY_EXPORT(LeafSpansImpl);

namespace {
void leafSpansDispatch(const MarchRays& rays, const float (*inv)[kPacketRays], int count,
                       std::uint64_t want, const float lo[3], const float hi[3],
                       const LeafOccupancy* occ, float dt, bool samples, LeafSpans* out) {
  HWY_DYNAMIC_DISPATCH(LeafSpansImpl)(rays, inv, count, want, lo, hi, occ, dt, samples, out);
}
}  // namespace

LeafSpansFn leafSpansSimd() {
  return &leafSpansDispatch;
}

}  // namespace voxplore
#endif  // HWY_ONCE
