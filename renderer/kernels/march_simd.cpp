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
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;

/// Truncation of floats already clamped into the int32 range: the bare conversion, without the
/// fix-up for out-of-range lanes that Highway's ConvertTo adds on x86 (four more operations a
/// call, and the kernel converts four vectors a sample). The same result for every such input.
HWY_INLINE VI TruncInRange(VF v) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  return VI{_mm512_cvttps_epi32(v.raw)};
#elif HWY_TARGET == HWY_AVX2
  return VI{_mm256_cvttps_epi32(v.raw)};
#elif HWY_TARGET == HWY_SSE4 || HWY_TARGET == HWY_SSSE3
  return VI{_mm_cvttps_epi32(v.raw)};
#else
  return hn::ConvertTo(DI(), v);
#endif
}

/// A sample's trilinear interpolation and the intermediates its gradient reuses.
struct Fetched {
  VF value;
  VF dx[4];     ///< corner differences along x of the rows (y0 z0), (y1 z0), (y0 z1), (y1 z1)
  VF row[4];    ///< those rows interpolated in x
  VF plane[2];  ///< the z0 and z1 planes interpolated in x and y
  VF f[3];
};

/// Per lane the 64-bit element at byte address base + kScale * index, its low 32 bits to `first`
/// and its high 32 bits to `second`: two gathers of 64-bit elements on AVX-512 and AVX2 (cheaper
/// than two 32-bit gathers of all lanes), four 64-bit loads on SSE4.
template <int kScale>
HWY_INLINE void GatherPairs(const void* base, VI index, VI* first, VI* second) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  const __m512i lo = _mm512_i32gather_epi64(_mm512_castsi512_si256(index.raw), base, kScale);
  const __m512i hi = _mm512_i32gather_epi64(_mm512_extracti64x4_epi64(index.raw, 1), base, kScale);
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
  *first = VI{_mm512_permutex2var_epi32(lo, even, hi)};
  *second = VI{_mm512_permutex2var_epi32(lo, odd, hi)};
#elif HWY_TARGET == HWY_AVX2
  const auto* b = static_cast<const long long*>(base);
  const __m256i lo = _mm256_i32gather_epi64(b, _mm256_castsi256_si128(index.raw), kScale);
  const __m256i hi = _mm256_i32gather_epi64(b, _mm256_extracti128_si256(index.raw, 1), kScale);
  // Per 128-bit half: (a0 a1 a4 a5 | a2 a3 a6 a7), then the quarters in order.
  const __m256 a =
      _mm256_shuffle_ps(_mm256_castsi256_ps(lo), _mm256_castsi256_ps(hi), _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 c =
      _mm256_shuffle_ps(_mm256_castsi256_ps(lo), _mm256_castsi256_ps(hi), _MM_SHUFFLE(3, 1, 3, 1));
  *first =
      VI{_mm256_castpd_si256(_mm256_permute4x64_pd(_mm256_castps_pd(a), _MM_SHUFFLE(3, 1, 2, 0)))};
  *second =
      VI{_mm256_castpd_si256(_mm256_permute4x64_pd(_mm256_castps_pd(c), _MM_SHUFFLE(3, 1, 2, 0)))};
#elif HWY_TARGET == HWY_SSE4 || HWY_TARGET == HWY_SSSE3
  // No gather instruction: four 64-bit loads, then the two halves of each apart.
  alignas(16) std::int32_t i[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(i), index.raw);
  const char* b = static_cast<const char*>(base);
  auto at = [&](int l) {
    return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(b + std::ptrdiff_t(kScale) * i[l]));
  };
  const __m128 lo = _mm_castsi128_ps(_mm_unpacklo_epi64(at(0), at(1)));
  const __m128 hi = _mm_castsi128_ps(_mm_unpacklo_epi64(at(2), at(3)));
  *first = VI{_mm_castps_si128(_mm_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0)))};
  *second = VI{_mm_castps_si128(_mm_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1)))};
#else
  const DI di;
  const std::int32_t* b = static_cast<const std::int32_t*>(base);
  const VI offset = hn::Mul(index, hn::Set(di, kScale));
  *first = hn::GatherOffset(di, b, offset);
  *second = hn::GatherOffset(di, b, hn::Add(offset, hn::Set(di, 4)));
#endif
}

/// The eight corners of each lane's cell, its first corner at index `base`, in the order
/// c[x + 2y + 4z] (rows (y0 z0), (y1 z0), (y0 z1), (y1 z1)).
template <typename T>
HWY_INLINE void FetchCorners(const MarchVolume& vol, VI base, VI sy, VI sz, VF* c) {
  const DF df;
  const DI di;
  const VI rows[4] = {base, hn::Add(base, sy), hn::Add(base, sz), hn::Add(hn::Add(base, sy), sz)};
  if constexpr (std::is_same_v<T, float>) {
    // Voxels x and x+1 of each row as one 64-bit element (GatherPairs).
    for (int r = 0; r < 4; ++r) {
      VI x0, x1;
      GatherPairs<4>(vol.data, rows[r], &x0, &x1);
      c[2 * r] = hn::BitCast(df, x0);
      c[2 * r + 1] = hn::BitCast(df, x1);
    }
  } else {
    const std::int32_t* data = reinterpret_cast<const std::int32_t*>(vol.data);
    for (int r = 0; r < 4; ++r) {
      const VI off = sizeof(T) == 1 ? rows[r] : hn::ShiftLeft<1>(rows[r]);
      const VI pair = hn::GatherOffset(di, data, off);  // voxels x and x+1 in one load
      VI lo, hi;
      if constexpr (std::is_same_v<T, std::uint8_t>) {
        lo = hn::And(pair, hn::Set(di, 0xff));
        hi = hn::And(hn::ShiftRight<8>(pair), hn::Set(di, 0xff));
      } else if constexpr (std::is_same_v<T, std::uint16_t>) {
        lo = hn::And(pair, hn::Set(di, 0xffff));
        hi = hn::And(hn::ShiftRight<16>(pair), hn::Set(di, 0xffff));
      } else {  // int16: arithmetic shifts sign-extend
        lo = hn::ShiftRight<16>(hn::ShiftLeft<16>(pair));
        hi = hn::ShiftRight<16>(pair);
      }
      c[2 * r] = hn::ConvertTo(df, lo);
      c[2 * r + 1] = hn::ConvertTo(df, hi);
    }
  }
}

