#include "render/tf_tables.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "core/timing.h"

namespace voxplore {

namespace {
/// The exact minimum of the piecewise-linear opacity over [a, b].
double minOpacityOver(const TransferFunction& tf, double a, double b) {
  double m = std::min(tf.opacityAt(a), tf.opacityAt(b));
  for (const auto& p : tf.opacity)
    if (p.value >= a && p.value <= b) m = std::min(m, p.opacity);
  return m;
}

/// The exact range of colour channel c over [a, b] (extremes sit at the ends or at points).
void colourRangeOver(const TransferFunction& tf, int c, double a, double b, double* lo,
                     double* hi) {
  *lo = std::min(tf.colorAt(a)[c], tf.colorAt(b)[c]);
  *hi = std::max(tf.colorAt(a)[c], tf.colorAt(b)[c]);
  for (const auto& p : tf.color)
    if (p.value >= a && p.value <= b) {
      *lo = std::min(*lo, p.color[c]);
      *hi = std::max(*hi, p.color[c]);
    }
}

/// Optical depth per reference length, -ln(1 - a), with a clamped as sigma clamps it.
double depthOf(double opacity) {
  return -std::log1p(-std::min(opacity, kMaxOpacity));
}

/// Whether the transfer function stays within TfTables::kEntryTolerance of its values at x over
/// [a, b], in optical depth per reference length and in each colour channel; `io` and `ic` are
/// the first opacity and colour points at or above a (advanced here: a never decreases from one
/// call to the next). A piecewise-linear function takes its extremes over an interval at its
/// ends or at points inside it (both sides of a step are points), and the depth is monotonic in
/// the opacity.
bool entryHolds(const TransferFunction& tf, double x, double a, double b, std::size_t& io,
                std::size_t& ic) {
  constexpr double tol = TfTables::kEntryTolerance;
  const double d = depthOf(tf.opacityAt(x));
  while (io < tf.opacity.size() && tf.opacity[io].value < a) ++io;
  while (ic < tf.color.size() && tf.color[ic].value < a) ++ic;
  auto depthHolds = [&](double opacity) { return std::abs(depthOf(opacity) - d) <= tol; };
  if (!depthHolds(tf.opacityAt(a)) || !depthHolds(tf.opacityAt(b))) return false;
  for (std::size_t i = io; i < tf.opacity.size() && tf.opacity[i].value <= b; ++i)
    if (!depthHolds(tf.opacity[i].opacity)) return false;
  const glm::dvec3 c = tf.colorAt(x);
  auto colourHolds = [&](const glm::dvec3& e) {
    return std::abs(e.r - c.r) <= tol && std::abs(e.g - c.g) <= tol && std::abs(e.b - c.b) <= tol;
  };
  if (!colourHolds(tf.colorAt(a)) || !colourHolds(tf.colorAt(b))) return false;
  for (std::size_t i = ic; i < tf.color.size() && tf.color[i].value <= b; ++i)
    if (!colourHolds(tf.color[i].color)) return false;
  return true;
}

/// The exact maximum of the piecewise-linear opacity over [a, b].
double maxOpacityOver(const TransferFunction& tf, double a, double b) {
  double m = std::max(tf.opacityAt(a), tf.opacityAt(b));
  for (const auto& p : tf.opacity)
    if (p.value >= a && p.value <= b) m = std::max(m, p.opacity);
  return m;
}
}  // namespace

std::vector<MarchStep> stepTable(const TfTables& t, double dt) {
  std::vector<MarchStep> step(std::size_t(t.entries));
  for (std::size_t i = 0; i < step.size(); ++i)
    step[i] = {float(-std::expm1(-double(t.rgbs[i * 4 + 3]) * dt)), t.packedRgb[i]};
  return step;
}

TfTables buildTfTables(const TransferFunction& tf, double u, double vmin, double vmax,
                       int entries) {
  TfTables t;
  rebuildTfTables(t, tf, u, vmin, vmax, entries);
  return t;
}

void rebuildTfTables(TfTables& t, const TransferFunction& tf, double u, double vmin, double vmax,
                     int entries) {
  const auto start = Clock::now();
  const double span = vmax > vmin ? vmax - vmin : 1.0;
  if (entries <= 0) {
    std::vector<double> points;
    for (const auto& p : tf.opacity) points.push_back(p.value);
    for (const auto& p : tf.color) points.push_back(p.value);
    std::sort(points.begin(), points.end());
    double gap = span;
    for (std::size_t i = 1; i < points.size(); ++i)
      if (points[i] > points[i - 1] && points[i] >= vmin && points[i - 1] <= vmax)
        gap = std::min(gap, points[i] - points[i - 1]);
    entries = static_cast<int>(std::clamp(8.0 * span / gap, 4096.0, 16384.0));
  }
  t.entries = std::max(entries, 2);
  t.lo = static_cast<float>(vmin);
  t.scale = static_cast<float>((t.entries - 1) / span);
  const double step = span / (t.entries - 1);
  t.valueLo = vmin;
  t.valueStep = step;
  t.rgbs.resize(std::size_t(t.entries) * 4);
  t.prefix.resize(std::size_t(t.entries) * 4);
  t.packedRgb.resize(std::size_t(t.entries));
  // What an entry stands for: the values whose nearest entry it is, widened by a hundredth of
  // an entry for the rounding of the kernels' entry arithmetic; the end entries also stand for
  // everything beyond them.
  const double halfCell = 0.51 * step;
  std::size_t io = 0, ic = 0;
  t.exactEntries = 0;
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
    auto q10 = [](double x) {
      return std::uint32_t(std::lround(std::clamp(x, 0.0, 1.0) * 1023.0));
    };
    t.packedRgb[std::size_t(i)] = q10(c.r) | q10(c.g) << 10 | q10(c.b) << 20;
    const double cellLo = i == 0 ? -1e300 : v - halfCell;
    const double cellHi = i == t.entries - 1 ? 1e300 : v + halfCell;
    if (!entryHolds(tf, v, cellLo, cellHi, io, ic)) {
      t.packedRgb[std::size_t(i)] |= kExactEntry;
      ++t.exactEntries;
    }
    if (i > 0) {
      // Over [v - step, v]: sigma's integral in closed form; emission by the trapezoid rule on
      // this fine grid (its error is second order in a step of at most 1/4096 of the range),
      // or where either end's entry is marked (the TF is not smooth there), as the reference
      // renderer integrates it, and the interval marked by its S's sign.
      S += meanExtinction(tf, v - step, v, u) * step;
      const float* prev = &t.rgbs[std::size_t(i - 1) * 4];
      const bool marked =
          (t.packedRgb[std::size_t(i - 1)] | t.packedRgb[std::size_t(i)]) & kExactEntry;
      if (marked) {
        const glm::dvec3 E = meanEmission(tf, v - step, v, u) * step;
        Er += E.r;
        Eg += E.g;
        Eb += E.b;
        float& before = t.prefix[std::size_t(i - 1) * 4 + 3];
        before = -std::abs(before);  // (-0 for S = 0: the sign bit is what marks)
      } else {
        Er += 0.5 * step * (double(prev[0]) * prev[3] + c.r * sigma);
        Eg += 0.5 * step * (double(prev[1]) * prev[3] + c.g * sigma);
        Eb += 0.5 * step * (double(prev[2]) * prev[3] + c.b * sigma);
      }
    }
    float* p = &t.prefix[std::size_t(i) * 4];
    p[0] = float(Er);
    p[1] = float(Eg);
    p[2] = float(Eb);
    p[3] = float(S);
  }
  t.tf = tf;
  t.u = u;
  // Classification bins, rounded outward.
  t.binLo = static_cast<float>(vmin);
  t.binScale = static_cast<float>(TfTables::kBins / span);
  std::vector<double> binMax(TfTables::kBins), binMin(TfTables::kBins);
  std::vector<std::array<double, 6>> binColour(TfTables::kBins);
  const double binWidth = span / TfTables::kBins;
  for (int b = 0; b < TfTables::kBins; ++b) {
    // Widen by a little so float rounding of node ranges can never leave a bin's edge.
    const double a = vmin + b * binWidth - 1e-6 * span, e = vmin + (b + 1) * binWidth + 1e-6 * span;
    binMax[std::size_t(b)] =
        maxOpacityOver(tf, b == 0 ? -1e300 : a, b == TfTables::kBins - 1 ? 1e300 : e);
    binMin[std::size_t(b)] =
        minOpacityOver(tf, b == 0 ? -1e300 : a, b == TfTables::kBins - 1 ? 1e300 : e);
    for (int c = 0; c < 3; ++c)
      colourRangeOver(tf, c, b == 0 ? -1e300 : a, b == TfTables::kBins - 1 ? 1e300 : e,
                      &binColour[std::size_t(b)][std::size_t(2 * c)],
                      &binColour[std::size_t(b)][std::size_t(2 * c + 1)]);
  }
  // In single precision, as the kernels see it: the extinction per world unit (the opacity per
  // u alone rounds to 0 for a tiny u while its extinction does not). A bin whose largest
  // extinction rounds to 0 contributes nothing.
  auto sigmaPositive = [&](double opacity) { return float(extinction(opacity, u)) > 0.0f; };
  t.positiveBefore[0] = t.fullBefore[0] = 0;
  for (std::size_t b = 0; b < std::size_t(TfTables::kBins); ++b) {
    t.positiveBefore[b + 1] = t.positiveBefore[b] + (sigmaPositive(binMax[b]) ? 1 : 0);
    t.fullBefore[b + 1] = t.fullBefore[b] + (sigmaPositive(binMin[b]) ? 1 : 0);
  }
  // Constant sub-volume ranges over coarser bins (each the union of kBins / kRangeBins bins).
  constexpr int R = TfTables::kRangeBins, per = TfTables::kBins / TfTables::kRangeBins;
  t.ranges.assign(std::size_t(R) * R * 8, 0.0f);
  for (int a = 0; a < R; ++a) {
    double hi = 0, lo = 1;
    std::array<double, 6> col{1, 0, 1, 0, 1, 0};
    for (int b = a; b < R; ++b) {
      for (int k = b * per; k < (b + 1) * per; ++k) {
        hi = std::max(hi, binMax[std::size_t(k)]);
        lo = std::min(lo, binMin[std::size_t(k)]);
        for (int c = 0; c < 3; ++c) {
          col[std::size_t(2 * c)] =
              std::min(col[std::size_t(2 * c)], binColour[std::size_t(k)][std::size_t(2 * c)]);
          col[std::size_t(2 * c + 1)] = std::max(col[std::size_t(2 * c + 1)],
                                                 binColour[std::size_t(k)][std::size_t(2 * c + 1)]);
        }
      }
      float* r = &t.ranges[(std::size_t(a) * R + b) * 8];
      // sigma is monotonic in the opacity: its range follows from the opacity's.
      r[0] = float(extinction(lo, u));
      r[1] = float(extinction(hi, u));
      for (int c = 0; c < 6; ++c) r[2 + c] = float(col[std::size_t(c)]);
    }
  }
  t.buildMs = msSince(start);
}

}  // namespace voxplore
