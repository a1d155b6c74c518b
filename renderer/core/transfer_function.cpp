#include "core/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/file_info.h"
#include "core/json_util.h"

namespace voxplore {

namespace {

template <typename P, typename V, typename Get>
V interpolate(const std::vector<P>& pts, double v, V fallback, Get get) {
  if (pts.empty()) return fallback;
  if (!(v > pts.front().value)) return get(pts.front());
  if (!(v < pts.back().value)) return get(pts.back());
  // First point with value > v; v lies in [pts[i-1], pts[i]).
  const auto it =
      std::upper_bound(pts.begin(), pts.end(), v, [](double x, const P& p) { return x < p.value; });
  const P& b = *it;
  const P& a = *(it - 1);
  const double w = (v - a.value) / (b.value - a.value);  // b.value > v >= a.value
  return get(a) * (1.0 - w) + get(b) * w;
}

/// Mean of -ln(x) for x linear from x0 to x1 (both in (0, 1]): 1 - (x1 ln x1 - x0 ln x0)/(x1-x0),
/// with a series near x0 == x1 where that form cancels.
double meanNegLog(double x0, double x1) {
  const double d = x1 - x0;
  const double m = 0.5 * (x0 + x1);
  if (std::abs(d) < 1e-4 * m) {
    // -ln of the mean plus the second-order term of the mean over the interval.
    const double r = d / m;
    return -std::log(m) + r * r / 24.0;
  }
  return 1.0 - (x1 * std::log(x1) - x0 * std::log(x0)) / d;
}

double transmittanceOf(double a) {
  return 1.0 - std::min(a, kMaxOpacity);
}

/// Integral of -ln(1 - min(a, kMaxOpacity)) over [va, vb] where a is linear from aA to aB:
/// split where a crosses the clamp, closed form on the unclamped part.
double pieceNegLog(double va, double vb, double aA, double aB) {
  if (!(vb > va)) return 0.0;
  const bool clampA = aA >= kMaxOpacity, clampB = aB >= kMaxOpacity;
  if (clampA && clampB) return (vb - va) * -std::log(transmittanceOf(1.0));
  if (clampA != clampB) {
    // One side of vc is clamped (constant extinction), the other is linear up to the clamp.
    const double w = (kMaxOpacity - aA) / (aB - aA);
    const double vc = va + w * (vb - va);
    const double clamped = -std::log(transmittanceOf(1.0));
    const double floorT = transmittanceOf(kMaxOpacity);
    return clampA ? (vc - va) * clamped + (vb - vc) * meanNegLog(floorT, transmittanceOf(aB))
                  : (vc - va) * meanNegLog(transmittanceOf(aA), floorT) + (vb - vc) * clamped;
  }
  return (vb - va) * meanNegLog(transmittanceOf(aA), transmittanceOf(aB));
}

/// Integral of -ln(1 - a(v)) over [lo, hi] (lo < hi) for the piecewise-linear opacity.
double integralNegLog(const TransferFunction& tf, double lo, double hi) {
  const auto& p = tf.opacity;
  if (p.empty()) return 0.0;
  double sum = 0.0;
  if (lo < p.front().value) {  // constant below the first point
    const double e = std::min(hi, p.front().value);
    sum += (e - lo) * -std::log(transmittanceOf(p.front().opacity));
  }
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double a = std::max(lo, p[i].value);
    const double b = std::min(hi, p[i + 1].value);
    if (!(b > a)) continue;
    const double span = p[i + 1].value - p[i].value;
    auto at = [&](double v) {
      const double w = (v - p[i].value) / span;
      return p[i].opacity * (1.0 - w) + p[i + 1].opacity * w;
    };
    sum += pieceNegLog(a, b, at(a), at(b));
  }
  if (hi > p.back().value) {  // constant above the last point
    const double s = std::max(lo, p.back().value);
    sum += (hi - s) * -std::log(transmittanceOf(p.back().opacity));
  }
  return sum;
}

constexpr double kGaussX[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                               0.8611363115940526};
constexpr double kGaussW[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                               0.3478548451374538};

}  // namespace

double TransferFunction::opacityAt(double v) const {
  return interpolate(opacity, v, 0.0, [](const OpacityPoint& p) { return p.opacity; });
}

glm::dvec3 TransferFunction::colorAt(double v) const {
  return interpolate(color, v, glm::dvec3(1.0), [](const ColorPoint& p) { return p.color; });
}