/// The corners a vector of lanes fetched last, with each lane's cell (its first corner's index;
/// -1 before the first fetch).
struct Corners {
  VI base;
  VF c[8];
};

/// `clamp` false: every lane's position is known to lie in [0, n - 1) on each axis, where the
/// clamps change nothing. `last` (or null): the corners fetched before, used again when every
/// lane is in the cell it was in then (at steps far below a cell, most of the time: the
/// gathers are a third of a sample's cycles), else replaced by this fetch's.
template <typename T>
HWY_INLINE Fetched Fetch(const MarchVolume& vol, VF qx, VF qy, VF qz, VI sy, VI sz, bool clamp,
                         Corners* last = nullptr) {
  const DF df;
  const DI di;
  Fetched out;
  const VF q[3] = {qx, qy, qz};
  VI cell[3];
  for (int a = 0; a < 3; ++a) {
    VF x = q[a], c;
    if (clamp) {
      x = hn::Min(hn::Max(x, hn::Zero(df)), hn::Set(df, vol.maxIndex[a]));
      c = hn::Min(hn::Floor(x), hn::Set(df, vol.maxCell[a]));
    } else {
      c = hn::Floor(x);
    }
    out.f[a] = hn::Sub(x, c);
    cell[a] = TruncInRange(c);
  }
  const VI base = hn::Add(
      hn::Add(cell[0], hn::Mul(cell[1], hn::Set(di, static_cast<std::int32_t>(vol.stride[1])))),
      hn::Mul(cell[2], hn::Set(di, static_cast<std::int32_t>(vol.stride[2]))));
  VF c[8];
  if (last && hn::AllTrue(di, hn::Eq(base, last->base))) {
    for (int i = 0; i < 8; ++i) c[i] = last->c[i];
  } else {
    FetchCorners<T>(vol, base, sy, sz, c);
    if (last) {
      last->base = base;
      for (int i = 0; i < 8; ++i) last->c[i] = c[i];
    }
  }
  const VF x = out.f[0], y = out.f[1], z = out.f[2];
  for (int r = 0; r < 4; ++r) {
    out.dx[r] = hn::Sub(c[2 * r + 1], c[2 * r]);
    out.row[r] = hn::MulAdd(x, out.dx[r], c[2 * r]);
  }
  out.plane[0] = hn::MulAdd(y, hn::Sub(out.row[1], out.row[0]), out.row[0]);
  out.plane[1] = hn::MulAdd(y, hn::Sub(out.row[3], out.row[2]), out.row[2]);
  out.value = hn::MulAdd(z, hn::Sub(out.plane[1], out.plane[0]), out.plane[0]);
  return out;
}

/// Index-space gradient of the trilinear interpolant from the intermediates of its value (paper
/// 6.2): d/dz the difference of the planes, d/dy the z-interpolated row differences, d/dx the x
/// differences interpolated in y and z; scaled to the kernel's gradient units.
HWY_INLINE void Gradient(const MarchParams& p, const Fetched& s, VF* gx, VF* gy, VF* gz) {
  const DF df;
  const VF y = s.f[1], z = s.f[2];
  const VF x0 = hn::MulAdd(y, hn::Sub(s.dx[1], s.dx[0]), s.dx[0]);
  const VF x1 = hn::MulAdd(y, hn::Sub(s.dx[3], s.dx[2]), s.dx[2]);
  const VF y0 = hn::Sub(s.row[1], s.row[0]), y1 = hn::Sub(s.row[3], s.row[2]);
  *gx = hn::Mul(hn::MulAdd(z, hn::Sub(x1, x0), x0), hn::Set(df, p.invSpacing[0]));
  *gy = hn::Mul(hn::MulAdd(z, hn::Sub(y1, y0), y0), hn::Set(df, p.invSpacing[1]));
  *gz = hn::Mul(hn::Sub(s.plane[1], s.plane[0]), hn::Set(df, p.invSpacing[2]));
}

/// x^e for x in [0, 1]: by squaring for whole exponents up to 1024 (Phong's usual case),
/// else exp(e log x).
HWY_INLINE VF Pow(DF df, VF x, float e) {
  if (e >= 0 && e <= 1024 && e == static_cast<float>(static_cast<int>(e))) {
    unsigned n = static_cast<unsigned>(e);
    if (n == 0) return hn::Set(df, 1.0f);
    // The lowest set bit's power first (1 x^(2^i) is x^(2^i): the same bits as starting from
    // 1), then the higher bits', with no squaring past the highest (x^16: four multiplies).
    VF base = x;
    for (; !(n & 1); n >>= 1) base = hn::Mul(base, base);
    VF result = base;
    for (n >>= 1; n != 0; n >>= 1) {
      base = hn::Mul(base, base);
      if (n & 1) result = hn::Mul(result, base);
    }
    return result;
  }
  const VF safe = hn::Max(x, hn::Set(df, 1e-30f));
  return hn::IfThenElseZero(hn::Gt(x, hn::Zero(df)),
                            hn::Exp(df, hn::Mul(hn::Set(df, e), hn::Log(df, safe))));
}

