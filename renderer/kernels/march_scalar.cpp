#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <limits>
#include <type_traits>

#include "core/transfer_function.h"
#include "kernels/march.h"

namespace voxplore {

namespace {

struct Corners {
  float c[8];  // c[x + 2y + 4z]
  float f[3];
};

template <typename T>
float voxel(const MarchVolume& v, std::int64_t i) {
  return static_cast<float>(reinterpret_cast<const T*>(v.data)[i]);
}

template <typename T>
float fetch(const MarchVolume& v, const float q[3], Corners& k) {
  std::int64_t base = 0;
  std::int64_t step[3];
  for (int a = 0; a < 3; ++a) {
    const float x = std::clamp(q[a], 0.0f, v.maxIndex[a]);
    const float c = std::min(std::floor(x), v.maxCell[a]);
    k.f[a] = x - c;
    base += static_cast<std::int64_t>(c) * v.stride[a];
    step[a] = v.n[a] > 1 ? v.stride[a] : 0;
  }
  for (int i = 0; i < 8; ++i)
    k.c[i] = voxel<T>(
        v, base + ((i & 1) ? step[0] : 0) + ((i & 2) ? step[1] : 0) + ((i & 4) ? step[2] : 0));
  const float x = k.f[0], y = k.f[1], z = k.f[2];
  const float c00 = k.c[0] + x * (k.c[1] - k.c[0]), c10 = k.c[2] + x * (k.c[3] - k.c[2]);
  const float c01 = k.c[4] + x * (k.c[5] - k.c[4]), c11 = k.c[6] + x * (k.c[7] - k.c[6]);
  const float c0 = c00 + y * (c10 - c00), c1 = c01 + y * (c11 - c01);
  return c0 + z * (c1 - c0);
}

/// World-space gradient of the trilinear interpolant from the same eight corners (paper 6.2), in
/// the SIMD kernel's order: d/dz the difference of the two z planes, d/dy the z-interpolated
/// differences of the rows, d/dx the x differences interpolated in y and z.
void gradient(const MarchParams& p, const Corners& k, float g[3]) {
  const float x = k.f[0], y = k.f[1], z = k.f[2];
  const float* c = k.c;
  float dx[4], row[4];
  for (int r = 0; r < 4; ++r) {
    dx[r] = c[2 * r + 1] - c[2 * r];
    row[r] = c[2 * r] + x * dx[r];
  }
  const float x0 = dx[0] + y * (dx[1] - dx[0]), x1 = dx[2] + y * (dx[3] - dx[2]);
  const float y0 = row[1] - row[0], y1 = row[3] - row[2];
  const float p0 = row[0] + y * y0, p1 = row[2] + y * y1;
  g[0] = (x0 + z * (x1 - x0)) * p.invSpacing[0];
  g[1] = (y0 + z * (y1 - y0)) * p.invSpacing[1];
  g[2] = (p1 - p0) * p.invSpacing[2];
}

}  // namespace

void lightColor(const MarchParams& p, const float g[3], const float w[3], float c[3]) {
  const float gl = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  if (!(gl > p.gradientFloor)) {
    for (int i = 0; i < 3; ++i) c[i] = std::min(c[i] * (p.ka + p.kd), 1.0f);
    return;
  }
  const float n[3] = {g[0] / gl, g[1] / gl, g[2] / gl};
  const float l[3] = {p.headlight ? -w[0] : p.light[0], p.headlight ? -w[1] : p.light[1],
                      p.headlight ? -w[2] : p.light[2]};
  const float nl = std::abs(n[0] * l[0] + n[1] * l[1] + n[2] * l[2]);
  float spec = 0;
  if (p.lighting == LightingMode::Phong) {
    // The unit half vector (the SIMD twin normalises it once per ray); a headlight's,
    // normalise(-w - w), is l itself (docs/rendering-model.md, section 5), so n.h = n.l.
    float nh = nl;
    if (!p.headlight) {
      float h[3] = {l[0] - w[0], l[1] - w[1], l[2] - w[2]};
      const float hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
      const float hinv = hl > 0 ? 1.0f / hl : 0.0f;
      for (float& x : h) x *= hinv;
      nh = std::abs(n[0] * h[0] + n[1] * h[1] + n[2] * h[2]);
    }
    spec = p.ks * std::pow(nh, p.shininess);  // the SIMD twin squares for whole exponents
  }
  for (int i = 0; i < 3; ++i) c[i] = std::clamp(c[i] * (p.ka + p.kd * nl) + spec, 0.0f, 1.0f);
}

void exactSample(const MarchParams& p, float v, MarchStep* step, float* sigma) {
  const TransferFunction& tf = *p.tf.tf;
  const glm::dvec3 c = tf.colorAt(v);
  *sigma = float(extinction(tf.opacityAt(v), p.tf.u));
  // As stepTable and the table's 10-bit colour (TfTables::packedRgb).
  step->alpha = float(-std::expm1(-double(*sigma) * double(p.dt)));
  auto q10 = [](double x) { return std::uint32_t(std::lround(std::clamp(x, 0.0, 1.0) * 1023.0)); };
  step->rgb = q10(c.r) | q10(c.g) << 10 | q10(c.b) << 20 | kExactEntry;
}

void exactSegment(const MarchParams& p, float va, float vb, float* sigma, float rgb[3]) {
  // The reference renderer's pre-integration (docs/rendering-model.md, section 4).
  const TransferFunction& tf = *p.tf.tf;
  const double u = p.tf.u;
  const float ea = std::clamp((va - p.lo) * p.scale, 0.0f, float(p.entries - 1));
  const float eb = std::clamp((vb - p.lo) * p.scale, 0.0f, float(p.entries - 1));
  double D;
  glm::dvec3 E;
  if (std::abs(eb - ea) < 1.0f) {
    D = meanExtinction(tf, va, vb, u);
    E = meanEmission(tf, va, vb, u);
  } else {
    // The integrals from lo at v: the table's at the start of v's interval, and from there to v
    // in closed form ((b - a) times a mean over [a, b] keeps the sign of either order).
    auto integrals = [&](float v, float e, double* S, glm::dvec3* Ev) {
      const int i = std::min(static_cast<int>(e), p.entries - 2);
      const double x = p.tf.lo + i * p.tf.step, d = double(v) - x;
      const float* t = p.prefix + 4 * i;
      *S = std::abs(double(t[3])) + d * meanExtinction(tf, x, v, u);
      *Ev = glm::dvec3(t[0], t[1], t[2]) + d * meanEmission(tf, x, v, u);
    };
    double Sa, Sb;
    glm::dvec3 Ea, Eb;
    integrals(va, ea, &Sa, &Ea);
    integrals(vb, eb, &Sb, &Eb);
    const double inv = 1.0 / (double(vb) - double(va));
    D = std::max(0.0, (Sb - Sa) * inv);
    E = (Eb - Ea) * inv;
  }
  const glm::dvec3 c = D > 0 ? glm::clamp(E / D, 0.0, 1.0) : tf.colorAt(va);
  *sigma = float(D);
  for (int i = 0; i < 3; ++i) rgb[i] = float(c[i]);
}

float sampleField(const MarchParams& p, const float q[3], float g[3]) {
  return dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    Corners k;
    const float v = fetch<T>(p.vol, q, k);
    if (g) gradient(p, k, g);
    return v;
  });
}

