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

/// The persistent lanes of the projection and isosurface kernels, structure of arrays: each
/// lane's ray (its rebased origin, index-space direction, jitter and lattice row), its job's
/// first, next and end sample, its ray's reductions so far (projection) and the side of its
/// last sample (isosurface); ray -1 when idle.
struct LaneSlots {
  static constexpr int kMax = HWY_MAX_BYTES / 4;
  HWY_ALIGN float o[3][kMax], d[3][kMax], jit[kMax], hi[kMax], lo[kMax], sum[kMax];
  HWY_ALIGN std::int32_t k0[kMax], k[kMax], end[kMax], row[kMax], n[kMax], ray[kMax], before[kMax];

  void take(int l, const MarchParams& p, const MarchRays& R, const ProjectRays& out,
            const MarchJob& job) {
    const int r = job.ray;
    for (int a = 0; a < 3; ++a) {
      o[a][l] = R.o[a][r];
      d[a][l] = R.dir[a][r];
    }
    jit[l] = R.jitter[r];
    hi[l] = out.vmax[r];
    lo[l] = out.vmin[r];
    sum[l] = out.vsum[r];
    n[l] = 0;  // (added back: another lane may hold a job of the same ray)
    k0[l] = k[l] = job.k0;
    end[l] = job.k1;
    row[l] = r * p.latticeStride;
    ray[l] = r;
    before[l] = 0;
  }
  void clear(int l) {
    for (int a = 0; a < 3; ++a) o[a][l] = d[a][l] = 0.0f;
    jit[l] = hi[l] = lo[l] = sum[l] = 0.0f;
    k0[l] = k[l] = end[l] = row[l] = n[l] = before[l] = 0;
    ray[l] = -1;
  }

  /// The N lanes whose job has ended (k at end; idle lanes too) give their ray's reductions
  /// back (with `reduce`: maxima and minima combined with what other lanes gave the ray) and
  /// take the next of `jobs`, `next` counting those taken (the isosurface's, without `reduce`:
  /// past jobs whose ray holds a crossing); true while some lane holds a job.
  bool refill(int N, int& next, const MarchJob* jobs, int count, const MarchParams& p,
              const MarchRays& R, ProjectRays& out, bool reduce) {
    bool busy = false;
    for (int l = 0; l < N; ++l) {
      if (ray[l] >= 0 && k[l] < end[l]) {
        busy = true;
        continue;
      }
      if (reduce && ray[l] >= 0) {
        const int r = ray[l];
        out.vmax[r] = std::max(out.vmax[r], hi[l]);
        out.vmin[r] = std::min(out.vmin[r], lo[l]);
        out.vsum[r] = sum[l];
        out.vcount[r] += n[l];
      }
      if (!reduce)
        while (next < count && out.crossing[jobs[next].ray] >= 0) ++next;
      if (next < count) {
        take(l, p, R, out, jobs[next++]);
        busy = true;
      } else {
        clear(l);
      }
    }
    return busy;
  }
};

