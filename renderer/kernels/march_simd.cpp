// The SIMD twin of march_scalar.cpp: the same arithmetic with one job (ray) per lane, compiled
// for every x86 target Highway knows and chosen at run time. Voxel pairs (x, x+1) of 8- and
// 16-bit volumes come from one 32-bit gather each (four gathers for the eight corners); the
// allocation's padding makes the gather past the last voxel safe.

// foreach_target.h re-includes this file once per target and must come first, the per-target
// Highway headers after it.
// clang-format off
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/march_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>
#include "kernels/simd_util-inl.h"
#include "kernels/march_sample-inl.h"
// clang-format on

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <type_traits>

#include "kernels/march.h"

HWY_BEFORE_NAMESPACE();
namespace voxplore {
namespace HWY_NAMESPACE {

/// What a lane reads of its job and ray, for S jobs or lanes, structure of arrays.
template <int S>
struct JobSlots {
  HWY_ALIGN float o[3][S], d[3][S], w[3][S], len[S], jit[S], c[4][S];
  HWY_ALIGN std::int32_t k[S], end[S], ray[S];
  void take(int s, const MarchRays& R, const MarchJob& job) {
    const int r = job.ray;
    for (int a = 0; a < 3; ++a) {
      o[a][s] = R.o[a][r];
      d[a][s] = R.dir[a][r];
      w[a][s] = R.w[a][r];
    }
    len[s] = R.len[r];
    jit[s] = R.jitter[r];
    for (int ch = 0; ch < 4; ++ch) c[ch][s] = R.rgba[ch][r];
    k[s] = job.k0;
    end[s] = job.k1;
    ray[s] = r;
  }
  /// An idle slot: no ray, no samples, defined values.
  void clear(int s) {
    for (int a = 0; a < 3; ++a) o[a][s] = d[a][s] = w[a][s] = 0.0f;
    len[s] = jit[s] = 0.0f;
    for (int ch = 0; ch < 4; ++ch) c[ch][s] = 0.0f;
    k[s] = end[s] = 0;
    ray[s] = -1;
  }
};

/// The persistent lanes' state: each lane's job (its ray's rebased origin o, index-space
/// direction d, unit world direction w, length and jitter; its next sample k and end kEnd; the
/// ray's index, -1 when idle) and the colour and opacity it has composited so far.
struct Lanes {
  VF o[3], d[3], w[3], len, jit;
  VF C[3], A;
  VI k, kEnd, ray;
};

/// Lanes with no job: zeros, ray -1.
HWY_INLINE Lanes IdleLanes() {
  const DF df;
  const DI di;
  Lanes L;
  for (int a = 0; a < 3; ++a) L.o[a] = L.d[a] = L.w[a] = hn::Zero(df);
  L.len = L.jit = hn::Zero(df);
  for (VF& c : L.C) c = hn::Zero(df);
  L.A = hn::Zero(df);
  L.k = L.kEnd = hn::Zero(di);
  L.ray = hn::Set(di, -1);
  return L;
}

/// Every lane vector with its field of JobSlots `slots`, for f (floats) and g (ints).
template <class Slots, class F, class G>
HWY_INLINE void EachField(Lanes& L, Slots& slots, F&& f, G&& g) {
  for (int a = 0; a < 3; ++a) f(L.o[a], slots.o[a]);
  for (int a = 0; a < 3; ++a) f(L.d[a], slots.d[a]);
  for (int a = 0; a < 3; ++a) f(L.w[a], slots.w[a]);
  f(L.len, slots.len);
  f(L.jit, slots.jit);
  for (int c = 0; c < 3; ++c) f(L.C[c], slots.c[c]);
  f(L.A, slots.c[3]);
  g(L.k, slots.k);
  g(L.kEnd, slots.end);
  g(L.ray, slots.ray);
}

/// What the passes change (colour, opacity, next and last sample) to slots.
template <class Slots>
HWY_INLINE void StoreMarched(const Lanes& L, Slots& slots) {
  const DF df;
  const DI di;
  for (int c = 0; c < 3; ++c) hn::Store(L.C[c], df, slots.c[c]);
  hn::Store(L.A, df, slots.c[3]);
  hn::Store(L.k, di, slots.k);
  hn::Store(L.kEnd, di, slots.end);
}

/// Lane l's colour, opacity and next sample back to its ray.
template <class Slots>
HWY_INLINE void WriteBack(MarchRays& R, const Slots& slots, int l) {
  const int r = slots.ray[l];
  for (int c = 0; c < 4; ++c) R.rgba[c][r] = slots.c[c][l];
  R.next[r] = slots.k[l];
}

constexpr int kMaxLanes = HWY_MAX_BYTES / 4;

/// Hands the call's jobs to the lanes in the caller's order: each lane takes the next job when
/// its own ends (persistent lanes), so lanes do not idle while the longest run of a vector
/// finishes. Sorting the jobs longest first (for less idling at the end) cost more than it
/// saved once lanes refill at two idle (docs/architecture.md, tuning).
class JobFeed {
 public:
  JobFeed(MarchRays& R, const MarchJob* jobs, int count) : R_(R), jobs_(jobs), count_(count) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
    for (int j = 0; j < count; ++j) J_.take(j, R, jobs[j]);
#else
    for (int l = 0; l < kMaxLanes; ++l) L_.clear(l);
#endif
  }

