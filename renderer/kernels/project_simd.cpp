// The projection modes' SIMD kernel (docs/rendering-model.md, section 10): each job's samples
// reduced to their maximum, minimum, sum and count, one job per lane, with the march kernel's
// fetch and trilinear interpolation (march_sample-inl.h). The scalar twin is projectScalar
// (march_scalar.cpp); a test holds the two together on every instruction set.

// foreach_target.h re-includes this file once per target and must come first, the per-target
// Highway headers after it.
// clang-format off
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/project_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
#include "kernels/simd_util-inl.h"
#include "kernels/march_sample-inl.h"
// clang-format on

#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "kernels/march.h"

HWY_BEFORE_NAMESPACE();
namespace voxplore {
namespace HWY_NAMESPACE {

/// Jobs [j0, j0 + N) side by side: every lane samples its job's next sample until all are done.
template <typename T>
HWY_NOINLINE void ProjectTyped(const MarchParams& p, const MarchRays& R, ProjectRays& out,
                               const MarchJob* jobs, int count, std::uint64_t* samples) {
  const DF df;
  const DI di;
  constexpr int kMax = HWY_MAX_BYTES / 4;
  const int N = static_cast<int>(hn::Lanes(df));
  const VI sy = hn::Set(di, p.vol.n[1] > 1 ? static_cast<std::int32_t>(p.vol.stride[1]) : 0);
  const VI sz = hn::Set(di, p.vol.n[2] > 1 ? static_cast<std::int32_t>(p.vol.stride[2]) : 0);
  const VF dt = hn::Set(df, p.dt);
  const VI one = hn::Set(di, 1);
  std::uint64_t taken = 0;
  for (int j0 = 0; j0 < count; j0 += N) {
    HWY_ALIGN float o[3][kMax], d[3][kMax], jit[kMax], hi[kMax], lo[kMax], sum[kMax];
    HWY_ALIGN std::int32_t k[kMax], end[kMax], row[kMax], n[kMax];
    for (int l = 0; l < N; ++l) {
      const bool job = j0 + l < count;
      const int r = job ? jobs[j0 + l].ray : 0;
      for (int a = 0; a < 3; ++a) {
        o[a][l] = job ? R.o[a][r] : 0.0f;
        d[a][l] = job ? R.dir[a][r] : 0.0f;
      }
      jit[l] = job ? R.jitter[r] : 0.0f;
      hi[l] = out.vmax[r];
      lo[l] = out.vmin[r];
      sum[l] = out.vsum[r];
      n[l] = out.vcount[r];
      k[l] = job ? jobs[j0 + l].k0 : 0;
      end[l] = job ? jobs[j0 + l].k1 : 0;
      row[l] = r * p.latticeStride;
      if (job) taken += static_cast<std::uint64_t>(std::max(end[l] - k[l], 0));
    }
    VF ox = hn::Load(df, o[0]), oy = hn::Load(df, o[1]), oz = hn::Load(df, o[2]);
    VF dx = hn::Load(df, d[0]), dy = hn::Load(df, d[1]), dz = hn::Load(df, d[2]);
    const VF j = hn::Load(df, jit);
    VF vHi = hn::Load(df, hi), vLo = hn::Load(df, lo), vSum = hn::Load(df, sum);
    VI vN = hn::Load(di, n), vk = hn::Load(di, k);
    const VI vEnd = hn::Load(di, end), vRow = hn::Load(di, row);
    while (true) {
      const auto liveI = hn::Lt(vk, vEnd);
      if (hn::AllFalse(di, liveI)) break;
      const auto live = hn::RebindMask(df, liveI);
      const VF tau =
          p.lattice ? hn::GatherIndex(df, p.lattice, hn::Add(vRow, vk)) : UniformTau(vk, j, dt);
      // Lanes past their end sample their first point again (defined, and discarded).
      const VF t = hn::IfThenElseZero(live, tau);
      const Fetched f = Fetch<T>(p.vol, hn::MulAdd(t, dx, ox), hn::MulAdd(t, dy, oy),
                                 hn::MulAdd(t, dz, oz), sy, sz, true);
      vHi = hn::IfThenElse(live, hn::Max(vHi, f.value), vHi);
      vLo = hn::IfThenElse(live, hn::Min(vLo, f.value), vLo);
      vSum = hn::IfThenElse(live, hn::Add(vSum, f.value), vSum);
      vN = hn::Add(vN, hn::IfThenElseZero(liveI, one));
      vk = hn::Add(vk, hn::IfThenElseZero(liveI, one));
    }
    hn::Store(vHi, df, hi);
    hn::Store(vLo, df, lo);
    hn::Store(vSum, df, sum);
    hn::Store(vN, di, n);
    for (int l = 0; l < N && j0 + l < count; ++l) {
      const MarchJob& job = jobs[j0 + l];
      out.vmax[job.ray] = hi[l];
      out.vmin[job.ray] = lo[l];
      out.vsum[job.ray] = sum[l];
      out.vcount[job.ray] = n[l];
    }
  }
  *samples += taken;
}

void ProjectImpl(const MarchParams& p, const MarchRays& rays, ProjectRays& out,
                 const MarchJob* jobs, int count, std::uint64_t* samples) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    ProjectTyped<T>(p, rays, out, jobs, count, samples);
  });
}

}  // namespace HWY_NAMESPACE
}  // namespace voxplore
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace voxplore {

HWY_EXPORT(ProjectImpl);

namespace {
void projectDispatch(const MarchParams& p, const MarchRays& rays, ProjectRays& out,
                     const MarchJob* jobs, int count, std::uint64_t* samples) {
  HWY_DYNAMIC_DISPATCH(ProjectImpl)(p, rays, out, jobs, count, samples);
}
}  // namespace

ProjectFn projectSimd() {
  return &projectDispatch;
}

}  // namespace voxplore
#endif  // HWY_ONCE
