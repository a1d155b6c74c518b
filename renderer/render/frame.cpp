#include "render/frame.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "core/error.h"

namespace voxplore {

const char* rendererKindName(RendererKind k) {
  return k == RendererKind::Fast ? "fast" : "reference";
}

RendererKind parseRendererKind(const std::string& n, const std::string& what) {
  if (n == "fast") return RendererKind::Fast;
  if (n == "reference") return RendererKind::Reference;
  fail(what, " = '", n, "', must be fast or reference");
}

const char* renderModeName(RenderMode m) {
  switch (m) {
    case RenderMode::Dvr:
      return "dvr";
    case RenderMode::Mip:
      return "mip";
    case RenderMode::MinIp:
      return "minip";
    case RenderMode::Average:
      return "average";
    case RenderMode::Iso:
      return "iso";
  }
  return "dvr";
}

RenderMode parseRenderMode(const std::string& n, const std::string& what) {
  for (RenderMode m :
       {RenderMode::Dvr, RenderMode::Mip, RenderMode::MinIp, RenderMode::Average, RenderMode::Iso})
    if (n == renderModeName(m)) return m;
  fail(what, " = '", n, "', must be dvr, mip, minip, average or iso");
}

double transparentFloor(const TransferFunction& tf) {
  const auto& pts = tf.opacity;
  if (pts.empty()) return std::numeric_limits<double>::infinity();
  if (pts.front().opacity > 0) return -std::numeric_limits<double>::infinity();
  std::size_t i = 0;
  while (i + 1 < pts.size() && pts[i + 1].opacity <= 0) ++i;
  return i + 1 == pts.size() ? std::numeric_limits<double>::infinity() : pts[i].value;
}

double transparentCeiling(const TransferFunction& tf) {
  const auto& pts = tf.opacity;
  if (pts.empty()) return -std::numeric_limits<double>::infinity();
  if (pts.back().opacity > 0) return std::numeric_limits<double>::infinity();
  std::size_t i = pts.size() - 1;
  while (i > 0 && pts[i - 1].opacity <= 0) --i;
  return i == 0 ? -std::numeric_limits<double>::infinity() : pts[i].value;
}

glm::dvec4 projectedPixel(const TransferFunction& tf, double v) {
  const double a = tf.opacityAt(v);
  return glm::dvec4(a * tf.colorAt(v), a);
}

void Sampling::validate(const std::string& what) const {
  if (!std::isfinite(step) || step <= 0 || step > 1e3)
    fail(what, ": step = ", step, ", must be in (0, 1000]");
  requireInRange(earlyTermination, 0, 1, what, "earlyTermination");
  requireInRange(rda, 0, 1, what, "rda");
  requireInRange(deltaP, 0, 1, what, "deltaP");
  if (jitterSeed < 0) fail(what, ": jitterSeed = ", jitterSeed, ", must be >= 0");
  if (rda > 0) {
    if (!(dtMin > 0) || !(dtMax >= dtMin) || !std::isfinite(dtMax))
      fail(what, ": differential sampling needs 0 < dtMin <= dtMax");
  }
}

void FrameParams::validate(const std::string& what) const {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    fail(what, ": image size ", width, "x", height, " must be 1 to 16384 on each side");
  if (threads < 0 || threads > 1024) fail(what, ": threads = ", threads, ", must be 0 to 1024");
  tf.validate(what);
  camera.validate(what);
  lighting.validate(what);
  sampling.validate(what);
  clip.validate(what);
  slices.validate(what);
  if (!std::isfinite(iso.value)) fail(what, ": the isovalue must be a finite number");
  requireInRange(iso.opacity, 0, 1, what, "isoOpacity");
}

double referenceLength(const FrameParams& f, const Volume& v) {
  return f.tf.referenceLengthFor(v.minSpacing());
}

SampleSpacing sampleSpacing(const FrameParams& f, const Volume& v) {
  const double u = referenceLength(f, v);
  const double floor = glm::length(v.boxMax() - v.boxMin()) / kMaxSamplesPerRay;
  SampleSpacing s;
  s.dt = f.sampling.step * u;
  s.step = f.sampling.step;
  if (s.dt < floor) {
    s.dt = floor;
    s.step = floor / u;
    // (Under differential sampling the uniform step is not sampled: only dtMin can be raised.)
    s.raised = f.sampling.rda <= 0;
  }
  s.dtMin = f.sampling.dtMin;
  s.dtMax = f.sampling.dtMax;
  if (f.sampling.rda > 0 && s.dtMin < floor) {
    s.dtMin = floor;
    s.dtMax = std::max(s.dtMax, floor);
    s.raised = true;
  }
  return s;
}

std::string stepRaisedNote(const FrameParams& f, const SampleSpacing& s) {
  const std::string why = format(" is finer than this volume allows (at most ",
                                 std::int64_t(kMaxSamplesPerRay), " samples a ray)");
  if (f.sampling.rda > 0 && s.dtMin != f.sampling.dtMin)
    return format("differential sampling's smallest step ", f.sampling.dtMin, why,
                  "; it is raised to ", s.dtMin);
  return format("step ", f.sampling.step, why, "; rendering at step ", s.step);
}

double gradientFloor(const Volume& v) {
  return 1e-6 * (v.maxValue() - v.minValue()) / v.minSpacing();
}

glm::dvec3 fixedLightDirection(const Lighting& l, const CameraFrame& c) {
  const double az = l.azimuth * M_PI / 180.0, el = l.elevation * M_PI / 180.0;
  return glm::normalize(std::cos(el) * std::sin(az) * c.right + std::sin(el) * c.up -
                        std::cos(el) * std::cos(az) * c.forward);
}

TransferFunction defaultTransferFunction(const Volume& v) {
  return defaultTransferFunction(v, v.minValue(), v.maxValue());
}

TransferFunction defaultTransferFunction(const Volume& v, double lo, double hi) {
  if (v.type() == VoxelType::Int16 && lo <= -500) return preset("ct-skin-bone", lo, hi);
  return preset("grayscale", lo, hi);
}

double defaultIsovalue(const TransferFunction& tf, const Volume& v) {
  const double lo = std::max(transparentFloor(tf), v.minValue());
  const double hi = std::min(transparentCeiling(tf), v.maxValue());
  return lo <= hi ? 0.5 * (lo + hi) : 0.5 * (v.minValue() + v.maxValue());
}

double pixelJitter(int px, int py, int seed) {
  std::uint64_t h = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(px)) << 32) ^
                    static_cast<std::uint32_t>(py);
  h += 0x9e3779b97f4a7c15ull;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
  h ^= h >> 31;
  const double j = double(h >> 11) * 0x1.0p-53;
  if (seed == 0) return j;
  // Successive seeds step the pixel's offset by the golden ratio: well spread for any count.
  const double k = j + double(seed) * 0.6180339887498949;
  return std::min(k - std::floor(k), std::nextafter(1.0, 0.0));
}

}  // namespace voxplore