/// A full step's opacity and packed colour per lane from the step table: each lane's entry is
/// one 64-bit load (on this machine's AVX-512, two 8-lane 64-bit gathers take 11 cycles against
/// 17 for two 32-bit gathers of 16 lanes).
HWY_INLINE void GatherStep(const MarchStep* table, VI e, VF* alpha, VI* packed) {
  static_assert(sizeof(MarchStep) == 8, "alpha and colour in one 64-bit entry");
  VI a;
  GatherPairs<8>(table, e, &a, packed);
  *alpha = hn::BitCast(DF(), a);
}

/// `covered` (MarchParams::entriesCover, and v interpolated from the volume's voxels): the
/// clamps change nothing (truncation takes (-1, 0) to entry 0).
HWY_INLINE VI EntryOf(const MarchParams& p, VF v, bool covered = false) {
  const DF df;
  const VF e = hn::MulAdd(hn::Sub(v, hn::Set(df, p.lo)), hn::Set(df, p.scale), hn::Set(df, 0.5f));
  if (covered) return TruncInRange(e);
  const VF clamped = hn::Min(hn::Max(e, hn::Zero(df)), hn::Set(df, float(p.entries - 1)));
  return TruncInRange(clamped);
}

/// A sample as the loop carries it: the value, when lit the gradient, and without
/// pre-integration its step-table entry (a full step's opacity and the packed colour). All of
/// it is computed when the sample is fetched, a step ahead, so the gathers' latency overlaps
/// the previous sample's work and the corners' intermediates need not stay live.
struct Sample {
  VF value, g[3];
  VF alpha;
  VI packed;
};

/// pre: pre-integrated (the step's opacity and colour come from the segment's two values).
template <typename T, bool kLit>
HWY_INLINE Sample SampleAt(const MarchParams& p, VF tau, VF ox, VF oy, VF oz, VF dx, VF dy, VF dz,
                           VI sy, VI sz, bool clamp, bool pre, Corners* last = nullptr) {
  const Fetched f = Fetch<T>(p.vol, hn::MulAdd(tau, dx, ox), hn::MulAdd(tau, dy, oy),
                             hn::MulAdd(tau, dz, oz), sy, sz, clamp, last);
  Sample s;
  s.value = f.value;
  if constexpr (kLit) {
    Gradient(p, f, &s.g[0], &s.g[1], &s.g[2]);
  } else {
    s.g[0] = s.g[1] = s.g[2] = hn::Zero(DF());
  }
  if (!pre) {
    GatherStep(p.step, EntryOf(p, s.value, !std::is_same_v<T, float> && p.entriesCover), &s.alpha,
               &s.packed);
  } else {
    s.alpha = hn::Zero(DF());
    s.packed = hn::Zero(DI());
  }
  return s;
}

/// tau of samples k on the uniform lattice (k + j) dt, as sampleTau computes it.
HWY_INLINE VF UniformTau(VI k, VF jitter, VF dt) {
  return hn::Mul(hn::Add(hn::ConvertTo(DF(), k), jitter), dt);
}

/// A post-classified sample's opacity over its segment `seg`: the step table's for a full step,
/// and where `last` (its ray's shortened last step; every step under a differential lattice)
/// 1 - exp(-sigma seg), the exponential only when some lane needs it.
HWY_INLINE VF StepAlpha(const MarchParams& p, const Sample& s, VF seg, hn::Mask<DF> last) {
  const DF df;
  const DI di;
  if (hn::AllFalse(df, last)) return s.alpha;
  const VI e = EntryOf(p, s.value);
  const VF sigma = hn::GatherIndex(df, p.rgbs, hn::Add(hn::Mul(e, hn::Set(di, 4)), hn::Set(di, 3)));
  return hn::IfThenElse(last, hn::Neg(hn::Expm1(df, hn::Neg(hn::Mul(sigma, seg)))), s.alpha);
}

/// The step table's colour, packed 10:10:10 (MarchStep::rgb), as three channels in [0, 1].
HWY_INLINE void UnpackRgb(VI packed, VF* r, VF* g, VF* b) {
  const DF df;
  const VF q = hn::Set(df, 1.0f / 1023.0f);
  const VI m10 = hn::Set(DI(), 1023);
  *r = hn::Mul(hn::ConvertTo(df, hn::And(packed, m10)), q);
  *g = hn::Mul(hn::ConvertTo(df, hn::And(hn::ShiftRight<10>(packed), m10)), q);
  *b = hn::Mul(hn::ConvertTo(df, hn::And(hn::ShiftRight<20>(packed), m10)), q);
}

