// Per-target pieces of the SIMD march kernel (march_simd.cpp): one sample's corner fetch,
// trilinear value and gradient, its step-table entry, and the lit formula's terms, each the
// scalar twin's arithmetic (march_scalar.cpp) a vector of lanes at a time.

// The per-target include guard Highway's foreach_target expects: toggled once per target.
#if defined(VOXPLORE_KERNELS_MARCH_SAMPLE_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef VOXPLORE_KERNELS_MARCH_SAMPLE_INL_H_
#undef VOXPLORE_KERNELS_MARCH_SAMPLE_INL_H_
#else
#define VOXPLORE_KERNELS_MARCH_SAMPLE_INL_H_
#endif

#include <hwy/contrib/math/math-inl.h>
#include <hwy/highway.h>

#include <cstring>
#include <type_traits>

#include "kernels/march.h"
#include "kernels/simd_util-inl.h"

HWY_BEFORE_NAMESPACE();
namespace voxplore {
namespace HWY_NAMESPACE {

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
  // Lane by lane, the offsets in 64 bits (the index scaled in 32 would wrap past 2^31 bytes).
  const DI di;
  HWY_ALIGN std::int32_t i[HWY_MAX_BYTES / 4], lo[HWY_MAX_BYTES / 4], hi[HWY_MAX_BYTES / 4];
  hn::Store(index, di, i);
  const char* b = static_cast<const char*>(base);
  for (size_t l = 0; l < hn::Lanes(di); ++l) {
    std::memcpy(&lo[l], b + std::ptrdiff_t(kScale) * i[l], sizeof(std::int32_t));
    std::memcpy(&hi[l], b + std::ptrdiff_t(kScale) * i[l] + 4, sizeof(std::int32_t));
  }
  *first = hn::Load(di, lo);
  *second = hn::Load(di, hi);
#endif
}

/// Where a kernel call's corner fetches read the volume.
/// Voxel indices are computed in wrapping 32-bit arithmetic and offset from `base`, the voxel
/// `origin`: for volumes of fewer than 2^31 voxel indices origin 0 (the data), for those of
/// fewer than 2^32 the voxel 2^31, so that every index's wrapped difference from it is its
/// exact signed offset and the gathers keep their 32-bit indices (scaled by the voxel size in
/// the instruction: 2^31 voxels each side, whatever the type), at the cost of small volumes.
/// Volumes with larger indices take `wide` (FetchCornersWide).
struct Addressing {
  const std::uint8_t* base;
  VI origin;  ///< the origin's index, wrapped to 32 bits
  VI sy, sz;  ///< row and slice strides wrapped to 32 bits (0 on an axis of size 1)
  bool wide;
};

/// Voxel indices below this are 32-bit offsets from the voxel 2^31 (Addressing).
inline constexpr std::int64_t kWindowIndices = std::int64_t{1} << 32;

HWY_INLINE Addressing AddressingOf(const MarchVolume& v) {
  const DI di;
  const std::int64_t sy = v.n[1] > 1 ? v.stride[1] : 0, sz = v.n[2] > 1 ? v.stride[2] : 0;
  // The largest index a fetch reads: the last cell's far corner.
  const std::int64_t last =
      std::int64_t(v.n[0] - 1) + std::int64_t(v.n[1] - 1) * sy + std::int64_t(v.n[2] - 1) * sz;
  Addressing a;
  const std::int64_t origin = last < (std::int64_t{1} << 31) ? 0 : std::int64_t{1} << 31;
  a.wide = last >= kWindowIndices;
  a.base = v.data + (a.wide ? 0 : origin * std::int64_t(voxelSize(v.type)));
  a.origin = hn::Set(di, static_cast<std::int32_t>(static_cast<std::uint32_t>(origin)));
  a.sy = hn::Set(di, static_cast<std::int32_t>(static_cast<std::uint32_t>(sy)));
  a.sz = hn::Set(di, static_cast<std::int32_t>(static_cast<std::uint32_t>(sz)));
  return a;
}

/// Per lane the 32-bit word at byte address base + kScale * index (signed): the hardware
/// gather on AVX-512 and AVX2, four loads on SSE4.
template <int kScale>
HWY_INLINE VI GatherScaled(const void* base, VI index) {
#if HWY_TARGET == HWY_AVX3 || HWY_TARGET == HWY_AVX3_DL
  return VI{_mm512_i32gather_epi32(index.raw, base, kScale)};
#elif HWY_TARGET == HWY_AVX2
  return VI{_mm256_i32gather_epi32(static_cast<const int*>(base), index.raw, kScale)};
#else
  const DI di;
  HWY_ALIGN std::int32_t i[HWY_MAX_BYTES / 4], out[HWY_MAX_BYTES / 4];
  hn::Store(index, di, i);
  const char* b = static_cast<const char*>(base);
  for (size_t l = 0; l < hn::Lanes(di); ++l)
    std::memcpy(&out[l], b + std::ptrdiff_t(kScale) * i[l], sizeof(std::int32_t));
  return hn::Load(di, out);
#endif
}

/// The eight corners of each lane's cell, its first corner at offset `first` from a.base, in
/// the order c[x + 2y + 4z] (rows (y0 z0), (y1 z0), (y0 z1), (y1 z1)).
template <typename T>
HWY_INLINE void FetchCorners(const Addressing& a, VI first, VF* c) {
  const DF df;
  const DI di;
  const VI rows[4] = {first, hn::Add(first, a.sy), hn::Add(first, a.sz),
                      hn::Add(hn::Add(first, a.sy), a.sz)};
  if constexpr (std::is_same_v<T, float>) {
    // Voxels x and x+1 of each row as one 64-bit element (GatherPairs).
    for (int r = 0; r < 4; ++r) {
      VI x0, x1;
      GatherPairs<4>(a.base, rows[r], &x0, &x1);
      c[2 * r] = hn::BitCast(df, x0);
      c[2 * r + 1] = hn::BitCast(df, x1);
    }
  } else {
    for (int r = 0; r < 4; ++r) {
      // Voxels x and x+1 in one load, the offset scaled by the voxel size in the gather.
      const VI pair = GatherScaled<sizeof(T)>(a.base, rows[r]);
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

/// FetchCorners for volumes whose indices reach 2^32 or more (Addressing::wide), the lanes'
/// cells (x, y, z): 32-bit offsets from the lanes' lowest slice when every corner lies within
/// 2^31 voxels of it (the lanes of a packet are near each other), else each lane's 64-bit
/// index, its corners read one by one. Inline: out of line, the call (which may clobber every
/// vector register) made the common fetch's loop spill.
template <typename T>
HWY_INLINE void FetchCornersWide(const MarchVolume& v, const Addressing& a, VI x, VI y, VI z,
                                 VF* c) {
  const DF df;
  const DI di;
  const std::int64_t sy = v.n[1] > 1 ? v.stride[1] : 0, sz = v.n[2] > 1 ? v.stride[2] : 0;
  const std::int32_t z0 = hn::GetLane(hn::MinOfLanes(di, z));
  const std::int32_t z1 = hn::GetLane(hn::MaxOfLanes(di, z));
  // The largest offset from the slice z0's first voxel: the far corner of a cell in slice z1.
  const std::int64_t reach =
      std::int64_t(v.n[0] - 1) + std::int64_t(v.n[1] - 1) * sy + (std::int64_t(z1) - z0 + 1) * sz;
  if (reach < (std::int64_t{1} << 31)) {
    Addressing slab = a;
    slab.base = v.data + std::int64_t(z0) * sz * std::int64_t(sizeof(T));
    const VI first =
        hn::Add(hn::Add(x, hn::Mul(y, a.sy)), hn::Mul(hn::Sub(z, hn::Set(di, z0)), a.sz));
    FetchCorners<T>(slab, first, c);
    return;
  }
  constexpr int kMax = HWY_MAX_BYTES / 4;
  HWY_ALIGN std::int32_t cx[kMax], cy[kMax], cz[kMax];
  HWY_ALIGN float out[8][kMax];
  hn::Store(x, di, cx);
  hn::Store(y, di, cy);
  hn::Store(z, di, cz);
  const T* data = reinterpret_cast<const T*>(v.data);
  for (size_t l = 0; l < hn::Lanes(df); ++l) {
    const std::int64_t i =
        std::int64_t(cx[l]) + std::int64_t(cy[l]) * v.stride[1] + std::int64_t(cz[l]) * v.stride[2];
    const std::int64_t row[4] = {i, i + sy, i + sz, i + sy + sz};
    for (int r = 0; r < 4; ++r) {
      out[2 * r][l] = static_cast<float>(data[row[r]]);
      out[2 * r + 1][l] = static_cast<float>(data[row[r] + 1]);
    }
  }
  for (int k = 0; k < 8; ++k) c[k] = hn::Load(df, out[k]);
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
HWY_INLINE Fetched Fetch(const MarchVolume& vol, const Addressing& at, VF qx, VF qy, VF qz,
                         bool clamp, Corners* last = nullptr) {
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
  // (Wrapping: the exact offset from the origin, Addressing; an axis of size 1 has cell 0.)
  const VI base = hn::Sub(
      hn::Add(hn::Add(cell[0], hn::Mul(cell[1], at.sy)), hn::Mul(cell[2], at.sz)), at.origin);
  VF c[8];
  if (HWY_UNLIKELY(at.wide)) {
    // (Wrapped offsets of cells 2^32 indices apart are equal: no corners kept.)
    FetchCornersWide<T>(vol, at, cell[0], cell[1], cell[2], c);
  } else if (last && hn::AllTrue(di, hn::Eq(base, last->base))) {
    for (int i = 0; i < 8; ++i) c[i] = last->c[i];
  } else {
    FetchCorners<T>(at, base, c);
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
/// one 64-bit load (two 8-lane 64-bit gathers cost less than two 32-bit gathers of 16 lanes:
/// docs/architecture.md, tuning).
HWY_INLINE void GatherStep(const MarchStep* table, VI e, VF* alpha, VI* packed) {
  static_assert(sizeof(MarchStep) == 8, "alpha and colour in one 64-bit entry");
  VI a;
  GatherPairs<8>(table, e, &a, packed);
  *alpha = hn::BitCast(DF(), a);
}

/// The lanes whose step-table entry is marked kExactEntry (the packed colour's sign bit).
HWY_INLINE hn::Mask<DI> ExactLanes(VI packed) {
  return hn::Lt(packed, hn::Zero(DI()));
}

/// For the lanes in `exact`, the full step's opacity and packed colour from the control points
/// (exactSample, the scalar twin's function), and their extinction where `sigma` is given: a
/// lane at a time, rarely (a sample falls in a marked entry only near a sharp feature). Out of
/// line, so that the hot loop keeps its registers.
inline HWY_NOINLINE void ExactSamples(const MarchParams& p, VF value, hn::Mask<DI> exact, VF* alpha,
                                      VI* packed, VF* sigma) {
  const DF df;
  const DI di;
  constexpr int kMax = HWY_MAX_BYTES / 4;
  HWY_ALIGN float v[kMax], a[kMax], s[kMax];
  HWY_ALIGN std::int32_t c[kMax], m[kMax];
  hn::Store(value, df, v);
  hn::Store(*alpha, df, a);
  hn::Store(*packed, di, c);
  hn::Store(hn::VecFromMask(di, exact), di, m);
  if (sigma) hn::Store(*sigma, df, s);
  for (size_t l = 0; l < hn::Lanes(df); ++l) {
    if (!m[l]) continue;
    MarchStep st;
    exactSample(p, v[l], &st, &s[l]);
    a[l] = st.alpha;
    c[l] = static_cast<std::int32_t>(st.rgb);
  }
  *alpha = hn::Load(df, a);
  *packed = hn::Load(di, c);
  if (sigma) *sigma = hn::Load(df, s);
}

/// `covered` (MarchTuning::entriesCover, and v interpolated from the volume's voxels): the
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
                           const Addressing& at, bool clamp, bool pre, Corners* last = nullptr) {
  const Fetched f = Fetch<T>(p.vol, at, hn::MulAdd(tau, dx, ox), hn::MulAdd(tau, dy, oy),
                             hn::MulAdd(tau, dz, oz), clamp, last);
  Sample s;
  s.value = f.value;
  if constexpr (kLit) {
    Gradient(p, f, &s.g[0], &s.g[1], &s.g[2]);
  } else {
    s.g[0] = s.g[1] = s.g[2] = hn::Zero(DF());
  }
  if (!pre) {
    GatherStep(p.step, EntryOf(p, s.value, !std::is_same_v<T, float> && p.tuning.entriesCover),
               &s.alpha, &s.packed);
    const auto exact = ExactLanes(s.packed);
    if (HWY_UNLIKELY(!hn::AllFalse(DI(), exact)))
      ExactSamples(p, s.value, exact, &s.alpha, &s.packed, nullptr);
  } else {
    s.alpha = hn::Zero(DF());
    s.packed = hn::Zero(DI());
  }
  return s;
}

/// A post-classified sample's opacity over its segment `seg`: the step table's for a full step,
/// and where `last` (its ray's shortened last step; every step under a differential lattice)
/// 1 - exp(-sigma seg), the exponential only when some lane needs it.
HWY_INLINE VF StepAlpha(const MarchParams& p, const Sample& s, VF seg, hn::Mask<DF> last) {
  const DF df;
  const DI di;
  if (hn::AllFalse(df, last)) return s.alpha;
  const VI e = EntryOf(p, s.value);
  VF sigma = hn::GatherIndex(df, p.rgbs, hn::Add(hn::Mul(e, hn::Set(di, 4)), hn::Set(di, 3)));
  // A marked entry's sample (SampleAt took its step's opacity from the control points): its
  // extinction from them too.
  const auto exact = hn::And(ExactLanes(s.packed), hn::RebindMask(di, last));
  if (HWY_UNLIKELY(!hn::AllFalse(di, exact))) {
    VF alpha = s.alpha;
    VI packed = s.packed;
    ExactSamples(p, s.value, exact, &alpha, &packed, &sigma);
  }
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
/// h = normalise(l - w) = l (docs/rendering-model.md, section 5), so |n.h| has the bits of |n.l|
/// (which kHead uses directly). A fixed light: l, and for Phong the unit half vector (zero
/// otherwise).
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
  if (p.lighting != LightingMode::Phong) return;
  VF x = hn::Sub(*lx, wx), y = hn::Sub(*ly, wy), z = hn::Sub(*lz, wz);
  const VF hl = hn::Sqrt(hn::MulAdd(x, x, hn::MulAdd(y, y, hn::Mul(z, z))));
  const auto hok = hn::Gt(hl, zero);
  const VF hinv = hn::IfThenElseZero(hok, hn::Div(one, hn::IfThenElse(hok, hl, one)));
  *hx = hn::Mul(x, hinv);
  *hy = hn::Mul(y, hinv);
  *hz = hn::Mul(z, hinv);
}

/// Where `want` and the gradient g is above the floor (docs/rendering-model.md, section 5), the lit
/// formula's terms: diffuse ka + kd |n.l| and, for Phong, specular ks |n.h|^p (n.h = n.l for kHead,
/// a headlight); elsewhere *diffuse and *spec are kept (the caller's ka + kd and 0: the unlit
/// colour). l and h as LightOf gives them.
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
  if (p.lighting == LightingMode::Phong) {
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

}  // namespace HWY_NAMESPACE
}  // namespace voxplore
HWY_AFTER_NAMESPACE();

#endif  // VOXPLORE_KERNELS_MARCH_SAMPLE_INL_H_
