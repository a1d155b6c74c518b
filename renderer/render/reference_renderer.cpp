#include "render/reference_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "core/error.h"
#include "core/timing.h"
#include "render/arena.h"

namespace voxplore {

TrilinearField::TrilinearField(const Volume& volume)
    : v_(volume), origin_(volume.origin()), invSpacing_(1.0 / volume.spacing()) {}

double TrilinearField::sample(glm::dvec3 p, glm::dvec3* gradient) const {
  const Dims& d = v_.dims();
  std::int64_t i0[3], i1[3];
  double w[3];
  for (int a = 0; a < 3; ++a) {
    const double n1 = double(d[a] - 1);
    const double q = std::clamp((p[a] - origin_[a]) * invSpacing_[a], 0.0, n1);
    if (d[a] == 1) {
      i0[a] = i1[a] = 0;
      w[a] = 0.0;
      continue;
    }
    std::int64_t c = static_cast<std::int64_t>(std::floor(q));
    c = std::min<std::int64_t>(c, d[a] - 2);
    i0[a] = c;
    i1[a] = c + 1;
    w[a] = q - double(c);
  }
  const double c000 = v_.at(i0[0], i0[1], i0[2]), c100 = v_.at(i1[0], i0[1], i0[2]);
  const double c010 = v_.at(i0[0], i1[1], i0[2]), c110 = v_.at(i1[0], i1[1], i0[2]);
  const double c001 = v_.at(i0[0], i0[1], i1[2]), c101 = v_.at(i1[0], i0[1], i1[2]);
  const double c011 = v_.at(i0[0], i1[1], i1[2]), c111 = v_.at(i1[0], i1[1], i1[2]);
  const double x = w[0], y = w[1], z = w[2];
  const double c00 = c000 + x * (c100 - c000), c10 = c010 + x * (c110 - c010);
  const double c01 = c001 + x * (c101 - c001), c11 = c011 + x * (c111 - c011);
  const double c0 = c00 + y * (c10 - c00), c1 = c01 + y * (c11 - c01);
  if (gradient) {
    // Analytic derivatives of the trilinear interpolant; 0 on an axis of size 1.
    const double dx = (1 - y) * (1 - z) * (c100 - c000) + y * (1 - z) * (c110 - c010) +
                      (1 - y) * z * (c101 - c001) + y * z * (c111 - c011);
    const double dy = (1 - z) * (c10 - c00) + z * (c11 - c01);
    const double dz = c1 - c0;
    *gradient =
        glm::dvec3(d[0] > 1 ? dx : 0.0, d[1] > 1 ? dy : 0.0, d[2] > 1 ? dz : 0.0) * invSpacing_;
  }
  return c0 + z * (c1 - c0);
}

Shader::Shader(const Volume& volume, const FrameParams& f)
    : lighting_(f.lighting),
      lit_(f.lighting.mode != LightingMode::Off),
      specular_(f.lighting.mode == LightingMode::Phong),
      fixedL_(f.lighting.headlight ? glm::dvec3(0)
                                   : fixedLightDirection(f.lighting, cameraFrame(f.camera))),
      gradientFloor_(gradientFloor(volume)) {}

glm::dvec3 Shader::shade(glm::dvec3 c, glm::dvec3 g, glm::dvec3 w) const {
  if (!lit_) return c;
  const double len = glm::length(g);
  if (!(len > gradientFloor_)) return glm::clamp(c * (lighting_.ka + lighting_.kd), 0.0, 1.0);
  return shadeNormal(c, g / len, w);
}

glm::dvec3 Shader::shadeNormal(glm::dvec3 c, glm::dvec3 n, glm::dvec3 w) const {
  if (!lit_) return c;
  const Lighting& L = lighting_;
  const glm::dvec3 l = L.headlight ? -w : fixedL_;
  glm::dvec3 out = c * (L.ka + L.kd * std::abs(glm::dot(n, l)));
  if (specular_) {
    const glm::dvec3 h = glm::normalize(l - w);
    out += glm::dvec3(L.ks * std::pow(std::abs(glm::dot(n, h)), L.shininess));
  }
  return glm::clamp(out, 0.0, 1.0);
}

std::optional<glm::dvec4> capPixel(const TransferFunction& tf, const Shader& shader, double v,
                                   glm::dvec3 normal, glm::dvec3 w) {
  if (!(tf.opacityAt(v) > 0.0)) return std::nullopt;
  return glm::dvec4(shader.shadeNormal(tf.colorAt(v), normal, w), 1.0);
}

namespace {

/// What every ray of a frame shares, computed once per frame.
struct FrameSetup {
  TrilinearField field;
  Shader shader;
  double u;
  /// dt and differential sampling's bounds (docs/rendering-model.md, section 8).
  SampleSpacing spacing;
};

FrameSetup frameSetup(const Volume& volume, const FrameParams& f) {
  return FrameSetup{TrilinearField(volume), Shader(volume, f), referenceLength(f, volume),
                    sampleSpacing(f, volume)};
}

/// The ray's lattice (docs/rendering-model.md, sections 4 and 8) from t0 while t < t1 and
/// t <= tb: visit(t, tNext) for each sample in order, until it returns false.
template <class Visit>
void walkLattice(const Sampling& S, const SampleSpacing& sp, double t0, double t1, double tb,
                 double jitter, Visit&& visit) {
  double t = t0 + jitter * (S.rda > 0 ? std::clamp(S.rda * t0, sp.dtMin, sp.dtMax) : sp.dt);
  for (std::uint64_t k = 0; t < t1 && t <= tb; ++k) {
    const double tNext = S.rda > 0 ? t + std::clamp(S.rda * t, sp.dtMin, sp.dtMax)
                                   : t0 + (double(k + 1) + jitter) * sp.dt;
    if (!visit(t, tNext)) return;
    t = tNext;
  }
}

/// A projection mode's ray (docs/rendering-model.md, section 10): the maximum, minimum or mean
/// of the values of its counted samples, [ta, tb] of its lattice from t0, mapped through the
/// transfer function.
RaySample project(const FrameParams& f, const FrameSetup& setup, const Ray& ray, double t0,
                  double t1, double ta, double tb, double jitter) {
  RaySample out;
  out.entered = true;
  double best = f.mode == RenderMode::Mip ? -std::numeric_limits<double>::infinity()
                                          : std::numeric_limits<double>::infinity();
  double sum = 0.0, at = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t n = 0;
  walkLattice(f.sampling, setup.spacing, t0, t1, tb, jitter, [&](double t, double) {
    if (t < ta) return true;
    const double v = setup.field.sample(ray.origin + t * ray.direction);
    if (f.mode == RenderMode::Mip ? v > best : v < best) at = t;
    best = f.mode == RenderMode::Mip ? std::max(best, v) : std::min(best, v);
    sum += v;
    ++n;
    return true;
  });
  out.samples = n;
  if (n == 0) return out;
  out.projected = f.mode == RenderMode::Average ? sum / double(n) : best;
  out.rgba = projectedPixel(f.tf, out.projected);
  if (f.mode != RenderMode::Average) out.shown = at;
  return out;
}

/// The isosurface mode's ray (docs/rendering-model.md, section 11): the first segment of
/// counted samples whose ends lie on different sides of V, bisected to 1e-4 of the smallest
/// spacing, lit there with the colour c(V).
RaySample isosurface(const Volume& volume, const FrameParams& f, const FrameSetup& setup,
                     const Ray& ray, double t0, double t1, double ta, double tb, double jitter) {
  RaySample out;
  out.entered = true;
  const double V = f.iso.value;
  auto inside = [&](double t) { return setup.field.sample(ray.origin + t * ray.direction) >= V; };
  bool havePrev = false, prevInside = false;
  double prev = 0.0;
  walkLattice(f.sampling, setup.spacing, t0, t1, tb, jitter, [&](double t, double) {
    if (t < ta) return true;
    ++out.samples;
    const bool in = inside(t);
    if (havePrev && in != prevInside) {
      double lo = prev, hi = t;
      const double tolerance = 1e-4 * volume.minSpacing();
      while (hi - lo > tolerance) {
        const double mid = 0.5 * (lo + hi);
        (inside(mid) == prevInside ? lo : hi) = mid;
      }
      const double hit = 0.5 * (lo + hi);
      glm::dvec3 g(0.0);
      setup.field.sample(ray.origin + hit * ray.direction, &g);
      const glm::dvec3 c = setup.shader.shade(f.tf.colorAt(V), g, ray.direction);
      out.rgba = glm::dvec4(f.iso.opacity * c, f.iso.opacity);
      out.shown = hit;
      return false;
    }
    havePrev = true;
    prevInside = in;
    prev = t;
    return true;
  });
  return out;
}

/// The volume rendering integral (docs/rendering-model.md, sections 3 and 4) over the counted
/// samples [ta, tb] of the ray's lattice from t0.
RaySample composite(const FrameParams& f, const FrameSetup& setup, const Ray& ray, double t0,
                    double t1, double ta, double tb, double jitter,
                    std::vector<glm::dvec4>* trace) {
  RaySample out;
  out.entered = true;
  const double u = setup.u;
  const TrilinearField& field = setup.field;
  const Sampling& S = f.sampling;
  const double eps = S.earlyTermination;

  glm::dvec3 C(0.0);
  double A = 0.0;
  walkLattice(S, setup.spacing, t0, t1, tb, jitter, [&](double t, double tNext) {
    if (t < ta) {
      if (trace) trace->emplace_back(C, A);
      return true;
    }
    const double d = std::min(tNext, t1) - t;  // the last segment ends at t1
    glm::dvec3 g(0.0);
    const glm::dvec3 x = ray.origin + t * ray.direction;
    const double va = field.sample(x, setup.shader.lit() ? &g : nullptr);
    double alpha;
    glm::dvec3 c;
    if (S.preIntegration) {
      const double vb = field.sample(ray.origin + (t + d) * ray.direction);
      const double D = meanExtinction(f.tf, va, vb, u);
      alpha = -std::expm1(-D * d);
      c = D > 0 ? glm::clamp(meanEmission(f.tf, va, vb, u) / D, 0.0, 1.0) : f.tf.colorAt(va);
    } else {
      const double a = std::min(f.tf.opacityAt(va), kMaxOpacity);
      // 1 - (1-a)^(d/u) (docs/rendering-model.md, section 2).
      alpha = -std::expm1((d / u) * std::log1p(-a));
      c = f.tf.colorAt(va);
    }
    ++out.samples;
    if (alpha > 0.0) {
      c = setup.shader.shade(c, g, ray.direction);
      C += (1.0 - A) * alpha * c;
      const bool half = A < 0.5;
      A += (1.0 - A) * alpha;
      if (half && A >= 0.5) out.shown = t;
    }
    if (trace) trace->emplace_back(C, A);
    return !(alpha > 0.0 && eps > 0.0 && A >= 1.0 - eps);
  });
  out.rgba = glm::dvec4(C, A);
  return out;
}

RaySample integrate(const Volume& volume, const FrameParams& f, const FrameSetup& setup,
                    const Ray& ray, double jitter, std::vector<glm::dvec4>* trace = nullptr) {
  RaySample out;
  double t0, t1;
  if (!intersectBox(ray, volume.boxMin(), volume.boxMax(), &t0, &t1)) return out;
  // A camera inside the box starts at the eye (docs/rendering-model.md, section 6).
  t0 = std::max(t0, 0.0);
  if (!(t1 > t0)) return out;
  out.entered = true;
  // Only samples inside the clipped region count, on the lattice anchored at t0
  // (docs/rendering-model.md, section 9).
  double ta = t0, tb = t1;
  glm::dvec3 cut(0.0);
  if (f.clip.active() && !clipInterval(f.clip, ray, t0, t1, &ta, &tb, &cut)) return out;
  if (f.clip.capped && f.mode == RenderMode::Dvr && cut != glm::dvec3(0.0)) {
    const double v = setup.field.sample(ray.origin + ta * ray.direction);
    if (const auto cap = capPixel(f.tf, setup.shader, v, cut, ray.direction)) {
      out.rgba = *cap;
      out.shown = ta;
      return out;
    }
  }
  // An opaque slice ends the counted interval where the ray first meets it, as a clip plane
  // would cut it there (docs/rendering-model.md, section 12).
  double ts = 0.0;
  int slice = -1;
  if (f.slices.active() && firstSliceHit(f.slices, volume, ray, ta, tb, &ts, &slice)) tb = ts;
  if (projects(f.mode))
    out = project(f, setup, ray, t0, t1, ta, tb, jitter);
  else if (f.mode == RenderMode::Iso)
    out = isosurface(volume, f, setup, ray, t0, t1, ta, tb, jitter);
  else
    out = composite(f, setup, ray, t0, t1, ta, tb, jitter, trace);
  if (slice >= 0) {
    // The slice's colour under what the ray holds: C + (1 - A) c_slice, A = 1.
    const double v = setup.field.sample(ray.origin + ts * ray.direction);
    const glm::dvec3 c = sliceColorOf(f.slices.planes[std::size_t(slice)], f.tf, v);
    const double A = out.rgba.a;
    if (f.mode == RenderMode::Dvr && A < 0.5) out.shown = ts;
    out.rgba = glm::dvec4(glm::dvec3(out.rgba) + (1.0 - A) * c, 1.0);
  }
  return out;
}

}  // namespace

RaySample integrateRayReference(const Volume& volume, const FrameParams& f, const Ray& ray,
                                double jitter, std::vector<glm::dvec4>* trace) {
  return integrate(volume, f, frameSetup(volume, f), ray, jitter, trace);
}

Probe probePixel(const Volume& volume, const FrameParams& f, int px, int py) {
  const FrameSetup setup = frameSetup(volume, f);
  const Ray ray = pixelRay(f.camera, cameraFrame(f.camera), px, py, f.width, f.height);
  const double j = f.sampling.jitter ? pixelJitter(px, py, f.sampling.jitterSeed) : 0.0;
  const RaySample s = integrate(volume, f, setup, ray, j);
  Probe p;
  if (!std::isfinite(s.shown)) {
    // The average shows the ray's mean, at no one point.
    p.value = s.projected;
    p.hasValue = std::isfinite(s.projected);
    return p;
  }
  p.hit = p.hasValue = true;
  p.world = ray.origin + s.shown * ray.direction;
  p.index = (p.world - volume.origin()) / volume.spacing();
  p.value = setup.field.sample(p.world);
  return p;
}

Image renderReference(const Volume& volume, const FrameParams& f, RenderStats* stats,
                      const Progress& progress) {
  f.validate("frame");
  const auto start = Clock::now();
  Image image(f.width, f.height);
  const CameraFrame frame = cameraFrame(f.camera);
  const FrameSetup setup = frameSetup(volume, f);
  std::atomic<std::uint64_t> rays{0}, samples{0};
  std::atomic<int> rowsDone{0};
  std::atomic<bool> cancelled{false};
  arenaFor(f.threads).execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, f.height), [&](const tbb::blocked_range<int>& r) {
      std::uint64_t localRays = 0, localSamples = 0;
      for (int py = r.begin(); py < r.end(); ++py) {
        if (cancelled.load(std::memory_order_relaxed)) return;
        for (int px = 0; px < f.width; ++px) {
          const Ray ray = pixelRay(f.camera, frame, px, py, f.width, f.height);
          const double j = f.sampling.jitter ? pixelJitter(px, py, f.sampling.jitterSeed) : 0.0;
          const RaySample s = integrate(volume, f, setup, ray, j);
          image.at(px, py) = glm::vec4(s.rgba);
          localRays += s.entered;
          localSamples += s.samples;
        }
        const int done = ++rowsDone;
        if (progress && (done % 8 == 0 || done == f.height) && !progress(double(done) / f.height))
          cancelled = true;
      }
      rays += localRays;
      samples += localSamples;
    });
  });
  if (cancelled) fail("rendering cancelled");
  if (stats) {
    stats->rays = rays;
    stats->samples = samples;
    stats->ms = msSince(start);
  }
  return image;
}

}  // namespace voxplore