/// The light vectors of rays of unit world direction w, a lane's ray's alone, computed once per
/// lane, not per sample. A headlight (l = -w; kHead says so at compile time): w itself, for l
/// (LightTerms uses only |n.l|, and n.(-w) is -(n.w) bit for bit) and for the half vector
/// h = normalise(l - w) = l (model 5), so |n.h| has the bits of |n.l| (which kHead uses
/// directly). A fixed light: l, and for Phong the unit half vector (zero otherwise).
template <bool kHead>
HWY_INLINE void LightOf(const MarchParams& p, VF wx, VF wy, VF wz, VF* lx, VF* ly, VF* lz, VF* hx,
                        VF* hy, VF* hz) {
  if (kHead || p.headlight) {
    *lx = *hx = wx;
    *ly = *hy = wy;
    *lz = *hz = wz;
    return;
  }
  const DF df;
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
  *lx = hn::Set(df, p.light[0]);
  *ly = hn::Set(df, p.light[1]);
  *lz = hn::Set(df, p.light[2]);
  *hx = *hy = *hz = zero;
  if (p.lighting != 2) return;
  VF x = hn::Sub(*lx, wx), y = hn::Sub(*ly, wy), z = hn::Sub(*lz, wz);
  const VF hl = hn::Sqrt(hn::MulAdd(x, x, hn::MulAdd(y, y, hn::Mul(z, z))));
  const auto hok = hn::Gt(hl, zero);
  const VF hinv = hn::IfThenElseZero(hok, hn::Div(one, hn::IfThenElse(hok, hl, one)));
  *hx = hn::Mul(x, hinv);
  *hy = hn::Mul(y, hinv);
  *hz = hn::Mul(z, hinv);
}

/// Where `want` and the gradient g is above the floor (model 5), the lit formula's terms: diffuse
/// ka + kd |n.l| and, for Phong, specular ks |n.h|^p (n.h = n.l for kHead, a headlight); elsewhere
/// *diffuse and *spec are kept (the caller's ka + kd and 0: the unlit colour). l and h as LightOf
/// gives them.
template <bool kHead>
HWY_INLINE void LightTerms(const MarchParams& p, const VF* g, VF lx, VF ly, VF lz, VF hx, VF hy,
                           VF hz, hn::Mask<DF> want, VF* diffuse, VF* spec) {
  const DF df;
  const VF one = hn::Set(df, 1.0f);
  const VF gx = g[0], gy = g[1], gz = g[2];
  const VF g2 = hn::MulAdd(gx, gx, hn::MulAdd(gy, gy, hn::Mul(gz, gz)));
  const auto lit = hn::And(want, hn::Gt(g2, hn::Set(df, p.gradientFloor * p.gradientFloor)));
  // 1 / |g|: the hardware estimate and one Newton step (relative error ~1e-7).
  const VF safe = hn::IfThenElse(lit, g2, one);
  const VF r0 = hn::ApproximateReciprocalSqrt(safe);
  const VF inv = hn::Mul(
      r0, hn::NegMulAdd(hn::Mul(hn::Set(df, 0.5f), safe), hn::Mul(r0, r0), hn::Set(df, 1.5f)));
  const VF nl = hn::Mul(hn::Abs(hn::MulAdd(gx, lx, hn::MulAdd(gy, ly, hn::Mul(gz, lz)))), inv);
  if (p.lighting == 2) {
    VF nh = nl;
    if constexpr (!kHead)
      nh = hn::Mul(hn::Abs(hn::MulAdd(gx, hx, hn::MulAdd(gy, hy, hn::Mul(gz, hz)))), inv);
    *spec = hn::IfThenElse(lit, hn::Mul(hn::Set(df, p.ks), Pow(df, nh, p.shininess)), *spec);
  }
  *diffuse = hn::IfThenElse(lit, hn::MulAdd(hn::Set(df, p.kd), nl, hn::Set(df, p.ka)), *diffuse);
}

/// A shaded colour, min(max(c diffuse + spec, 0), 1). For integer voxels c diffuse + spec is
/// never below 0 (c in [0, 1]; diffuse ka + kd |n.l| and spec ks |n.h|^p with ka, kd, ks >= 0
/// and a finite gradient), so the max changes no bit and is left out; float voxels can be NaN.
template <typename T>
HWY_INLINE VF Shade(VF c, VF diffuse, VF spec) {
  const DF df;
  const VF x = hn::MulAdd(c, diffuse, spec);
  if constexpr (std::is_same_v<T, float>) {
    return hn::Min(hn::Max(x, hn::Zero(df)), hn::Set(df, 1.0f));
  } else {
    return hn::Min(x, hn::Set(df, 1.0f));
  }
}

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