double extinction(double opacity, double u) {
  return -std::log1p(-std::min(opacity, kMaxOpacity)) / u;
}

double meanExtinction(const TransferFunction& tf, double va, double vb, double u) {
  const double lo = std::min(va, vb);
  const double hi = std::max(va, vb);
  const double scale = std::max({std::abs(lo), std::abs(hi), 1e-300});
  if (hi - lo <= 1e-12 * scale) return extinction(tf.opacityAt(0.5 * (lo + hi)), u);
  return integralNegLog(tf, lo, hi) / (hi - lo) / u;
}

namespace {
/// Gauss-Legendre over [a, b] of c(v) sigma(v), where colour and opacity are linear on [a, b];
/// bisects while the transmittance varies by more than 25% (sigma = -ln T is then smooth
/// enough for 4 points to be exact to ~1e-9 relative).
glm::dvec3 emissionPiece(const TransferFunction& tf, double a, double b, double u, int depth) {
  const double ta = transmittanceOf(tf.opacityAt(a)), tb = transmittanceOf(tf.opacityAt(b));
  if (depth < 60 && std::max(ta, tb) > 1.25 * std::min(ta, tb)) {
    const double m = 0.5 * (a + b);
    return emissionPiece(tf, a, m, u, depth + 1) + emissionPiece(tf, m, b, u, depth + 1);
  }
  const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
  glm::dvec3 sum(0.0);
  for (int g = 0; g < 4; ++g) {
    const double v = mid + half * kGaussX[g];
    sum += half * kGaussW[g] * tf.colorAt(v) * extinction(tf.opacityAt(v), u);
  }
  return sum;
}
}  // namespace

glm::dvec3 meanEmission(const TransferFunction& tf, double va, double vb, double u) {
  const double lo = std::min(va, vb);
  const double hi = std::max(va, vb);
  const double scale = std::max({std::abs(lo), std::abs(hi), 1e-300});
  if (hi - lo <= 1e-12 * scale) {
    const double m = 0.5 * (lo + hi);
    return tf.colorAt(m) * extinction(tf.opacityAt(m), u);
  }
  // Cut at every breakpoint of colour and opacity, and where the opacity reaches the clamp: the
  // three sorted sequences of cuts inside (lo, hi) merged on the fly, with no allocation (the
  // fast renderer calls this for samples at its marked table entries).
  const auto& op = tf.opacity;
  const auto& cp = tf.color;
  auto crossing = [&](std::size_t i) {  // where segment i reaches the clamp, or NaN
    const auto& p = op[i];
    const auto& q = op[i + 1];
    if ((p.opacity < kMaxOpacity) != (q.opacity < kMaxOpacity) && q.value > p.value)
      return p.value + (kMaxOpacity - p.opacity) / (q.opacity - p.opacity) * (q.value - p.value);
    return std::numeric_limits<double>::quiet_NaN();
  };
  // Each sequence's next cut inside (lo, hi), or hi when it has none left.
  std::size_t io = 0, ix = 0, ic = 0;
  auto nextOpacity = [&] {
    for (; io < op.size() && op[io].value < hi; ++io)
      if (op[io].value > lo) return op[io].value;
    return hi;
  };
  auto nextCrossing = [&] {
    for (; ix + 1 < op.size(); ++ix) {
      const double v = crossing(ix);
      if (v >= hi) break;
      if (v > lo) return v;
    }
    ix = op.size();
    return hi;
  };
  auto nextColour = [&] {
    for (; ic < cp.size() && cp[ic].value < hi; ++ic)
      if (cp[ic].value > lo) return cp[ic].value;
    return hi;
  };
  glm::dvec3 sum(0.0);
  for (double prev = lo;;) {
    const double a = nextOpacity(), x = nextCrossing(), c = nextColour();
    const double next = std::min({a, x, c});
    if (next > prev) sum += emissionPiece(tf, prev, next, u, 0);
    if (!(next < hi)) break;
    (next == a ? ++io : next == x ? ++ix : ++ic);
    prev = next;
  }
  return sum / (hi - lo);
}