/// Persistent lanes, as the march kernel's: a lane whose job ends takes the next once two lanes
/// are idle, so lanes do not wait for the longest job of a vector.
template <typename T>
HWY_NOINLINE void ProjectTyped(const MarchParams& p, const MarchRays& R, ProjectRays& out,
                               const MarchJob* jobs, int count, std::uint64_t* samples) {
  const DF df;
  const DI di;
  const int N = static_cast<int>(hn::Lanes(df));
  const Addressing addr = AddressingOf(p.vol);
  const VF dt = hn::Set(df, p.dt);
  const VI one = hn::Set(di, 1);
  std::uint64_t taken = 0;
  for (int j = 0; j < count; ++j)
    taken += static_cast<std::uint64_t>(std::max(jobs[j].k1 - jobs[j].k0, 0));
  LaneSlots S;
  int next = 0;
  for (int l = 0; l < N; ++l) S.clear(l);
  S.refill(N, next, jobs, count, p, R, out, true);
  VF ox, oy, oz, dx, dy, dz, j, vHi, vLo, vSum;
  VI vN, vk, vEnd, vRow;
  auto load = [&] {
    ox = hn::Load(df, S.o[0]);
    oy = hn::Load(df, S.o[1]);
    oz = hn::Load(df, S.o[2]);
    dx = hn::Load(df, S.d[0]);
    dy = hn::Load(df, S.d[1]);
    dz = hn::Load(df, S.d[2]);
    j = hn::Load(df, S.jit);
    vHi = hn::Load(df, S.hi);
    vLo = hn::Load(df, S.lo);
    vSum = hn::Load(df, S.sum);
    vN = hn::Load(di, S.n);
    vk = hn::Load(di, S.k);
    vEnd = hn::Load(di, S.end);
    vRow = hn::Load(di, S.row);
  };
  load();
  while (true) {
    const auto liveI = hn::Lt(vk, vEnd);
    const int live = static_cast<int>(hn::CountTrue(di, liveI));
    if (live == 0 || (live <= N - 2 && next < count)) {
      // Lanes whose job ended give their ray back and take the next jobs; none left: done.
      hn::Store(vHi, df, S.hi);
      hn::Store(vLo, df, S.lo);
      hn::Store(vSum, df, S.sum);
      hn::Store(vN, di, S.n);
      hn::Store(vk, di, S.k);
      if (!S.refill(N, next, jobs, count, p, R, out, true)) break;
      load();
      continue;
    }
    // Two samples a lane at once (k and k + 1): twice the gathers in flight, whose latency
    // bounds this loop; lanes sample their first point again where a sample is past their end
    // (defined, and discarded).
    const VI k1 = hn::Add(vk, one);
    const auto live1I = hn::Lt(k1, vEnd);
    const auto liveF = hn::RebindMask(df, liveI), live1F = hn::RebindMask(df, live1I);
    auto tauOf = [&](VI kk) {
      return p.lattice ? hn::GatherIndex(df, p.lattice, hn::Add(vRow, kk)) : UniformTau(kk, j, dt);
    };
    const VF t0 = hn::IfThenElseZero(liveF, tauOf(vk));
    const VF t1 = hn::IfThenElseZero(live1F, tauOf(hn::IfThenElse(live1I, k1, vk)));
    const Fetched f0 = Fetch<T>(p.vol, addr, hn::MulAdd(t0, dx, ox), hn::MulAdd(t0, dy, oy),
                                hn::MulAdd(t0, dz, oz), true);
    const Fetched f1 = Fetch<T>(p.vol, addr, hn::MulAdd(t1, dx, ox), hn::MulAdd(t1, dy, oy),
                                hn::MulAdd(t1, dz, oz), true);
    vHi = hn::IfThenElse(liveF, hn::Max(vHi, f0.value), vHi);
    vLo = hn::IfThenElse(liveF, hn::Min(vLo, f0.value), vLo);
    vSum = hn::IfThenElse(liveF, hn::Add(vSum, f0.value), vSum);
    vHi = hn::IfThenElse(live1F, hn::Max(vHi, f1.value), vHi);
    vLo = hn::IfThenElse(live1F, hn::Min(vLo, f1.value), vLo);
    vSum = hn::IfThenElse(live1F, hn::Add(vSum, f1.value), vSum);
    const VI advance = hn::Add(hn::IfThenElseZero(liveI, one), hn::IfThenElseZero(live1I, one));
    vN = hn::Add(vN, advance);
    vk = hn::Add(vk, advance);
  }
  *samples += taken;
}