/// kLit: p.lighting != 0 (an unlit kernel carries no gradient); kHead: lit with p.headlight (its
/// light vectors are the ray's direction: six fewer vectors live in the loop); kPlain: a uniform
/// lattice, post-classified (no p.lattice, no pre-integration: the common frame), so the
/// branches on both fold away and the differential lattice's row index is not kept live.
template <typename T, bool kLit, bool kHead, bool kPlain>
void MarchTyped(const MarchParams& p, MarchRays& R, const MarchJob* jobs, int count,
                std::uint64_t* samples) {
  const DF df;
  const DI di;
  const float* const lattice = kPlain ? nullptr : p.lattice;
  const bool preInt = !kPlain && p.preIntegration;
  const int N = static_cast<int>(hn::Lanes(df));
  constexpr int kMaxLanes = HWY_MAX_BYTES / 4;
  constexpr bool kAhead = kLit || HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL;
  const bool ahead = kAhead || preInt;  // the next sample fetched a pass ahead
  const VI sy = hn::Set(di, p.vol.n[1] > 1 ? static_cast<std::int32_t>(p.vol.stride[1]) : 0);
  const VI sz = hn::Set(di, p.vol.n[2] > 1 ? static_cast<std::int32_t>(p.vol.stride[2]) : 0);
  const VF dt = hn::Set(df, p.dt);
  const VF one = hn::Set(df, 1.0f);
  const VF zero = hn::Zero(df);
  std::uint64_t taken = 0;
  // The main loop's fetches, in sample order lane by lane, keep their corners for the next.
  Corners kept;
  kept.base = hn::Set(di, -1);
  for (VF& c : kept.c) c = zero;
  Corners* const reuse = p.reuseCorners ? &kept : nullptr;
  // Persistent lanes: each lane takes the next job when its own ends, so lanes do not idle
  // while the longest run of a vector finishes. Jobs are taken in the caller's order: sorting
  // them longest first (for less idling at the end) cost more than it saved once lanes refill
  // at two idle (the MRI frame is 1-2% faster lit without it, 2-8% unlit).
  VF ox = zero, oy = zero, oz = zero, dx = zero, dy = zero, dz = zero;
  VF wx = zero, wy = zero, wz = zero, len = zero, jit = zero;
  VF Cr = zero, Cg = zero, Cb = zero, A = zero;
  VI k = hn::Zero(di), kEnd = hn::Zero(di), ray = hn::Set(di, -1);
  int nextJob = 0;
  // Every lane vector with its field of JobSlots, for f (floats) and g (ints).
  auto eachField = [&](auto& slots, auto&& f, auto&& g) {
    f(ox, slots.o[0]);
    f(oy, slots.o[1]);
    f(oz, slots.o[2]);
    f(dx, slots.d[0]);
    f(dy, slots.d[1]);
    f(dz, slots.d[2]);
    f(wx, slots.w[0]);
    f(wy, slots.w[1]);
    f(wz, slots.w[2]);
    f(len, slots.len);
    f(jit, slots.jit);
    f(Cr, slots.c[0]);
    f(Cg, slots.c[1]);
    f(Cb, slots.c[2]);
    f(A, slots.c[3]);
    g(k, slots.k);
    g(kEnd, slots.end);
    g(ray, slots.ray);
  };
  // What the passes change (colour, opacity, next and last sample) to slots.
  auto storeMarched = [&](auto& slots) {
    hn::Store(Cr, df, slots.c[0]);
    hn::Store(Cg, df, slots.c[1]);
    hn::Store(Cb, df, slots.c[2]);
    hn::Store(A, df, slots.c[3]);
    hn::Store(k, di, slots.k);
    hn::Store(kEnd, di, slots.end);
  };
  // A lane's colour, opacity and next sample back to its ray.
  auto writeBack = [&](const auto& slots, int l) {
    const int r = slots.ray[l];
    for (int c = 0; c < 4; ++c) R.rgba[c][r] = slots.c[c][l];
    R.next[r] = slots.k[l];
  };
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  // AVX-512 refills in registers: the jobs' rays side by side in job order (at most one job
  // per ray of the packet), idle lanes loading the next jobs' values with one masked expand per
  // field, finished lanes written back bit by bit; through lane slots, as the other targets
  // do, the MRI frame took 2% longer lit and 5% unlit.
  JobSlots<kPacketRays> J;
  for (int j = 0; j < count; ++j) J.take(j, R, jobs[j]);
  unsigned busy = 0;  // lanes holding a job
  auto refill = [&](unsigned live) {
    if (const unsigned done = busy & ~live) {
      JobSlots<kMaxLanes> out;
      storeMarched(out);
      hn::Store(ray, di, out.ray);
      for (unsigned b = done; b; b &= b - 1) writeBack(out, std::countr_zero(b));
    }
    const unsigned idle = ~live & ((1u << N) - 1);
    const int m = std::min(std::popcount(idle), count - nextJob);
    const __mmask16 take = static_cast<__mmask16>(_pdep_u32((1u << m) - 1, idle));
    busy = live | take;
    if (m == 0) return;
    eachField(
        J,
        [&](VF& v, const float* from) {
          v = VF{_mm512_mask_expandloadu_ps(v.raw, take, from + nextJob)};
        },
        [&](VI& v, const std::int32_t* from) {
          v = VI{_mm512_mask_expandloadu_epi32(v.raw, take, from + nextJob)};
        });
    nextJob += m;
  };
  auto liveBits = [](hn::Mask<DF> live) { return static_cast<unsigned>(live.raw); };
#else
  // The other targets through lane slots: finished lanes written back and refilled lane by
  // lane, then every lane reloaded.
  JobSlots<kMaxLanes> L;
  for (int l = 0; l < N; ++l) L.clear(l);
  auto refill = [&](unsigned) {
    storeMarched(L);  // (the rest of the slots is as the lanes loaded it)
    for (int l = 0; l < N; ++l) {
      if (L.ray[l] >= 0 && L.k[l] < L.end[l]) continue;
      if (L.ray[l] >= 0) writeBack(L, l);
      if (nextJob < count)
        L.take(l, R, jobs[nextJob++]);
      else
        L.clear(l);
    }
    eachField(
        L, [&](VF& v, const float* from) { v = hn::Load(df, from); },
        [&](VI& v, const std::int32_t* from) { v = hn::Load(di, from); });
  };
  auto liveBits = [](hn::Mask<DF>) { return 0u; };  // (the lane slots know)
#endif
  // The last jobs, once at most half the lanes hold one, on a uniform lattice without
  // pre-integration: each job's next S samples side by side in S lanes (S = N / Jp, Jp its
  // count rounded up to a power of two, S <= 8), fetched, classified and lit at once, then
  // composited in order with the operations of the loop below, a sample at a time. The same
  // bits in a fraction of the passes: a pass costs about the same with one lane live as with
  // sixteen (its chain of latencies), and such drains took a quarter of the MRI frame's
  // kernel cycles.
  const bool split = p.splitDrain && !lattice && !preInt;
  auto drainSplit = [&](hn::Mask<DF> live) {
    const VI iota = hn::Iota(di, 0);
    const auto liveI = hn::RebindMask(di, live);
    VF jo[3] = {hn::Compress(ox, live), hn::Compress(oy, live), hn::Compress(oz, live)};
    VF jd[3] = {hn::Compress(dx, live), hn::Compress(dy, live), hn::Compress(dz, live)};
    VF jw[3] = {hn::Compress(wx, live), hn::Compress(wy, live), hn::Compress(wz, live)};
    VF jlen = hn::Compress(len, live), jjit = hn::Compress(jit, live);
    VF jC[3] = {hn::Compress(Cr, live), hn::Compress(Cg, live), hn::Compress(Cb, live)};
    VF jA = hn::Compress(A, live);
    VI jk = hn::Compress(k, liveI), jkEnd = hn::Compress(kEnd, liveI),
       jray = hn::Compress(ray, liveI);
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
      VF lx, ly, lz, hx, hy, hz;
      LightOf<kHead>(p, w[0], w[1], w[2], &lx, &ly, &lz, &hx, &hy, &hz);
      const auto jobLane = hn::RebindMask(df, hn::Lt(iota, hn::Set(di, J)));
      while (true) {
        const VI kk = hn::Add(hn::TableLookupLanes(jk, repI), sub);
        const auto valid =
            hn::RebindMask(df, hn::And(used, hn::Lt(kk, hn::TableLookupLanes(jkEnd, repI))));
        const VF tau = UniformTau(kk, ljit, dt);
        const Sample smp =
            SampleAt<T, kLit>(p, tau, o[0], o[1], o[2], d[0], d[1], d[2], sy, sz, true, false);
        const VF tauFull = UniformTau(hn::Add(kk, hn::Set(di, 1)), ljit, dt);
        const VF seg = hn::Sub(hn::Min(tauFull, llen), tau);
        const VF alpha = hn::IfThenElseZero(
            valid, StepAlpha(p, smp, seg, hn::And(valid, hn::Ge(tauFull, llen))));
        VF col[3];
        UnpackRgb(smp.packed, &col[0], &col[1], &col[2]);
        VF litCol[3];  // lit where the sample needs light (and its gradient allows)
        if constexpr (kLit) {
          // Every lane's lit colour as if it needed light (at or below the gradient floor the
          // unlit one), and its unlit colour.
          const VF ad = hn::Set(df, p.ka + p.kd);
          VF diffuse = ad, spec = zero;
          LightTerms<kHead>(p, smp.g, lx, ly, lz, hx, hy, hz, hn::Eq(zero, zero), &diffuse, &spec);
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
  };
  refill(0);
  while (true) {
    auto mask = hn::RebindMask(df, hn::Lt(k, kEnd));
    if (hn::AllFalse(df, mask)) break;  // every lane idle and no job left
    if (split && nextJob >= count && static_cast<int>(hn::CountTrue(df, mask)) <= N / 2) {
      refill(liveBits(mask));  // (writes back lanes whose job was empty from the start)
      drainSplit(mask);
      break;
    }
    // Row start of each lane's lattice (differential sampling); idle lanes read row 0.
    const VI row = hn::Mul(hn::Max(ray, hn::Zero(di)), hn::Set(di, p.latticeStride));
    auto TauOf = [&](VI kk) {
      return lattice ? hn::GatherIndex(df, lattice, hn::Add(row, kk)) : UniformTau(kk, jit, dt);
    };
    VF tau = TauOf(k);
    // Until the next refill a lane fetches at taus from TauOf(k) to min(TauOf(max(k, kEnd) +
    // 1), len) (its next samples, then the one after its last, fetched a pass ahead; a finished
    // lane stays put), and positions o + tau d are monotonic in tau, rounding included: when
    // both ends of every lane lie inside the volume, no fetch needs the clamps (the MRI frame
    // is 2-3% faster without them). Differential lattices keep them.
    bool clamp = true;
    if (!lattice) {
      const VF last = hn::Min(TauOf(hn::Add(hn::Max(k, kEnd), hn::Set(di, 1))), len);
      const VF o[3] = {ox, oy, oz}, d[3] = {dx, dy, dz};
      auto inside = hn::Eq(zero, zero);
      for (int a = 0; a < 3; ++a) {
        const VF q0 = hn::MulAdd(tau, d[a], o[a]), q1 = hn::MulAdd(last, d[a], o[a]);
        const VF hi = hn::Set(df, p.vol.maxIndex[a]);
        inside = hn::And(inside, hn::And(hn::And(hn::Ge(q0, zero), hn::Lt(q0, hi)),
                                         hn::And(hn::Ge(q1, zero), hn::Lt(q1, hi))));
      }
      clamp = !hn::AllTrue(df, inside);
    }
    Sample cur = SampleAt<T, kLit>(p, tau, ox, oy, oz, dx, dy, dz, sy, sz, clamp, preInt, reuse);
    VF lx, ly, lz, hx, hy, hz;
    LightOf<kHead>(p, wx, wy, wz, &lx, &ly, &lz, &hx, &hy, &hz);
    while (!hn::AllFalse(df, mask)) {
      const VF tauNext = hn::Min(TauOf(hn::Add(k, hn::Set(di, 1))), len);
      const VF seg = hn::Sub(tauNext, tau);
      VF sigma = zero, cr = zero, cg = zero, cb = zero;
      // The next sample first, so its gathers' latency overlaps this sample's work; not in an
      // unlit kernel with 16 vector registers (AVX2, SSE4), where the second sample in
      // registers costs more than it hides (5-6% more cycles a sample), unless pre-integration
      // needs it anyway.
      const Sample nextF = ahead ? SampleAt<T, kLit>(p, tauNext, ox, oy, oz, dx, dy, dz, sy, sz,
                                                     clamp, preInt, reuse)
                                 : cur;
      if (preInt) {
        // Mean extinction and emission from the prefix tables; below one entry, the TF itself.
        const VF lim = hn::Set(df, float(p.entries - 1));
        const VF ea = hn::Min(
            hn::Max(hn::Mul(hn::Sub(cur.value, hn::Set(df, p.lo)), hn::Set(df, p.scale)), zero),
            lim);
        const VF eb = hn::Min(
            hn::Max(hn::Mul(hn::Sub(nextF.value, hn::Set(df, p.lo)), hn::Set(df, p.scale)), zero),
            lim);
        const auto near = hn::Lt(hn::Abs(hn::Sub(eb, ea)), one);
        const VI em =
            hn::Mul(EntryOf(p, hn::Mul(hn::Add(cur.value, nextF.value), hn::Set(df, 0.5f))),
                    hn::Set(di, 4));
        const VF lim2 = hn::Set(df, float(p.entries - 2));
        auto prefixAt = [&](VF e, int c) {
          const VF i = hn::Min(hn::Floor(e), lim2);
          const VF w = hn::Sub(e, i);
          const VI idx = hn::Add(hn::Mul(TruncInRange(i), hn::Set(di, 4)), hn::Set(di, c));
          const VF a = hn::GatherIndex(df, p.prefix, idx);
          const VF b = hn::GatherIndex(df, p.prefix, hn::Add(idx, hn::Set(di, 4)));
          return hn::MulAdd(w, hn::Sub(b, a), a);
        };
        const VF diff = hn::IfThenElse(near, one, hn::Sub(eb, ea));
        const VF inv = hn::Div(hn::Set(df, p.scale), diff);
        const VF sFar = hn::Max(zero, hn::Mul(hn::Sub(prefixAt(eb, 3), prefixAt(ea, 3)), inv));
        const auto positive = hn::Gt(sFar, zero);
        const VF safe = hn::IfThenElse(positive, sFar, one);
        auto colour = [&](int c) {
          const VF E = hn::Mul(hn::Sub(prefixAt(eb, c), prefixAt(ea, c)), inv);
          const VF far =
              hn::IfThenElseZero(positive, hn::Min(hn::Max(hn::Div(E, safe), zero), one));
          return hn::IfThenElse(near, hn::GatherIndex(df, p.rgbs, hn::Add(em, hn::Set(di, c))),
                                far);
        };
        sigma =
            hn::IfThenElse(near, hn::GatherIndex(df, p.rgbs, hn::Add(em, hn::Set(di, 3))), sFar);
        // Colour (twelve gathers) only where some lane has extinction.
        if (!hn::AllFalse(df, hn::And(mask, hn::Gt(sigma, zero)))) {
          cr = colour(0);
          cg = colour(1);
          cb = colour(2);
        }
      }
      taken += hn::CountTrue(df, mask);
      VF alpha;
      if (preInt) {
        alpha = hn::IfThenElseZero(mask, hn::Neg(hn::Expm1(df, hn::Neg(hn::Mul(sigma, seg)))));
      } else {
        // Colour from one gather of the packed table, a full step's opacity from another; the
        // exponential only for lanes on their shortened last step (every step under a
        // differential lattice).
        const VF tauFull = TauOf(hn::Add(k, hn::Set(di, 1)));
        const auto last = lattice ? mask : hn::And(mask, hn::Ge(tauFull, len));
        alpha = hn::IfThenElseZero(mask, StepAlpha(p, cur, seg, last));
        // Colour only where some lane has opacity (a fifth of the MRI frame's vectors have none).
        if (!hn::AllFalse(df, hn::Gt(alpha, zero))) UnpackRgb(cur.packed, &cr, &cg, &cb);
      }
      const VF wgt = hn::Mul(hn::Sub(one, A), alpha);
      if constexpr (kLit) {
        const VF ad = hn::Set(df, p.ka + p.kd);
        // Unlit (below the light threshold, or where the gradient vanishes): min(c (ka + kd), 1),
        // the lit formula's with diffuse = ka + kd and no specular term.
        VF diffuse = ad, spec = zero;
        const auto needLight = hn::Ge(wgt, hn::Set(df, p.lightThreshold));
        if (!hn::AllFalse(df, needLight))
          LightTerms<kHead>(p, cur.g, lx, ly, lz, hx, hy, hz, needLight, &diffuse, &spec);
        // (For unlit lanes c ad + 0 rounds as c ad, and is >= 0: the same bits as min(c ad, 1).)
        cr = Shade<T>(cr, diffuse, spec);
        cg = Shade<T>(cg, diffuse, spec);
        cb = Shade<T>(cb, diffuse, spec);
      }
      Cr = hn::MulAdd(wgt, cr, Cr);
      Cg = hn::MulAdd(wgt, cg, Cg);
      Cb = hn::MulAdd(wgt, cb, Cb);
      A = hn::Add(A, wgt);
      // Lanes that reach the termination opacity stop after this sample.
      const auto done = hn::And(mask, hn::Ge(A, hn::Set(df, p.termination)));
      k = hn::Add(k, hn::IfThenElseZero(hn::RebindMask(di, mask), hn::Set(di, 1)));
      kEnd = hn::IfThenElse(hn::RebindMask(di, done), k, kEnd);
      mask = hn::RebindMask(df, hn::Lt(k, kEnd));
      tau = tauNext;
      if (hn::AllFalse(df, mask)) break;
      // Refill once two lanes are idle and more jobs wait: with early termination lanes go
      // idle one by one, and waiting for half of them left the MRI frame's passes at 13.2 live
      // lanes of 16 (now 14.4; refilling at one idle lane costs more than it fills).
      // Once every job has started, the split drain takes over at half the lanes.
      const int breakAt = nextJob < count ? N - 2 : (split ? N / 2 : -1);
      if (static_cast<int>(hn::CountTrue(df, mask)) <= breakAt) break;
      cur = ahead ? nextF
                  : SampleAt<T, kLit>(p, tau, ox, oy, oz, dx, dy, dz, sy, sz, clamp, preInt, reuse);
    }
    refill(liveBits(mask));
  }
  *samples += taken;
}

/// trimToOccupied (march_scalar.cpp) lane by lane, for the lanes in `hit`: the same walk, the
/// same roundings, min and max as the same selects on <. Lanes stay in the loop until the last
/// one's walk ends; what the others compute meanwhile is not used.
HWY_INLINE void TrimToOccupied(const LeafOccupancy& occ, const VF* o, const VF* d, const VF* iv,
                               VF* tn, VF* tf, hn::Mask<DF>* hit) {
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
  const auto lo32 = hn::Set(du, static_cast<std::uint32_t>(occ.mask));
  const auto hi32 = hn::Set(du, static_cast<std::uint32_t>(occ.mask >> 32));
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
      TrimToOccupied(*occ, o, d, iv, &tn, &tf, &hit);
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
      VI k = hn::IfThenElseZero(positive,
                                TruncInRange(hn::Min(hn::Max(guess, zero), hn::Set(df, 2e9f))));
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

void MarchImpl(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
               std::uint64_t* samples) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    // Four kernels a voxel type (each instantiation costs compile time on every target): the
    // common frame (uniform lattice, post-classified) lit by a headlight or unlit, and the
    // general kernel lit (any light) or unlit.
    const bool plain = !p.lattice && !p.preIntegration;
    if (p.lighting && plain && p.headlight)
      MarchTyped<T, true, true, true>(p, rays, jobs, count, samples);
    else if (p.lighting)
      MarchTyped<T, true, false, false>(p, rays, jobs, count, samples);
    else if (plain)
      MarchTyped<T, false, false, true>(p, rays, jobs, count, samples);
    else
      MarchTyped<T, false, false, false>(p, rays, jobs, count, samples);
  });
}

}  // namespace HWY_NAMESPACE
}  // namespace voxplore
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
#include <hwy/targets.h>