namespace {

int entryOf(const MarchParams& p, float v) {
  const float e = (v - p.lo) * p.scale + 0.5f;
  const int i = static_cast<int>(e);
  return std::clamp(i, 0, p.entries - 1);
}

/// Mean extinction and emission of the segment va -> vb from the prefix tables.
void preIntegrate(const MarchParams& p, float va, float vb, float& sigma, float rgb[3]) {
  const float ea = std::clamp((va - p.lo) * p.scale, 0.0f, float(p.entries - 1));
  const float eb = std::clamp((vb - p.lo) * p.scale, 0.0f, float(p.entries - 1));
  // The prefix interval an end lies in (as prefixAt reads it), marked by its S's sign.
  auto marked = [&](float e) {
    return std::signbit(p.prefix[4 * std::min(static_cast<int>(e), p.entries - 2) + 3]);
  };
  if (marked(ea) || marked(eb)) return exactSegment(p, va, vb, &sigma, rgb);
  if (std::abs(eb - ea) < 1.0f) {  // below one entry: the TF value itself, never a division
    const float* e = p.rgbs + 4 * entryOf(p, 0.5f * (va + vb));
    sigma = e[3];
    rgb[0] = e[0];
    rgb[1] = e[1];
    rgb[2] = e[2];
    return;
  }
  auto prefixAt = [&](float e, int c) {
    const int i = std::min(static_cast<int>(e), p.entries - 2);
    const float w = e - float(i);
    const float x = std::abs(p.prefix[4 * i + c]), y = std::abs(p.prefix[4 * (i + 1) + c]);
    return x + w * (y - x);
  };
  const float inv = p.scale / (eb - ea);  // 1 / (vb - va) in data units
  sigma = std::max(0.0f, (prefixAt(eb, 3) - prefixAt(ea, 3)) * inv);
  for (int c = 0; c < 3; ++c) {
    const float E = (prefixAt(eb, c) - prefixAt(ea, c)) * inv;
    rgb[c] = sigma > 0 ? std::clamp(E / sigma, 0.0f, 1.0f) : 0.0f;
  }
}

template <typename T>
void marchTyped(const MarchParams& p, MarchRays& R, const MarchJob* jobs, int count,
                std::uint64_t* samples) {
  std::uint64_t taken = 0;
  for (int jdx = 0; jdx < count; ++jdx) {
    const MarchJob& job = jobs[jdx];
    const int r = job.ray;
    const float o[3] = {R.o[0][r], R.o[1][r], R.o[2][r]};
    const float d[3] = {R.dir[0][r], R.dir[1][r], R.dir[2][r]};
    const float w[3] = {R.w[0][r], R.w[1][r], R.w[2][r]};
    const float len = R.len[r], j = R.jitter[r];
    float C[3] = {R.rgba[0][r], R.rgba[1][r], R.rgba[2][r]};
    float A = R.rgba[3][r];
    Corners k;
    float tau = sampleTau(p, r, job.k0, j);
    float q[3] = {o[0] + tau * d[0], o[1] + tau * d[1], o[2] + tau * d[2]};
    float va = fetch<T>(p.vol, q, k);
    int kk = job.k0;
    for (; kk < job.k1; ++kk) {
      const float tauNext = std::min(sampleTau(p, r, kk + 1, j), len);
      const float seg = tauNext - tau;
      float sigma, rgb[3];
      MarchStep step{};
      float vb = 0;
      Corners kb;
      if (p.preIntegration) {
        const float qb[3] = {o[0] + tauNext * d[0], o[1] + tauNext * d[1], o[2] + tauNext * d[2]};
        vb = fetch<T>(p.vol, qb, kb);
        preIntegrate(p, va, vb, sigma, rgb);
      } else {
        const int e = entryOf(p, va);
        step = p.step[e];
        sigma = p.rgbs[4 * e + 3];
        if (step.rgb & kExactEntry) exactSample(p, va, &step, &sigma);
        const std::uint32_t c = step.rgb;
        rgb[0] = float(c & 1023u) * (1.0f / 1023.0f);
        rgb[1] = float((c >> 10) & 1023u) * (1.0f / 1023.0f);
        rgb[2] = float((c >> 20) & 1023u) * (1.0f / 1023.0f);
      }
      ++taken;
      // A full step's opacity comes from the table; the shortened last one is computed.
      const bool full = !p.preIntegration && !p.lattice && sampleTau(kk + 1, j, p.dt) < len;
      const float alpha = full ? step.alpha : -std::expm1(-sigma * seg);
      if (alpha > 0) {
        float c[3] = {rgb[0], rgb[1], rgb[2]};
        if (p.lighting != LightingMode::Off) {
          float g[3];
          gradient(p, k, g);
          if ((1 - A) * alpha < p.lightThreshold)
            for (float& x : c) x = std::min(x * (p.ka + p.kd), 1.0f);
          else
            lightColor(p, g, w, c);
        }
        const float wgt = (1 - A) * alpha;
        C[0] += wgt * c[0];
        C[1] += wgt * c[1];
        C[2] += wgt * c[2];
        A += wgt;
        if (A >= p.termination) {
          ++kk;
          break;
        }
      }
      tau = tauNext;
      if (p.preIntegration) {
        va = vb;
        k = kb;
      } else if (kk + 1 < job.k1) {
        q[0] = o[0] + tau * d[0];
        q[1] = o[1] + tau * d[1];
        q[2] = o[2] + tau * d[2];
        va = fetch<T>(p.vol, q, k);
      }
    }
    R.rgba[0][r] = C[0];
    R.rgba[1][r] = C[1];
    R.rgba[2][r] = C[2];
    R.rgba[3][r] = A;
    R.next[r] = kk;
  }
  *samples += taken;
}

/// The projection modes' twin of project_simd.cpp: each job's samples reduced to their maximum,
/// minimum, sum and count.
template <typename T>
void projectTyped(const MarchParams& p, const MarchRays& R, ProjectRays& out, const MarchJob* jobs,
                  int count, std::uint64_t* samples) {
  for (int i = 0; i < count; ++i) {
    const MarchJob& job = jobs[i];
    const int r = job.ray;
    const float o[3] = {R.o[0][r], R.o[1][r], R.o[2][r]};
    const float d[3] = {R.dir[0][r], R.dir[1][r], R.dir[2][r]};
    float hi = out.vmax[r], lo = out.vmin[r], sum = out.vsum[r];
    std::int32_t n = out.vcount[r];
    Corners corners;
    for (std::int32_t k = job.k0; k < job.k1; ++k) {
      const float tau = sampleTau(p, r, k, R.jitter[r]);
      // o + tau d as the SIMD twin's fused multiply-adds round it on FMA targets or not: the
      // test holds the two within rounding.
      const float q[3] = {o[0] + tau * d[0], o[1] + tau * d[1], o[2] + tau * d[2]};
      const float v = fetch<T>(p.vol, q, corners);
      hi = std::max(hi, v);
      lo = std::min(lo, v);
      sum += v;
      ++n;
    }
    if (job.k1 > job.k0) *samples += static_cast<std::uint64_t>(job.k1 - job.k0);
    out.vmax[r] = hi;
    out.vmin[r] = lo;
    out.vsum[r] = sum;
    out.vcount[r] = n;
  }
}

template <typename T>
void isoTyped(const MarchParams& p, const MarchRays& R, ProjectRays& out, const MarchJob* jobs,
              int count, std::uint64_t* samples) {
  for (int i = 0; i < count; ++i) {
    const MarchJob& job = jobs[i];
    const int r = job.ray;
    if (out.crossing[r] >= 0) continue;  // (an earlier job of the ray found its crossing)
    const float o[3] = {R.o[0][r], R.o[1][r], R.o[2][r]};
    const float d[3] = {R.dir[0][r], R.dir[1][r], R.dir[2][r]};
    Corners corners;
    bool before = false;
    for (std::int32_t k = job.k0; k < job.k1; ++k) {
      const float tau = sampleTau(p, r, k, R.jitter[r]);
      const float q[3] = {o[0] + tau * d[0], o[1] + tau * d[1], o[2] + tau * d[2]};
      const bool inside = fetch<T>(p.vol, q, corners) >= p.isoValue;
      ++*samples;
      if (k > job.k0 && inside != before) {
        out.crossing[r] = k;
        break;
      }
      before = inside;
    }
  }
}

template <typename T>
void isoRefineTyped(const MarchParams& p, IsoBrackets& b, float tolerance) {
  for (int i = 0; i < b.count; ++i) {
    auto at = [&](float tau, Corners& k) {
      const float q[3] = {b.o[0][i] + tau * b.d[0][i], b.o[1][i] + tau * b.d[1][i],
                          b.o[2][i] + tau * b.d[2][i]};
      return fetch<T>(p.vol, q, k);
    };
    float lo = b.lo[i], hi = b.hi[i];
    Corners k;
    for (int n = 0; n < 64 && hi - lo > tolerance; ++n) {
      const float mid = 0.5f * (lo + hi);
      if (mid <= lo || mid >= hi) break;  // (no float between them)
      ((at(mid, k) >= p.isoValue) == (b.before[i] != 0) ? lo : hi) = mid;
    }
    b.hit[i] = 0.5f * (lo + hi);
    at(b.hit[i], k);
    float g[3];
    gradient(p, k, g);
    for (int a = 0; a < 3; ++a) b.g[a][i] = g[a];
  }
}

}  // namespace

void isoRefineScalar(const MarchParams& p, IsoBrackets& b, float tolerance) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    isoRefineTyped<T>(p, b, tolerance);
  });
}

void isoScalar(const MarchParams& p, const MarchRays& rays, ProjectRays& out, const MarchJob* jobs,
               int count, std::uint64_t* samples) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    isoTyped<T>(p, rays, out, jobs, count, samples);
  });
}

void projectScalar(const MarchParams& p, const MarchRays& rays, ProjectRays& out,
                   const MarchJob* jobs, int count, std::uint64_t* samples) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    projectTyped<T>(p, rays, out, jobs, count, samples);
  });
}

void marchScalar(const MarchParams& p, MarchRays& rays, const MarchJob* jobs, int count,
                 std::uint64_t* samples) {
  dispatchVoxelType(p.vol.type, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    marchTyped<T>(p, rays, jobs, count, samples);
  });
}

}  // namespace voxplore
