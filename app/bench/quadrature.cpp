#include "bench/quadrature.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <iomanip>
#include <ostream>

#include "core/camera.h"
#include "core/error.h"
#include "render/reference_renderer.h"

namespace voxplore::cli {

const std::vector<Quadrature>& allQuadratures() {
  static const std::vector<Quadrature> all = {Quadrature::SegmentStart, Quadrature::Trapezoid,
                                              Quadrature::Midpoint, Quadrature::FaceTrapezoid,
                                              Quadrature::FaceSplit};
  return all;
}

const char* quadratureName(Quadrature q) {
  switch (q) {
    case Quadrature::SegmentStart:
      return "sample at each segment's start (the model's)";
    case Quadrature::Trapezoid:
      return "trapezoid (both ends, weighted by extinction)";
    case Quadrature::Midpoint:
      return "midpoint";
    case Quadrature::FaceTrapezoid:
      return "trapezoid, ends weighted by the cell-face crossing";
    case Quadrature::FaceSplit:
      return "split at every cell face, midpoint per piece";
  }
  return "?";
}

namespace {

struct Setup {
  const Volume& volume;
  const TransferFunction& tf;
  TrilinearField field;
  Shader shader;
  double u;
  bool lit;
  double sigma(double v) const { return extinction(tf.opacityAt(v), u); }
  /// Lit colour and extinction at world point x.
  void sample(glm::dvec3 x, glm::dvec3 w, double* s, glm::dvec3* c) const {
    glm::dvec3 g(0.0);
    const double v = field.sample(x, lit ? &g : nullptr);
    *s = sigma(v);
    *c = shader.shade(tf.colorAt(v), g, w);
  }
  /// Fractions in (0, 1) of the segment a..b (world) where it crosses cell faces (integer
  /// index planes), sorted; at most kMaxCuts (segments up to 8 voxels long).
  static constexpr int kMaxCuts = 30;
  int faceCuts(glm::dvec3 a, glm::dvec3 b, double* cuts) const {
    const glm::dvec3 pa = (a - volume.origin()) / volume.spacing(),
                     pb = (b - volume.origin()) / volume.spacing();
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const double lo = std::min(pa[k], pb[k]), hi = std::max(pa[k], pb[k]);
      for (double m = std::floor(lo) + 1; m <= hi && n < kMaxCuts; ++m) {
        const double s = (m - pa[k]) / (pb[k] - pa[k]);
        if (s > 0 && s < 1) cuts[n++] = s;
      }
    }
    std::sort(cuts, cuts + n);
    return n;
  }
};

glm::dvec4 integrate(const Setup& S, const Ray& ray, double dt, Quadrature q) {
  double t0, t1;
  if (!intersectBox(ray, S.volume.boxMin(), S.volume.boxMax(), &t0, &t1)) return glm::dvec4(0.0);
  t0 = std::max(t0, 0.0);
  if (!(t1 > t0)) return glm::dvec4(0.0);
  const glm::dvec3 w = ray.direction;
  auto at = [&](double t) { return ray.origin + t * w; };
  glm::dvec3 C(0.0);
  double A = 0.0;
  auto composite = [&](double alpha, glm::dvec3 c) {
    C += (1.0 - A) * alpha * c;
    A += (1.0 - A) * alpha;
  };
  double sa = 0.0;
  glm::dvec3 ca(0.0);
  S.sample(at(t0), w, &sa, &ca);
  for (std::uint64_t k = 0;; ++k) {
    const double ta = t0 + double(k) * dt;
    if (!(ta < t1)) break;
    const double tb = std::min(t0 + double(k + 1) * dt, t1), d = tb - ta;
    double s;
    glm::dvec3 c;
    switch (q) {
      case Quadrature::SegmentStart:
        S.sample(at(ta), w, &s, &c);
        composite(-std::expm1(-s * d), c);
        break;
      case Quadrature::Midpoint:
        S.sample(at(0.5 * (ta + tb)), w, &s, &c);
        composite(-std::expm1(-s * d), c);
        break;
      case Quadrature::Trapezoid:
      case Quadrature::FaceTrapezoid: {
        double sb;
        glm::dvec3 cb;
        S.sample(at(tb), w, &sb, &cb);
        double wa = 0.5;
        if (q == Quadrature::FaceTrapezoid) {
          // The end nearer a face crossing shades the part of the segment on its side.
          double cuts[Setup::kMaxCuts];
          const int n = S.faceCuts(at(ta), at(tb), cuts);
          if (n > 0) wa = 0.5 * (cuts[0] + cuts[n - 1]);
        }
        const double weight = wa * sa + (1.0 - wa) * sb;
        c = weight > 0 ? (wa * sa * ca + (1.0 - wa) * sb * cb) / weight : ca;
        composite(-std::expm1(-0.5 * (sa + sb) * d), c);
        sa = sb;
        ca = cb;
        break;
      }
      case Quadrature::FaceSplit: {
        double cuts[Setup::kMaxCuts + 2] = {0.0};
        const int n = S.faceCuts(at(ta), at(tb), cuts + 1) + 1;
        cuts[n] = 1.0;
        for (int i = 0; i < n; ++i) {
          const double f0 = cuts[i], f1 = cuts[i + 1];
          if (!(f1 > f0)) continue;
          S.sample(at(ta + 0.5 * (f0 + f1) * d), w, &s, &c);
          composite(-std::expm1(-s * (f1 - f0) * d), c);
        }
        break;
      }
    }
  }
  return glm::dvec4(C, A);
}

}  // namespace

