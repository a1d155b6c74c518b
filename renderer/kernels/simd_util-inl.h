// Per-target helpers shared by the SIMD kernels (march_simd.cpp, leaf_spans_simd.cpp): each
// includes this once per Highway target, after hwy/foreach_target.h.

// The per-target include guard Highway's foreach_target expects: toggled once per target.
#if defined(VOXPLORE_KERNELS_SIMD_UTIL_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef VOXPLORE_KERNELS_SIMD_UTIL_INL_H_
#undef VOXPLORE_KERNELS_SIMD_UTIL_INL_H_
#else
#define VOXPLORE_KERNELS_SIMD_UTIL_INL_H_
#endif

#include <hwy/highway.h>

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

/// tau of samples k on the uniform lattice (k + j) dt, as sampleTau computes it.
HWY_INLINE VF UniformTau(VI k, VF jitter, VF dt) {
  return hn::Mul(hn::Add(hn::ConvertTo(DF(), k), jitter), dt);
}

}  // namespace HWY_NAMESPACE
}  // namespace voxplore
HWY_AFTER_NAMESPACE();

#endif  // VOXPLORE_KERNELS_SIMD_UTIL_INL_H_