/// The isosurface mode's search (isoScalar's twin): a lane per job, each stopping at its first
/// pair of consecutive samples on different sides of the isovalue; persistent lanes, as the
/// projection kernel's (a lane whose job ends takes the next once two are idle).
template <typename T>
HWY_NOINLINE void IsoTyped(const MarchParams& p, const MarchRays& R, ProjectRays& out,
                           const MarchJob* jobs, int count, std::uint64_t* samples) {
  const DF df;
  const DI di;
  const int N = static_cast<int>(hn::Lanes(df));
  const Addressing addr = AddressingOf(p.vol);
  const VF dt = hn::Set(df, p.dt), iso = hn::Set(df, p.isoValue);
  const VI one = hn::Set(di, 1);
  std::uint64_t taken = 0;
  LaneSlots S;
  int next = 0;
  for (int l = 0; l < N; ++l) S.clear(l);
  S.refill(N, next, jobs, count, p, R, out, false);
  VF ox, oy, oz, dx, dy, dz, j;
  VI vk0, vk, vEnd, vLast, vRow, before;
  auto load = [&] {
    ox = hn::Load(df, S.o[0]);
    oy = hn::Load(df, S.o[1]);
    oz = hn::Load(df, S.o[2]);
    dx = hn::Load(df, S.d[0]);
    dy = hn::Load(df, S.d[1]);
    dz = hn::Load(df, S.d[2]);
    j = hn::Load(df, S.jit);
    vk0 = hn::Load(di, S.k0);
    vk = hn::Load(di, S.k);
    vEnd = hn::Load(di, S.end);
    vLast = hn::Max(hn::Sub(vEnd, one), vk0);  // (the job's last sample: the lattice's bound)
    vRow = hn::Load(di, S.row);
    before = hn::Load(di, S.before);
  };
  load();
  while (true) {
    const auto liveI = hn::Lt(vk, vEnd);
    const int live = static_cast<int>(hn::CountTrue(di, liveI));
    if (live == 0 || (live <= N - 2 && next < count)) {
      // Lanes whose job ended (at its end, or at its crossing) take the next; none left: done.
      hn::Store(vk, di, S.k);
      hn::Store(vEnd, di, S.end);
      hn::Store(before, di, S.before);
      if (!S.refill(N, next, jobs, count, p, R, out, false)) break;
      load();
      continue;
    }
    // Two samples a lane at once (k and k + 1), as the projection kernel: twice the gathers in
    // flight. Every lane steps on (those past their end sample clamped points, discarded), so
    // that no address waits on the previous sample's value: the crossing tests feed only the
    // masks.
    const VI k1 = hn::Add(vk, one);
    const auto live1I = hn::And(liveI, hn::Lt(k1, vEnd));
    auto tauOf = [&](VI kk) {
      return p.lattice ? hn::GatherIndex(df, p.lattice, hn::Add(vRow, hn::Min(kk, vLast)))
                       : UniformTau(kk, j, dt);
    };
    const VF t0 = tauOf(vk), t1 = tauOf(k1);
    const Fetched f0 = Fetch<T>(p.vol, addr, hn::MulAdd(t0, dx, ox), hn::MulAdd(t0, dy, oy),
                                hn::MulAdd(t0, dz, oz), true);
    const Fetched f1 = Fetch<T>(p.vol, addr, hn::MulAdd(t1, dx, ox), hn::MulAdd(t1, dy, oy),
                                hn::MulAdd(t1, dz, oz), true);
    const VI in0 = hn::IfThenElseZero(hn::RebindMask(di, hn::Ge(f0.value, iso)), one);
    const VI in1 = hn::IfThenElseZero(hn::RebindMask(di, hn::Ge(f1.value, iso)), one);
    const auto crossed0 = hn::And(liveI, hn::And(hn::Gt(vk, vk0), hn::Ne(in0, before)));
    // (Sample k + 1 counts only where k held no crossing: the lane's job ends at its first.)
    const auto step1 = hn::AndNot(crossed0, live1I);
    const auto crossed1 = hn::And(step1, hn::Ne(in1, in0));
    taken += static_cast<std::uint64_t>(live) + hn::CountTrue(di, step1);
    const auto crossed = hn::Or(crossed0, crossed1);
    const VI at = hn::IfThenElse(crossed0, vk, k1);
    if (!hn::AllFalse(di, crossed)) {
      HWY_ALIGN std::int32_t where[LaneSlots::kMax], hit[LaneSlots::kMax];
      hn::Store(at, di, where);
      hn::Store(hn::IfThenElseZero(crossed, one), di, hit);
      for (int l = 0; l < N; ++l) {
        if (!hit[l]) continue;
        std::int32_t& c = out.crossing[S.ray[l]];
        if (c < 0 || where[l] < c) c = where[l];
      }
      vEnd = hn::IfThenElse(crossed, at, vEnd);  // those lanes' jobs end here
    }
    before = hn::IfThenElse(step1, in1, hn::IfThenElse(liveI, in0, before));
    vk = hn::Add(vk, hn::Add(hn::IfThenElseZero(liveI, one), hn::IfThenElseZero(step1, one)));
  }
  *samples += taken;
}

