// The SIMD twin of raySetupScalar (ray_setup.cpp): pixelRay, intersectBox and the rebase in
// double precision, one pixel per lane, every operation in the scalar code's order (compiled
// without contraction into fused multiply-adds, see renderer/CMakeLists.txt), so each lane's
// result is the scalar one bit for bit.

// foreach_target.h re-includes this file once per target and must come first, the per-target
// Highway header after it.
// clang-format off
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/ray_setup_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>
// clang-format on

#include <limits>

#include "kernels/ray_setup.h"

HWY_BEFORE_NAMESPACE();
namespace voxplore {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void RaySetupImpl(const RaySetupParams& s, int x0, int y, RayRow* row) {
  const hn::ScalableTag<double> dd;
  const hn::Rebind<float, decltype(dd)> df;
  const hn::Rebind<std::int32_t, decltype(dd)> di;
  using VD = hn::Vec<decltype(dd)>;
  const int N = static_cast<int>(hn::Lanes(dd));
  const Camera& c = s.camera;
  const CameraFrame& fr = s.frame;
  const double aspect = double(s.width) / double(s.height);
  const double sy = 1.0 - 2.0 * (double(y) + 0.5) / s.height;
  const bool perspective = c.projection == Projection::Perspective;
  const double scale = perspective ? fr.tanHalfFov : 0.5 * c.height;
  const double s2 = sy * scale;  // the up coefficient, the same for the row
  const VD zero = hn::Zero(dd), one = hn::Set(dd, 1.0);
  for (int i = 0; i < kRowRays; i += N) {
    const VD px = hn::Iota(dd, double(x0 + i));
    const VD sx = hn::Sub(hn::Div(hn::Mul(hn::Set(dd, 2.0), hn::Add(px, hn::Set(dd, 0.5))),
                                  hn::Set(dd, double(s.width))),
                          one);
    const VD s1 = hn::Mul(hn::Mul(sx, hn::Set(dd, aspect)), hn::Set(dd, scale));
    VD o[3], d[3];
    if (perspective) {
      VD v[3];
      for (int a = 0; a < 3; ++a) {
        v[a] = hn::Add(hn::Add(hn::Mul(s1, hn::Set(dd, fr.right[a])), hn::Set(dd, s2 * fr.up[a])),
                       hn::Set(dd, fr.forward[a]));
        o[a] = hn::Set(dd, c.eye[a]);
      }
      // glm::normalize: v * (1 / sqrt(dot(v, v))), the dot product summed left to right.
      const VD dot =
          hn::Add(hn::Add(hn::Mul(v[0], v[0]), hn::Mul(v[1], v[1])), hn::Mul(v[2], v[2]));
      const VD r = hn::Div(one, hn::Sqrt(dot));
      for (int a = 0; a < 3; ++a) d[a] = hn::Mul(v[a], r);
    } else {
      for (int a = 0; a < 3; ++a) {
        o[a] = hn::Add(hn::Add(hn::Set(dd, c.eye[a]), hn::Mul(s1, hn::Set(dd, fr.right[a]))),
                       hn::Set(dd, s2 * fr.up[a]));
        d[a] = hn::Set(dd, fr.forward[a]);
      }
    }
    // intersectBox: slabs, parallel axes (+0 or -0) inside or a miss; std::max(a, b) as
    // (a < b ? b : a) and std::min(a, b) as (b < a ? b : a).
    const double inf = std::numeric_limits<double>::infinity();
    VD tn = hn::Set(dd, -inf), tf = hn::Set(dd, inf);
    auto miss = hn::Lt(zero, zero);  // all false
    for (int a = 0; a < 3; ++a) {
      const VD lo = hn::Set(dd, s.boxMin[a]), hi = hn::Set(dd, s.boxMax[a]);
      const auto parallel = hn::Eq(d[a], zero);
      miss = hn::Or(miss, hn::And(parallel, hn::Or(hn::Lt(o[a], lo), hn::Gt(o[a], hi))));
      const VD inv = hn::Div(one, hn::IfThenElse(parallel, one, d[a]));
      const VD ta = hn::Mul(hn::Sub(lo, o[a]), inv), tb = hn::Mul(hn::Sub(hi, o[a]), inv);
      const auto swap = hn::Gt(ta, tb);
      const VD near = hn::IfThenElse(swap, tb, ta), far = hn::IfThenElse(swap, ta, tb);
      tn = hn::IfThenElse(hn::AndNot(parallel, hn::Lt(tn, near)), near, tn);
      tf = hn::IfThenElse(hn::AndNot(parallel, hn::Lt(far, tf)), far, tf);
    }
    auto hit = hn::AndNot(miss, hn::Le(tn, tf));
    const VD t0 = hn::IfThenElse(hn::Lt(tn, zero), zero, tn);
    hit = hn::And(hit, hn::Gt(tf, t0));
    hn::Store(t0, dd, row->t0 + i);
    hn::Store(tf, dd, row->t1 + i);
    hn::Store(hn::DemoteTo(di, hn::IfThenElseZero(hit, one)), di, row->hit + i);
    hn::Store(hn::DemoteTo(df, hn::Sub(tf, t0)), df, row->len + i);
    for (int a = 0; a < 3; ++a) {
      const VD invS = hn::Set(dd, s.invSpacing[a]), origin = hn::Set(dd, s.origin[a]);
      const VD q = hn::Mul(hn::Sub(hn::Add(o[a], hn::Mul(t0, d[a])), origin), invS);
      const VD di3 = hn::Mul(d[a], invS);
      hn::Store(hn::Mul(hn::Sub(o[a], origin), invS), dd, row->eye[a] + i);
      hn::Store(hn::Div(one, di3), dd, row->invDir[a] + i);
      hn::Store(hn::DemoteTo(df, q), df, row->o[a] + i);
      const auto dirF = hn::DemoteTo(df, di3);
      hn::Store(dirF, df, row->dir[a] + i);
      hn::Store(hn::DemoteTo(df, d[a]), df, row->w[a] + i);
      hn::Store(hn::Div(hn::Set(df, 1.0f), dirF), df, row->inv[a] + i);
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace voxplore
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace voxplore {

HWY_EXPORT(RaySetupImpl);

namespace {
void raySetupDispatch(const RaySetupParams& s, int x0, int y, RayRow* row) {
  HWY_DYNAMIC_DISPATCH(RaySetupImpl)(s, x0, y, row);
}
}  // namespace

RaySetupFn raySetupSimd() {
  return &raySetupDispatch;
}

}  // namespace voxplore
#endif  // HWY_ONCE