Image renderQuadrature(const Volume& volume, const FrameParams& frame, double step, Quadrature q) {
  const double u = referenceLength(frame, volume);
  if (!(step > 0) || step * u > 8.0 * volume.minSpacing())
    fail("the quadrature study takes steps above 0 and up to 8 voxels, not ", step);
  // Its own lattice too is bounded as every frame's (docs/rendering-model.md, section 8).
  FrameParams at = frame;
  at.sampling.step = step;
  at.sampling.rda = 0;
  const SampleSpacing spacing = sampleSpacing(at, volume);
  if (spacing.raised)
    fail("the quadrature study takes steps of at least ", spacing.step, " on this volume (at most ",
         std::int64_t(kMaxSamplesPerRay), " samples a ray), not ", step);
  const Setup setup{volume,
                    frame.tf,
                    TrilinearField(volume),
                    Shader(volume, frame),
                    u,
                    frame.lighting.mode != LightingMode::Off};
  const CameraFrame camera = cameraFrame(frame.camera);
  Image image(frame.width, frame.height);
  tbb::parallel_for(
      tbb::blocked_range<int>(0, frame.height), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y < r.end(); ++y)
          for (int x = 0; x < frame.width; ++x) {
            const Ray ray = pixelRay(frame.camera, camera, x, y, frame.width, frame.height);
            image.at(x, y) = glm::vec4(integrate(setup, ray, step * u, q));
          }
      });
  return image;
}

std::vector<QuadratureRow> quadratureStudy(const Volume& volume, const FrameParams& frame,
                                           const std::vector<double>& steps, double referenceStep,
                                           std::ostream& err) {
  err << "bench: quadrature reference (midpoint, step " << referenceStep << ")\n";
  const Image reference = renderQuadrature(volume, frame, referenceStep, Quadrature::Midpoint);
  std::vector<QuadratureRow> rows;
  for (Quadrature q : allQuadratures())
    for (double step : steps) {
      err << "bench: " << quadratureName(q) << ", step " << step << "\n";
      const Image img = renderQuadrature(volume, frame, step, q);
      const ImageError e = compareImages(img, reference);
      QuadratureRow row{q, step, e.rmse, e.maxAbs, 0};
      for (std::size_t i = 0; i < img.pixels.size(); ++i) {
        const glm::vec4 d = glm::abs(img.pixels[i] - reference.pixels[i]);
        if (std::max({d.x, d.y, d.z, d.w}) > 1.0f / 255.0f) ++row.pixelsOver;
      }
      rows.push_back(row);
    }
  return rows;
}

void writeQuadratureMarkdown(const std::vector<QuadratureRow>& rows, std::ostream& out) {
  out << "| quadrature | step | RMSE | max abs x255 | pixels > 1/255 |\n| --- | --- | --- | --- | "
         "--- |\n";
  for (const auto& r : rows)
    out << "| " << quadratureName(r.quadrature) << " | " << std::setprecision(6) << r.step << " | "
        << std::setprecision(3) << r.rmse << " | " << std::fixed << std::setprecision(2)
        << r.maxAbs * 255 << std::defaultfloat << " | " << r.pixelsOver << " |\n";
}

}  // namespace voxplore::cli