  /// True once every job has gone to a lane.
  bool allTaken() const {
    return next_ >= count_;
  }

#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  /// AVX-512 refills in registers: the jobs' rays side by side in job order (at most one job
  /// per ray of the packet), idle lanes loading the next jobs' values with one masked expand
  /// per field, finished lanes written back bit by bit (through lane slots, as the other
  /// targets do, frames took longer: docs/architecture.md, tuning). `live`: the lanes still
  /// marching (liveBits).
  HWY_INLINE void refill(Lanes& L, unsigned live) {
    const DI di;
    const int N = static_cast<int>(hn::Lanes(DF()));
    if (const unsigned done = busy_ & ~live) {
      JobSlots<kMaxLanes> out;
      StoreMarched(L, out);
      hn::Store(L.ray, di, out.ray);
      for (unsigned b = done; b; b &= b - 1) WriteBack(R_, out, std::countr_zero(b));
    }
    const unsigned idle = ~live & ((1u << N) - 1);
    const int m = std::min(std::popcount(idle), count_ - next_);
    const __mmask16 take = static_cast<__mmask16>(_pdep_u32((1u << m) - 1, idle));
    busy_ = live | take;
    if (m == 0) return;
    const int at = next_;
    EachField(
        L, J_,
        [&](VF& v, const float* from) {
          v = VF{_mm512_mask_expandloadu_ps(v.raw, take, from + at)};
        },
        [&](VI& v, const std::int32_t* from) {
          v = VI{_mm512_mask_expandloadu_epi32(v.raw, take, from + at)};
        });
    next_ += m;
  }
  /// The lanes a mask has on, as refill takes them.
  static unsigned liveBits(hn::Mask<DF> live) {
    return static_cast<unsigned>(live.raw);
  }
#else
  /// The other targets through lane slots: finished lanes written back and refilled lane by
  /// lane, then every lane reloaded.
  HWY_INLINE void refill(Lanes& L, unsigned) {
    const DF df;
    const DI di;
    const int N = static_cast<int>(hn::Lanes(df));
    StoreMarched(L, L_);  // (the rest of the slots is as the lanes loaded it)
    for (int l = 0; l < N; ++l) {
      if (L_.ray[l] >= 0 && L_.k[l] < L_.end[l]) continue;
      if (L_.ray[l] >= 0) WriteBack(R_, L_, l);
      if (next_ < count_)
        L_.take(l, R_, jobs_[next_++]);
      else
        L_.clear(l);
    }
    EachField(
        L, L_, [&](VF& v, const float* from) { v = hn::Load(df, from); },
        [&](VI& v, const std::int32_t* from) { v = hn::Load(di, from); });
  }
  static unsigned liveBits(hn::Mask<DF>) {
    return 0u;
  }  // (the lane slots know)
#endif