void TransferFunction::validate(const std::string& what) const {
  for (std::size_t i = 0; i < opacity.size(); ++i) {
    const auto& p = opacity[i];
    if (!std::isfinite(p.value))
      fail(what, ": opacity[", i, "] value = ", p.value, ", must be finite");
    if (!std::isfinite(p.opacity) || p.opacity < 0 || p.opacity > 1)
      fail(what, ": opacity[", i, "] = ", p.opacity, ", must be in [0, 1]");
    if (i > 0 && p.value < opacity[i - 1].value)
      fail(what, ": opacity points are not sorted (", opacity[i - 1].value, " before ", p.value,
           ")");
  }
  for (std::size_t i = 0; i < color.size(); ++i) {
    const auto& p = color[i];
    if (!std::isfinite(p.value))
      fail(what, ": color[", i, "] value = ", p.value, ", must be finite");
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(p.color[c]) || p.color[c] < 0 || p.color[c] > 1)
        fail(what, ": color[", i, "] component ", c, " = ", p.color[c], ", must be in [0, 1]");
    if (i > 0 && p.value < color[i - 1].value)
      fail(what, ": color points are not sorted (", color[i - 1].value, " before ", p.value, ")");
  }
  if (!std::isfinite(referenceLength) || referenceLength < 0)
    fail(what, ": referenceLength = ", referenceLength, ", must be finite and > 0");
}

nlohmann::json toJson(const TransferFunction& tf) {
  nlohmann::json j;
  j["opacity"] = nlohmann::json::array();
  for (const auto& p : tf.opacity) j["opacity"].push_back({p.value, p.opacity});
  j["color"] = nlohmann::json::array();
  for (const auto& p : tf.color) j["color"].push_back({p.value, {p.color.r, p.color.g, p.color.b}});
  if (tf.referenceLength > 0) j["referenceLength"] = tf.referenceLength;
  return j;
}

namespace {
double number(const nlohmann::json& j, const std::string& what, const std::string& key) {
  if (!j.is_number()) fail(what, ": ", key, " must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(what, ": ", key, " must be finite");
  return v;
}
}  // namespace

TransferFunction transferFunctionFromJson(const nlohmann::json& j, const std::string& what) {
  if (!j.is_object()) fail(what, ": transfer function must be a JSON object");
  TransferFunction tf;
  if (j.contains("opacity")) {
    const auto& a = j["opacity"];
    if (!a.is_array()) fail(what, ": opacity must be an array of [value, opacity] pairs");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string key = format("opacity[", i, "]");
      if (!a[i].is_array() || a[i].size() != 2) fail(what, ": ", key, " must be [value, opacity]");
      tf.opacity.push_back({number(a[i][0], what, key), number(a[i][1], what, key)});
    }
  }
  if (j.contains("color")) {
    const auto& a = j["color"];
    if (!a.is_array()) fail(what, ": color must be an array of [value, [r, g, b]] pairs");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string key = format("color[", i, "]");
      if (!a[i].is_array() || a[i].size() != 2 || !a[i][1].is_array() || a[i][1].size() != 3)
        fail(what, ": ", key, " must be [value, [r, g, b]]");
      ColorPoint p;
      p.value = number(a[i][0], what, key);
      for (int c = 0; c < 3; ++c)
        p.color[c] = number(a[i][1][static_cast<std::size_t>(c)], what, key);
      tf.color.push_back(p);
    }
  }
  if (j.contains("referenceLength")) {
    tf.referenceLength = number(j["referenceLength"], what, "referenceLength");
    if (tf.referenceLength <= 0)
      fail(what, ": referenceLength = ", tf.referenceLength, ", must be > 0");
  }
  tf.validate(what);
  return tf;
}

TransferFunction loadTransferFunction(const std::string& path) {
  const std::string what = baseName(path);
  if (fileSize(path) > (16u << 20)) fail(what, ": larger than 16 MB, not a transfer function");
  std::ifstream in(path);
  if (!in) fail(what, ": cannot open");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    fail(what, ": not valid JSON (", jsonErrorText(e), ")");
  }
  // A whole session file holds its transfer function under "transferFunction".
  if (j.is_object() && j.contains("transferFunction"))
    return transferFunctionFromJson(j["transferFunction"], what);
  return transferFunctionFromJson(j, what);
}

void saveTransferFunction(const TransferFunction& tf, const std::string& path) {
  writeFileAtomic(path, toJson(tf).dump(2) + "\n");
}