/// isoRefineScalar's twin: the brackets side by side, every lane halving its own until all
/// are short enough.
template <typename T>
HWY_NOINLINE void IsoRefineTyped(const MarchParams& p, IsoBrackets& b, float tolerance) {
  const DF df;
  const DI di;
  const int N = static_cast<int>(hn::Lanes(df));
  const Addressing addr = AddressingOf(p.vol);
  const VF iso = hn::Set(df, p.isoValue), tol = hn::Set(df, tolerance), half = hn::Set(df, 0.5f);
  for (int i0 = 0; i0 < b.count; i0 += N) {
    // (Lanes past the last bracket repeat defined values and are not stored.)
    const VF ox = hn::Load(df, b.o[0] + i0), oy = hn::Load(df, b.o[1] + i0);
    const VF oz = hn::Load(df, b.o[2] + i0), dx = hn::Load(df, b.d[0] + i0);
    const VF dy = hn::Load(df, b.d[1] + i0), dz = hn::Load(df, b.d[2] + i0);
    const auto before = hn::RebindMask(df, hn::Ne(hn::Load(di, b.before + i0), hn::Zero(di)));
    VF lo = hn::Load(df, b.lo + i0), hi = hn::Load(df, b.hi + i0);
    // Once every lane's bracket lies in one cell, its midpoints stay there: the corners fetched
    // last serve every later halving (the same values, so the same bits) without a gather.
    Corners kept;
    kept.base = hn::Set(di, -1);
    auto at = [&](VF t) {
      return Fetch<T>(p.vol, addr, hn::MulAdd(t, dx, ox), hn::MulAdd(t, dy, oy),
                      hn::MulAdd(t, dz, oz), true, &kept);
    };
    for (int n = 0; n < 64; ++n) {
      const VF mid = hn::Mul(half, hn::Add(lo, hi));
      const auto active =
          hn::And(hn::Gt(hn::Sub(hi, lo), tol), hn::And(hn::Gt(mid, lo), hn::Lt(mid, hi)));
      if (hn::AllFalse(df, active)) break;
      const auto inside = hn::Ge(at(mid).value, iso);
      const auto same = hn::Not(hn::Xor(inside, before));
      lo = hn::IfThenElse(hn::And(active, same), mid, lo);
      hi = hn::IfThenElse(hn::AndNot(same, active), mid, hi);
    }
    const VF hit = hn::Mul(half, hn::Add(lo, hi));
    VF gx, gy, gz;
    Gradient(p, at(hit), &gx, &gy, &gz);
    HWY_ALIGN float out[4][HWY_MAX_BYTES / 4];
    hn::Store(hit, df, out[0]);
    hn::Store(gx, df, out[1]);
    hn::Store(gy, df, out[2]);
    hn::Store(gz, df, out[3]);
    for (int l = 0; l < N && i0 + l < b.count; ++l) {
      b.hit[i0 + l] = out[0][l];
      for (int a = 0; a < 3; ++a) b.g[a][i0 + l] = out[1 + a][l];
    }
  }
}

void IsoRefineImpl(const MarchParams& p, IsoBrackets& b, float tolerance) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    IsoRefineTyped<T>(p, b, tolerance);
  });
}

void IsoImpl(const MarchParams& p, const MarchRays& rays, ProjectRays& out, const MarchJob* jobs,
             int count, std::uint64_t* samples) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    IsoTyped<T>(p, rays, out, jobs, count, samples);
  });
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
HWY_EXPORT(IsoImpl);
HWY_EXPORT(IsoRefineImpl);

namespace {
void projectDispatch(const MarchParams& p, const MarchRays& rays, ProjectRays& out,
                     const MarchJob* jobs, int count, std::uint64_t* samples) {
  HWY_DYNAMIC_DISPATCH(ProjectImpl)(p, rays, out, jobs, count, samples);
}
}  // namespace

ProjectFn projectSimd() {
  return &projectDispatch;
}

namespace {
void isoDispatch(const MarchParams& p, const MarchRays& rays, ProjectRays& out,
                 const MarchJob* jobs, int count, std::uint64_t* samples) {
  HWY_DYNAMIC_DISPATCH(IsoImpl)(p, rays, out, jobs, count, samples);
}
}  // namespace

ProjectFn isoSimd() {
  return &isoDispatch;
}

namespace {
void isoRefineDispatch(const MarchParams& p, IsoBrackets& b, float tolerance) {
  HWY_DYNAMIC_DISPATCH(IsoRefineImpl)(p, b, tolerance);
}
}  // namespace

IsoRefineFn isoRefineSimd() {
  return &isoRefineDispatch;
}

}  // namespace voxplore
#endif  // HWY_ONCE