 private:
  MarchRays& R_;
  const MarchJob* jobs_;
  int count_;
  int next_ = 0;
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  JobSlots<kPacketRays> J_;
  unsigned busy_ = 0;  // lanes holding a job
#else
  JobSlots<kMaxLanes> L_;
#endif
};

/// The light vectors of the lanes' rays (LightOf), kept for a run of passes.
struct Light {
  VF lx, ly, lz, hx, hy, hz;
};

template <bool kHead>
HWY_INLINE Light LightOfLanes(const MarchParams& p, const VF* w) {
  Light l;
  LightOf<kHead>(p, w[0], w[1], w[2], &l.lx, &l.ly, &l.lz, &l.hx, &l.hy, &l.hz);
  return l;
}

/// The last jobs, once at most half the lanes hold one, on a uniform lattice without
/// pre-integration: each job's next S samples side by side in S lanes (S = N / Jp, Jp its
/// count rounded up to a power of two, S <= 8), fetched, classified and lit at once, then
/// composited in order with the operations of the main loop, a sample at a time. The same
/// bits in a fraction of the passes: a pass costs about the same with one lane live as with
/// sixteen (its chain of latencies), and lane-by-lane drains were a large share of a frame's
/// kernel cycles. `live`: the lanes holding the jobs; adds the samples taken to `taken`. Out of
/// line: inlined, its registers crowd the main loop's (docs/architecture.md, tuning).
template <typename T, bool kLit, bool kHead>
HWY_NOINLINE void DrainSplit(const MarchParams& p, MarchRays& R, const Lanes& L, hn::Mask<DF> live,
                             std::uint64_t& taken) {
  const DF df;
  const DI di;
  const int N = static_cast<int>(hn::Lanes(df));
  const Addressing addr = AddressingOf(p.vol);
  const VF dt = hn::Set(df, p.dt), one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  const VI iota = hn::Iota(di, 0);
  const auto liveI = hn::RebindMask(di, live);
  VF jo[3], jd[3], jw[3], jC[3];
  for (int a = 0; a < 3; ++a) {
    jo[a] = hn::Compress(L.o[a], live);
    jd[a] = hn::Compress(L.d[a], live);
    jw[a] = hn::Compress(L.w[a], live);
    jC[a] = hn::Compress(L.C[a], live);
  }
  VF jlen = hn::Compress(L.len, live), jjit = hn::Compress(L.jit, live);
  VF jA = hn::Compress(L.A, live);
  VI jk = hn::Compress(L.k, liveI), jkEnd = hn::Compress(L.kEnd, liveI),
     jray = hn::Compress(L.ray, liveI);
  int J = static_cast<int>(hn::CountTrue(df, live));
  while (J > 0) {
    int Jp = 1, shift = 0;
    for (; Jp < J; Jp *= 2) ++shift;
    const int S = std::min(N / Jp, 8);
    const VI jobOf = hn::And(iota, hn::Set(di, Jp - 1));  // lane -> job and sample of it
    const VI sub = hn::ShiftRightSame(iota, shift);
    const auto used = hn::And(hn::Lt(jobOf, hn::Set(di, J)), hn::Lt(sub, hn::Set(di, S)));
    const auto rep = hn::IndicesFromVec(df, jobOf);
    const auto repI = hn::IndicesFromVec(di, jobOf);
    VF o[3], d[3], w[3];
    for (int a = 0; a < 3; ++a) {
      o[a] = hn::TableLookupLanes(jo[a], rep);
      d[a] = hn::TableLookupLanes(jd[a], rep);
      w[a] = hn::TableLookupLanes(jw[a], rep);
    }
    const VF llen = hn::TableLookupLanes(jlen, rep), ljit = hn::TableLookupLanes(jjit, rep);
    const Light lt = LightOfLanes<kHead>(p, w);
    const auto jobLane = hn::RebindMask(df, hn::Lt(iota, hn::Set(di, J)));
    while (true) {
      const VI kk = hn::Add(hn::TableLookupLanes(jk, repI), sub);
      const auto valid =
          hn::RebindMask(df, hn::And(used, hn::Lt(kk, hn::TableLookupLanes(jkEnd, repI))));
      const VF tau = UniformTau(kk, ljit, dt);
      const Sample smp =
          SampleAt<T, kLit>(p, tau, o[0], o[1], o[2], d[0], d[1], d[2], addr, true, false);
      const VF tauFull = UniformTau(hn::Add(kk, hn::Set(di, 1)), ljit, dt);
      const VF seg = hn::Sub(hn::Min(tauFull, llen), tau);
      const VF alpha =
          hn::IfThenElseZero(valid, StepAlpha(p, smp, seg, hn::And(valid, hn::Ge(tauFull, llen))));
      VF col[3];
      UnpackRgb(smp.packed, &col[0], &col[1], &col[2]);
      VF litCol[3];  // lit where the sample needs light (and its gradient allows)
      if constexpr (kLit) {
        // Every lane's lit colour as if it needed light (at or below the gradient floor the
        // unlit one), and its unlit colour.
        const VF ad = hn::Set(df, p.ka + p.kd);
        VF diffuse = ad, spec = zero;
        LightTerms<kHead>(p, smp.g, lt.lx, lt.ly, lt.lz, lt.hx, lt.hy, lt.hz, hn::Eq(zero, zero),
                          &diffuse, &spec);
        for (int c = 0; c < 3; ++c) {
          litCol[c] = Shade<T>(col[c], diffuse, spec);
          col[c] = Shade<T>(col[c], ad, zero);
        }
      }
      // In order: sample s of job j sits in lane s Jp + j.
      auto active = jobLane;
      auto stopped = hn::Lt(zero, zero);
      VI adv = hn::Zero(di);
      for (int t = 0; t < S; ++t) {
        const auto at = hn::IndicesFromVec(df, hn::Add(jobOf, hn::Set(di, t * Jp)));
        const auto m =
            hn::And(active, hn::RebindMask(df, hn::Lt(hn::Add(jk, hn::Set(di, t)), jkEnd)));
        const VF a = hn::IfThenElseZero(m, hn::TableLookupLanes(alpha, at));
        const VF wgt = hn::Mul(hn::Sub(one, jA), a);
        VF c[3];
        if constexpr (kLit) {
          const auto lit = hn::Ge(wgt, hn::Set(df, p.lightThreshold));
          for (int ch = 0; ch < 3; ++ch)
            c[ch] = hn::IfThenElse(lit, hn::TableLookupLanes(litCol[ch], at),
                                   hn::TableLookupLanes(col[ch], at));
        } else {
          for (int ch = 0; ch < 3; ++ch) c[ch] = hn::TableLookupLanes(col[ch], at);
        }
        for (int ch = 0; ch < 3; ++ch) jC[ch] = hn::MulAdd(wgt, c[ch], jC[ch]);
        jA = hn::Add(jA, wgt);
        adv = hn::Add(adv, hn::IfThenElseZero(hn::RebindMask(di, m), hn::Set(di, 1)));
        const auto done = hn::And(m, hn::Ge(jA, hn::Set(df, p.termination)));
        stopped = hn::Or(stopped, done);
        active = hn::AndNot(done, active);
      }
      taken += static_cast<std::uint64_t>(hn::GetLane(hn::SumOfLanes(di, adv)));
      jk = hn::Add(jk, adv);
      jkEnd = hn::IfThenElse(hn::RebindMask(di, stopped), jk, jkEnd);
      const auto finished = hn::AndNot(hn::RebindMask(df, hn::Lt(jk, jkEnd)), jobLane);
      if (hn::AllFalse(df, finished)) continue;
      HWY_ALIGN float fc[4][kMaxLanes];
      HWY_ALIGN std::int32_t fk[kMaxLanes], fe[kMaxLanes], fr[kMaxLanes];
      for (int ch = 0; ch < 3; ++ch) hn::Store(jC[ch], df, fc[ch]);
      hn::Store(jA, df, fc[3]);
      hn::Store(jk, di, fk);
      hn::Store(jkEnd, di, fe);
      hn::Store(jray, di, fr);
      for (int l = 0; l < J; ++l) {
        if (fk[l] < fe[l]) continue;  // (still running)
        for (int ch = 0; ch < 4; ++ch) R.rgba[ch][fr[l]] = fc[ch][l];
        R.next[fr[l]] = fk[l];
      }
      const auto keep = hn::AndNot(finished, jobLane);
      const auto keepI = hn::RebindMask(di, keep);
      for (int a = 0; a < 3; ++a) {
        jo[a] = hn::Compress(jo[a], keep);
        jd[a] = hn::Compress(jd[a], keep);
        jw[a] = hn::Compress(jw[a], keep);
        jC[a] = hn::Compress(jC[a], keep);
      }
      jlen = hn::Compress(jlen, keep);
      jjit = hn::Compress(jjit, keep);
      jA = hn::Compress(jA, keep);
      jk = hn::Compress(jk, keepI);
      jkEnd = hn::Compress(jkEnd, keepI);
      jray = hn::Compress(jray, keepI);
      J = static_cast<int>(hn::CountTrue(df, keep));
      break;
    }
  }
}

/// The lanes' samples at tau on their rays (SampleAt; a function, not a lambda: GCC does not
/// always inline a lambda, and an out-of-line sample slows the kernel down).
template <typename T, bool kLit>
HWY_INLINE Sample SampleOfLanes(const MarchParams& p, const Lanes& L, const Addressing& addr,
                                VF tau, bool clamp, bool pre, Corners* reuse) {
  return SampleAt<T, kLit>(p, tau, L.o[0], L.o[1], L.o[2], L.d[0], L.d[1], L.d[2], addr, clamp, pre,
                           reuse);
}

/// The lanes' sample lattice: uniform, (k + j) dt, or (differential sampling) each ray's row of
/// taus (rows null for the uniform lattice).
struct LaneLattice {
  const float* rows;
  VI row;  ///< each lane's row start; idle lanes read row 0
  VF dt;
  HWY_INLINE VF tau(VI k, VF jit) const {
    return rows ? hn::GatherIndex(DF(), rows, hn::Add(row, k)) : UniformTau(k, jit, dt);
  }
};

/// Until the next refill a lane fetches at taus from tau(k) to min(tau(max(k, kEnd) + 1), len)
/// (its next samples, then the one after its last, fetched a pass ahead; a finished lane stays
/// put), and positions o + tau d are monotonic in tau, rounding included: when both ends of
/// every lane lie inside the volume, no fetch needs the clamps (a few percent of a frame).
/// Differential lattices keep them.
HWY_INLINE bool FetchesNeedClamps(const MarchParams& p, const Lanes& L, const LaneLattice& lat,
                                  VF tau) {
  if (lat.rows) return true;
  const DF df;
  const DI di;
  const VF zero = hn::Zero(df);
  const VF last = hn::Min(lat.tau(hn::Add(hn::Max(L.k, L.kEnd), hn::Set(di, 1)), L.jit), L.len);
  auto inside = hn::Eq(zero, zero);
  for (int a = 0; a < 3; ++a) {
    const VF q0 = hn::MulAdd(tau, L.d[a], L.o[a]), q1 = hn::MulAdd(last, L.d[a], L.o[a]);
    const VF hi = hn::Set(df, p.vol.maxIndex[a]);
    inside = hn::And(inside, hn::And(hn::And(hn::Ge(q0, zero), hn::Lt(q0, hi)),
                                     hn::And(hn::Ge(q1, zero), hn::Lt(q1, hi))));
  }
  return !hn::AllTrue(df, inside);
}

/// For the lanes in `marked`, the segment's mean extinction and colour from the control points
/// (exactSegment, the scalar twin's function), a lane at a time; out of line.
inline HWY_NOINLINE void ExactSegments(const MarchParams& p, VF va, VF vb, hn::Mask<DF> marked,
                                       VF* sigma, VF* cr, VF* cg, VF* cb) {
  const DF df;
  constexpr int kMax = HWY_MAX_BYTES / 4;
  HWY_ALIGN float a[kMax], b[kMax], s[kMax], c[3][kMax];
  HWY_ALIGN std::int32_t m[kMax];
  hn::Store(va, df, a);
  hn::Store(vb, df, b);
  hn::Store(*sigma, df, s);
  hn::Store(*cr, df, c[0]);
  hn::Store(*cg, df, c[1]);
  hn::Store(*cb, df, c[2]);
  hn::Store(hn::VecFromMask(DI(), hn::RebindMask(DI(), marked)), DI(), m);
  for (size_t l = 0; l < hn::Lanes(df); ++l) {
    if (!m[l]) continue;
    float rgb[3];
    exactSegment(p, a[l], b[l], &s[l], rgb);
    for (int k = 0; k < 3; ++k) c[k][l] = rgb[k];
  }
  *sigma = hn::Load(df, s);
  *cr = hn::Load(df, c[0]);
  *cg = hn::Load(df, c[1]);
  *cb = hn::Load(df, c[2]);
}

/// A pre-integrated segment from sample a to sample b: mean extinction and emission from the
/// prefix tables; below one entry, the TF itself (its colour only where some lane in `mask`
/// has extinction: twelve gathers).
HWY_INLINE void PreIntegrate(const MarchParams& p, const Sample& a, const Sample& b,
                             hn::Mask<DF> mask, VF* sigma, VF* cr, VF* cg, VF* cb) {
  const DF df;
  const DI di;
  const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  const VF lim = hn::Set(df, float(p.entries - 1));
  const VF ea = hn::Min(
      hn::Max(hn::Mul(hn::Sub(a.value, hn::Set(df, p.lo)), hn::Set(df, p.scale)), zero), lim);
  const VF eb = hn::Min(
      hn::Max(hn::Mul(hn::Sub(b.value, hn::Set(df, p.lo)), hn::Set(df, p.scale)), zero), lim);
  const auto near = hn::Lt(hn::Abs(hn::Sub(eb, ea)), one);
  const VI em =
      hn::Mul(EntryOf(p, hn::Mul(hn::Add(a.value, b.value), hn::Set(df, 0.5f))), hn::Set(di, 4));
  const VF lim2 = hn::Set(df, float(p.entries - 2));
  // The prefix tables' values at e; for S (c = 3) also whether e's interval is marked (the sign
  // of its S: TfTables::prefix), the magnitudes read.
  auto prefixAt = [&](VF e, int c, hn::Mask<DF>* marked = nullptr) {
    const VF i = hn::Min(hn::Floor(e), lim2);
    const VF w = hn::Sub(e, i);
    const VI idx = hn::Add(hn::Mul(TruncInRange(i), hn::Set(di, 4)), hn::Set(di, c));
    VF x = hn::GatherIndex(df, p.prefix, idx);
    VF y = hn::GatherIndex(df, p.prefix, hn::Add(idx, hn::Set(di, 4)));
    if (marked) *marked = hn::RebindMask(df, hn::Lt(hn::BitCast(di, x), hn::Zero(di)));
    x = hn::Abs(x);
    y = hn::Abs(y);
    return hn::MulAdd(w, hn::Sub(y, x), x);
  };
  const VF diff = hn::IfThenElse(near, one, hn::Sub(eb, ea));
  const VF inv = hn::Div(hn::Set(df, p.scale), diff);
  hn::Mask<DF> markedA, markedB;
  const VF sb = prefixAt(eb, 3, &markedB), sa = prefixAt(ea, 3, &markedA);
  const VF sFar = hn::Max(zero, hn::Mul(hn::Sub(sb, sa), inv));
  const auto positive = hn::Gt(sFar, zero);
  const VF safe = hn::IfThenElse(positive, sFar, one);
  auto colour = [&](int c) {
    const VF E = hn::Mul(hn::Sub(prefixAt(eb, c), prefixAt(ea, c)), inv);
    const VF far = hn::IfThenElseZero(positive, hn::Min(hn::Max(hn::Div(E, safe), zero), one));
    return hn::IfThenElse(near, hn::GatherIndex(df, p.rgbs, hn::Add(em, hn::Set(di, c))), far);
  };
  *sigma = hn::IfThenElse(near, hn::GatherIndex(df, p.rgbs, hn::Add(em, hn::Set(di, 3))), sFar);
  if (!hn::AllFalse(df, hn::And(mask, hn::Gt(*sigma, zero)))) {
    *cr = colour(0);
    *cg = colour(1);
    *cb = colour(2);
  }
  const auto marked = hn::And(mask, hn::Or(markedA, markedB));
  if (HWY_UNLIKELY(!hn::AllFalse(df, marked)))
    ExactSegments(p, a.value, b.value, marked, sigma, cr, cg, cb);
}

/// Composites one sample of opacity alpha and colour (cr, cg, cb) into the lanes: lit first
/// (kLit: where it contributes at least the light threshold and its gradient allows, else the
/// unlit colour), then C += (1 - A) alpha c, A += (1 - A) alpha (docs/rendering-model.md, section
/// 4).
template <typename T, bool kLit, bool kHead>
HWY_INLINE void Composite(const MarchParams& p, Lanes& L, const Sample& s, const Light& lt,
                          VF alpha, VF cr, VF cg, VF cb) {
  const DF df;
  const VF one = hn::Set(df, 1.0f), zero = hn::Zero(df);
  const VF wgt = hn::Mul(hn::Sub(one, L.A), alpha);
  if constexpr (kLit) {
    const VF ad = hn::Set(df, p.ka + p.kd);
    // Unlit (below the light threshold, or where the gradient vanishes): min(c (ka + kd), 1),
    // the lit formula's with diffuse = ka + kd and no specular term.
    VF diffuse = ad, spec = zero;
    const auto needLight = hn::Ge(wgt, hn::Set(df, p.lightThreshold));
    if (!hn::AllFalse(df, needLight))
      LightTerms<kHead>(p, s.g, lt.lx, lt.ly, lt.lz, lt.hx, lt.hy, lt.hz, needLight, &diffuse,
                        &spec);
    // (For unlit lanes c ad + 0 rounds as c ad, and is >= 0: the same bits as min(c ad, 1).)
    cr = Shade<T>(cr, diffuse, spec);
    cg = Shade<T>(cg, diffuse, spec);
    cb = Shade<T>(cb, diffuse, spec);
  }
  L.C[0] = hn::MulAdd(wgt, cr, L.C[0]);
  L.C[1] = hn::MulAdd(wgt, cg, L.C[1]);
  L.C[2] = hn::MulAdd(wgt, cb, L.C[2]);
  L.A = hn::Add(L.A, wgt);
}

/// The kernel's options for one instantiation: kLit, p.lighting is not Off (an unlit kernel
/// carries no gradient); kHead, lit by a headlight (its light vectors are the ray's direction:
/// six fewer vectors live in the loop); kPlain, a uniform lattice, post-classified (no
/// p.lattice, no pre-integration: the common frame), so the branches on both fold away and the
/// differential lattice's row index is not kept live.
template <bool kLitT, bool kHeadT, bool kPlainT>
struct Variant {
  static constexpr bool kLit = kLitT, kHead = kHeadT, kPlain = kPlainT;
  /// The next sample fetched a pass ahead, so its gathers' latency overlaps this sample's
  /// work; not in an unlit kernel with 16 vector registers (AVX2, SSE4), where the second
  /// sample in registers costs more than it hides (docs/architecture.md, tuning), unless
  /// pre-integration needs it anyway.
  static constexpr bool kAhead = kLit || HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL;
};

/// Marches the lanes sample by sample until some lanes should take new jobs: when at most
/// `breakAt` lanes are still marching (or none). Returns the lanes still marching.
template <typename T, class V>
HWY_INLINE hn::Mask<DF> MarchPasses(const MarchParams& p, Lanes& L, int breakAt, Corners* reuse,
                                    std::uint64_t& taken) {
  const DF df;
  const DI di;
  const bool preInt = !V::kPlain && p.preIntegration;
  const bool ahead = V::kAhead || preInt;
  const Addressing addr = AddressingOf(p.vol);
  const VF zero = hn::Zero(df);
  const LaneLattice lat{V::kPlain ? nullptr : p.lattice,
                        hn::Mul(hn::Max(L.ray, hn::Zero(di)), hn::Set(di, p.latticeStride)),
                        hn::Set(df, p.dt)};
  auto mask = hn::RebindMask(df, hn::Lt(L.k, L.kEnd));
  VF tau = lat.tau(L.k, L.jit);
  const bool clamp = FetchesNeedClamps(p, L, lat, tau);

  Sample cur = SampleOfLanes<T, V::kLit>(p, L, addr, tau, clamp, preInt, reuse);
  const Light lt = LightOfLanes<V::kHead>(p, L.w);
  while (!hn::AllFalse(df, mask)) {
    const VF tauNext = hn::Min(lat.tau(hn::Add(L.k, hn::Set(di, 1)), L.jit), L.len);
    const VF seg = hn::Sub(tauNext, tau);
    VF sigma = zero, cr = zero, cg = zero, cb = zero;
    const Sample nextF =
        ahead ? SampleOfLanes<T, V::kLit>(p, L, addr, tauNext, clamp, preInt, reuse) : cur;
    if (preInt) PreIntegrate(p, cur, nextF, mask, &sigma, &cr, &cg, &cb);
    taken += hn::CountTrue(df, mask);
    VF alpha;
    if (preInt) {
      alpha = hn::IfThenElseZero(mask, hn::Neg(hn::Expm1(df, hn::Neg(hn::Mul(sigma, seg)))));
    } else {
      // Colour from one gather of the packed table, a full step's opacity from another; the
      // exponential only for lanes on their shortened last step (every step under a
      // differential lattice).
      const VF tauFull = lat.tau(hn::Add(L.k, hn::Set(di, 1)), L.jit);
      const auto last = lat.rows ? mask : hn::And(mask, hn::Ge(tauFull, L.len));
      alpha = hn::IfThenElseZero(mask, StepAlpha(p, cur, seg, last));
      // Colour only where some lane has opacity (often none has, in front of a surface).
      if (!hn::AllFalse(df, hn::Gt(alpha, zero))) UnpackRgb(cur.packed, &cr, &cg, &cb);
    }
    Composite<T, V::kLit, V::kHead>(p, L, cur, lt, alpha, cr, cg, cb);
    // Lanes that reach the termination opacity stop after this sample.
    const auto done = hn::And(mask, hn::Ge(L.A, hn::Set(df, p.termination)));
    L.k = hn::Add(L.k, hn::IfThenElseZero(hn::RebindMask(di, mask), hn::Set(di, 1)));
    L.kEnd = hn::IfThenElse(hn::RebindMask(di, done), L.k, L.kEnd);
    mask = hn::RebindMask(df, hn::Lt(L.k, L.kEnd));
    tau = tauNext;
    if (hn::AllFalse(df, mask)) break;
    if (static_cast<int>(hn::CountTrue(df, mask)) <= breakAt) break;
    cur = ahead ? nextF : SampleOfLanes<T, V::kLit>(p, L, addr, tau, clamp, preInt, reuse);
  }
  return mask;
}

template <typename T, class V>
void MarchTyped(const MarchParams& p, MarchRays& R, const MarchJob* jobs, int count,
                std::uint64_t* samples) {
  const DF df;
  const DI di;
  const int N = static_cast<int>(hn::Lanes(df));
  // (A lattice or pre-integration only where the variant allows them.)
  const bool uniform = V::kPlain || (!p.lattice && !p.preIntegration);
  const bool split = p.tuning.splitDrain && uniform;
  std::uint64_t taken = 0;
  // The main loop's fetches, in sample order lane by lane, keep their corners for the next.
  Corners kept;
  kept.base = hn::Set(di, -1);
  for (VF& c : kept.c) c = hn::Zero(df);
  Corners* const reuse = p.tuning.reuseCorners ? &kept : nullptr;
  Lanes L = IdleLanes();
  JobFeed feed(R, jobs, count);
  feed.refill(L, 0);
  while (true) {
    const auto mask = hn::RebindMask(df, hn::Lt(L.k, L.kEnd));
    if (hn::AllFalse(df, mask)) break;  // every lane idle and no job left
    if (split && feed.allTaken() && static_cast<int>(hn::CountTrue(df, mask)) <= N / 2) {
      feed.refill(L, JobFeed::liveBits(mask));  // (writes back lanes whose job was empty)
      DrainSplit<T, V::kLit, V::kHead>(p, R, L, mask, taken);
      break;
    }
    // Refill once two lanes are idle and more jobs wait: with early termination lanes go idle
    // one by one, and waiting for half of them left many lanes idle (refilling at one idle
    // lane costs more than it fills: docs/architecture.md, tuning). Once every job has
    // started, the split drain takes over at half the lanes.
    const int breakAt = !feed.allTaken() ? N - 2 : (split ? N / 2 : -1);
    feed.refill(L, JobFeed::liveBits(MarchPasses<T, V>(p, L, breakAt, reuse, taken)));
  }
  *samples += taken;
}

void MarchImpl(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
               std::uint64_t* samples) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    // Four kernels a voxel type (each instantiation costs compile time on every target): the
    // common frame (uniform lattice, post-classified) lit by a headlight or unlit, and the
    // general kernel lit (any light) or unlit.
    const bool lit = p.lighting != LightingMode::Off;
    const bool plain = !p.lattice && !p.preIntegration;
    if (lit && plain && p.headlight)
      MarchTyped<T, Variant<true, true, true>>(p, rays, jobs, count, samples);
    else if (lit)
      MarchTyped<T, Variant<true, false, false>>(p, rays, jobs, count, samples);
    else if (plain)
      MarchTyped<T, Variant<false, false, true>>(p, rays, jobs, count, samples);
    else
      MarchTyped<T, Variant<false, false, false>>(p, rays, jobs, count, samples);
  });
}

}  // namespace HWY_NAMESPACE
}  // namespace voxplore
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace voxplore {

HWY_EXPORT(MarchImpl);

namespace {
void marchDispatch(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
                   std::uint64_t* samples) {
  HWY_DYNAMIC_DISPATCH(MarchImpl)(p, rays, jobs, count, samples);
}
}  // namespace

MarchFn marchSimd() {
  return &marchDispatch;
}

}  // namespace voxplore
#endif  // HWY_ONCE