namespace voxplore {

HWY_EXPORT(MarchImpl);
HWY_EXPORT(LeafSpansImpl);

namespace {
void marchDispatch(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
                   std::uint64_t* samples) {
  HWY_DYNAMIC_DISPATCH(MarchImpl)(p, rays, jobs, count, samples);
}
void leafSpansDispatch(const MarchRays& rays, const float (*inv)[kPacketRays], int count,
                       std::uint64_t want, const float lo[3], const float hi[3],
                       const LeafOccupancy* occ, float dt, bool samples, LeafSpans* out) {
  HWY_DYNAMIC_DISPATCH(LeafSpansImpl)(rays, inv, count, want, lo, hi, occ, dt, samples, out);
}
}  // namespace

MarchFn marchSimd() {
  return &marchDispatch;
}
LeafSpansFn leafSpansSimd() {
  return &leafSpansDispatch;
}

namespace {
std::int64_t gForced = 0;
}

std::string simdTargetName() {
  // The best of the compiled targets that are supported (and allowed by forceSimdTarget).
  for (std::int64_t t : hwy::SupportedAndGeneratedTargets()) return hwy::TargetName(t);
  return "none";
}

std::string simdTargetNameOf(std::int64_t target) {
  return hwy::TargetName(target);
}

std::vector<std::int64_t> simdTargets() {
  hwy::SetSupportedTargetsForTest(0);
  std::vector<std::int64_t> all = hwy::SupportedAndGeneratedTargets();
  hwy::SetSupportedTargetsForTest(gForced);
  return all;
}

void forceSimdTarget(std::int64_t target) {
  gForced = target;
  hwy::SetSupportedTargetsForTest(target);
}

std::int64_t simdTargetByName(const std::string& name) {
  auto upper = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
  };
  for (std::int64_t t : simdTargets())
    if (upper(hwy::TargetName(t)) == upper(name)) return t;
  return 0;
}

bool simdSupports(const MarchVolume& v) {
  const double bytes = double(v.n[0]) * double(v.n[1]) * double(v.n[2]) * double(voxelSize(v.type));
  return v.n[0] >= 2 && bytes < 2147483647.0 - 64.0;
}

}  // namespace voxplore
#endif  // HWY_ONCE
