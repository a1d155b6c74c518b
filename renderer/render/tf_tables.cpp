#include "render/tf_tables.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace voxplore {

namespace {
/// The exact minimum of the piecewise-linear opacity over [a, b].
double minOpacityOver(const TransferFunction& tf, double a, double b) {
  double m = std::min(tf.opacityAt(a), tf.opacityAt(b));
  for (const auto& p : tf.opacity)
    if (p.value >= a && p.value <= b) m = std::min(m, p.opacity);
  return m;
}

/// The exact maximum of the piecewise-linear opacity over [a, b].
double maxOpacityOver(const TransferFunction& tf, double a, double b) {
  double m = std::max(tf.opacityAt(a), tf.opacityAt(b));
  for (const auto& p : tf.opacity)
    if (p.value >= a && p.value <= b) m = std::max(m, p.opacity);
  return m;
}
}  // namespace

std::vector<float> stepOpacityTable(const TfTables& t, double dt) {
  std::vector<float> alpha(std::size_t(t.entries));
  for (int i = 0; i < t.entries; ++i) alpha[std::size_t(i)] = float(-std::expm1(-double(t.rgbs[std::size_t(i) * 4 + 3]) * dt));
  return alpha;
}

TfTables buildTfTables(const TransferFunction& tf, double u, double vmin, double vmax, int entries) {
  const auto start = std::chrono::steady_clock::now();
  TfTables t;
  t.entries = std::max(entries, 2);
  const double span = vmax > vmin ? vmax - vmin : 1.0;
  t.lo = static_cast<float>(vmin);
  t.scale = static_cast<float>((t.entries - 1) / span);
  const double step = span / (t.entries - 1);
  t.rgbs.resize(std::size_t(t.entries) * 4);
  t.prefix.resize(std::size_t(t.entries) * 4);
  t.packedRgb.resize(std::size_t(t.entries));
  double S = 0, Er = 0, Eg = 0, Eb = 0;
  for (int i = 0; i < t.entries; ++i) {
    const double v = vmin + i * step;
    const glm::dvec3 c = tf.colorAt(v);
    const double sigma = extinction(tf.opacityAt(v), u);
    float* e = &t.rgbs[std::size_t(i) * 4];
    e[0] = float(c.r);
    e[1] = float(c.g);
    e[2] = float(c.b);
    e[3] = float(sigma);
    auto q10 = [](double x) { return std::uint32_t(std::lround(std::clamp(x, 0.0, 1.0) * 1023.0)); };
    t.packedRgb[std::size_t(i)] = q10(c.r) | q10(c.g) << 10 | q10(c.b) << 20;
    if (i > 0) {
      // Exact integrals over [v - step, v]: sigma in closed form, emission by quadrature.
      const double a = v - step;
      const double D = meanExtinction(tf, a, v, u) * step;
      const glm::dvec3 E = meanEmission(tf, a, v, u) * step;
      S += D;
      Er += E.r;
      Eg += E.g;
      Eb += E.b;
    }
    float* p = &t.prefix[std::size_t(i) * 4];
    p[0] = float(Er);
    p[1] = float(Eg);
    p[2] = float(Eb);
    p[3] = float(S);
  }
  // Classification bins, rounded outward.
  t.binLo = static_cast<float>(vmin);
  t.binScale = static_cast<float>(TfTables::kBins / span);
  std::vector<double> binMax(TfTables::kBins), binMin(TfTables::kBins);
  const double binWidth = span / TfTables::kBins;
  for (int b = 0; b < TfTables::kBins; ++b) {
    // Widen by a little so float rounding of node ranges can never leave a bin's edge.
    const double a = vmin + b * binWidth - 1e-6 * span, e = vmin + (b + 1) * binWidth + 1e-6 * span;
    binMax[std::size_t(b)] = maxOpacityOver(tf, b == 0 ? -1e300 : a, b == TfTables::kBins - 1 ? 1e300 : e);
    binMin[std::size_t(b)] = minOpacityOver(tf, b == 0 ? -1e300 : a, b == TfTables::kBins - 1 ? 1e300 : e);
  }
  t.maxOpacity.assign(std::size_t(TfTables::kBins) * TfTables::kBins, 0.0f);
  t.minOpacity.assign(std::size_t(TfTables::kBins) * TfTables::kBins, 0.0f);
  for (int a = 0; a < TfTables::kBins; ++a) {
    double hi = 0, lo = 1;
    for (int b = a; b < TfTables::kBins; ++b) {
      hi = std::max(hi, binMax[std::size_t(b)]);
      lo = std::min(lo, binMin[std::size_t(b)]);
      t.maxOpacity[std::size_t(a) * TfTables::kBins + b] = float(hi);
      t.minOpacity[std::size_t(a) * TfTables::kBins + b] = float(lo);
    }
  }
  t.buildMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return t;
}

}  // namespace voxplore