namespace {
struct PresetDef {
  const char* name;
  bool dataUnits;
  std::vector<OpacityPoint> opacity;
  std::vector<ColorPoint> color;
  double referenceLength = 0.0;  ///< 0: the volume's smallest spacing
};

const std::vector<PresetDef>& presetDefs() {
  static const std::vector<PresetDef> defs = {
      // CT presets in Hounsfield units; opacity per the volume's smallest spacing.
      {"ct-bone",
       true,
       {{-1024, 0}, {150, 0}, {300, 0.15}, {700, 0.6}, {3071, 0.9}},
       {{150, {0.55, 0.25, 0.15}},
        {300, {0.9, 0.8, 0.65}},
        {700, {1, 0.97, 0.9}},
        {3071, {1, 1, 1}}}},
      {"ct-skin-bone",
       true,
       {{-1024, 0},
        {-500, 0},
        {-350, 0.02},
        {-100, 0.02},
        {0, 0},
        {150, 0},
        {300, 0.3},
        {3071, 0.9}},
       {{-500, {0.75, 0.45, 0.35}},
        {-100, {0.9, 0.65, 0.5}},
        {150, {0.8, 0.55, 0.4}},
        {300, {0.95, 0.9, 0.8}},
        {3071, {1, 1, 1}}}},
      // Normalised presets: values in [0, 1] mapped onto the volume's value range.
      // mri-brain: the cortex TF of the shared Colin27 MRI, in its data units (uint8, 0-130),
      // opacity per 0.5 mm.
      {"mri-brain",
       true,
       {{0, 0}, {20, 0}, {35, 0.01}, {60, 0.05}, {90, 0.3}, {130, 0.6}},
       {{0, {0, 0, 0}},
        {35, {0.6, 0.3, 0.2}},
        {60, {0.9, 0.7, 0.5}},
        {90, {1, 0.95, 0.85}},
        {130, {1, 1, 1}}},
       0.5},
      {"grayscale", false, {{0, 0}, {1, 0.5}}, {{0, {0, 0, 0}}, {1, {1, 1, 1}}}},
      {"cool-warm",
       false,
       {{0, 0}, {0.1, 0}, {1, 0.4}},
       {{0, {0.230, 0.299, 0.754}},
        {0.25, {0.552, 0.690, 0.996}},
        {0.5, {0.866, 0.866, 0.866}},
        {0.75, {0.958, 0.603, 0.482}},
        {1, {0.706, 0.016, 0.150}}}},
      {"viridis",
       false,
       {{0, 0}, {0.1, 0}, {1, 0.4}},
       {{0, {0.267, 0.005, 0.329}},
        {0.125, {0.283, 0.141, 0.458}},
        {0.25, {0.254, 0.265, 0.530}},
        {0.375, {0.207, 0.372, 0.553}},
        {0.5, {0.164, 0.471, 0.558}},
        {0.625, {0.128, 0.567, 0.551}},
        {0.75, {0.135, 0.659, 0.518}},
        {0.875, {0.478, 0.821, 0.318}},
        {1, {0.993, 0.906, 0.144}}}},
  };
  return defs;
}
}  // namespace

std::vector<std::string> presetNames() {
  std::vector<std::string> names;
  for (const auto& d : presetDefs()) names.emplace_back(d.name);
  return names;
}

TransferFunction preset(const std::string& name, double lo, double hi) {
  for (const auto& d : presetDefs()) {
    if (name != d.name) continue;
    TransferFunction tf;
    tf.opacity = d.opacity;
    tf.color = d.color;
    tf.referenceLength = d.referenceLength;
    if (!d.dataUnits) {
      const double span = hi > lo ? hi - lo : 1.0;
      for (auto& p : tf.opacity) p.value = lo + p.value * span;
      for (auto& p : tf.color) p.value = lo + p.value * span;
    }
    return tf;
  }
  std::string list;
  for (const auto& n : presetNames()) list += (list.empty() ? "" : ", ") + n;
  fail("unknown preset '", name, "', must be one of: ", list);
}

TransferFunction potentialTransferFunction(double lo, double hi) {
  TransferFunction tf;
  const double span = hi > lo ? hi - lo : 1.0;
  auto at = [&](double w) { return lo + w * span; };
  tf.opacity = {{at(0.0), 0.5}, {at(0.25), 0.12}, {at(0.4), 0.0},
                {at(0.6), 0.0}, {at(0.75), 0.12}, {at(1.0), 0.5}};
  tf.color = {{at(0.0), {0.1, 0.25, 0.9}},
              {at(0.35), {0.5, 0.75, 1.0}},
              {at(0.5), {1, 1, 1}},
              {at(0.65), {1.0, 0.7, 0.4}},
              {at(1.0), {0.85, 0.1, 0.05}}};
  return tf;
}

}  // namespace voxplore
