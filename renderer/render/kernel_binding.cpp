#include "render/kernel_binding.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace voxplore {

namespace {

/// At most how many cell faces a step dt crosses: dt |w / spacing|_1 over unit world
/// directions w, at most dt |1 / spacing|_2.
double cellsPerStepAtMost(double dt, const glm::dvec3& spacing) {
  return dt * glm::length(1.0 / spacing);
}

/// Steps of at most this many cells reuse the corners of the cells a vector's lanes stay in
/// (MarchTuning::reuseCorners): they pay up to a quarter of a cell, most at the finest steps,
/// and cost a little at coarse ones (the comparison in every pass, and some lane always
/// leaving its cell: docs/architecture.md, tuning).
constexpr double kReuseCornersAt = 0.25;

}  // namespace

MarchVolume marchVolumeOf(const Volume& v) {
  MarchVolume m;
  m.data = v.data();
  m.type = v.type();
  for (int a = 0; a < 3; ++a) {
    m.n[a] = static_cast<std::int32_t>(v.dims()[a]);
    m.maxIndex[a] = float(v.dims()[a] - 1);
    m.maxCell[a] = float(std::max<std::int64_t>(v.dims()[a] - 2, 0));
  }
  m.stride[0] = 1;
  m.stride[1] = v.dims()[0];
  m.stride[2] = v.dims()[0] * v.dims()[1];
  return m;
}

void bindTables(MarchParams& p, const TfTables& t, const std::vector<MarchStep>& step,
                const Volume& v) {
  p.rgbs = t.rgbs.data();
  p.prefix = t.prefix.data();
  p.step = step.data();
  p.entries = t.entries;
  p.lo = t.lo;
  p.scale = t.scale;
  p.tf.tf = &t.tf;
  p.tf.u = t.u;
  p.tf.lo = t.valueLo;
  p.tf.step = t.valueStep;
  // The kernel's entry of value x is trunc(fma(x - lo, scale, 0.5)), monotonic in x. Its
  // trilinear steps, fma(t, b - a, a) with t in [0, 1], stray outside the voxels' range by a few
  // ulps at most; 32 ulps of margin.
  p.tuning.entriesCover = false;
  if (v.type() != VoxelType::Float32) {
    const float vmin = float(v.minValue()), vmax = float(v.maxValue());
    const float margin = std::max(std::abs(vmin), std::abs(vmax)) * 0x1p-18f;
    auto entry = [&](float x) { return std::fma(x - p.lo, p.scale, 0.5f); };
    p.tuning.entriesCover = entry(vmin - margin) > -1.0f && entry(vmax + margin) < float(p.entries);
  }
  setGradientUnits(p, v);
}

void setGradientUnits(MarchParams& p, const Volume& v) {
  // Gradients in units of the value range per smallest spacing (scale clamped to 2^+-100), so
  // that neither they nor their squares overflow or flush to zero in single precision for any
  // data scale (values of 1e-20 or 1e20) or spacing; the floor of docs/rendering-model.md, section
  // 5, 1e-6 * range / minSpacing, becomes 1e-6 in these units.
  const double range = v.maxValue() - v.minValue();
  const double scale = std::clamp(range > 0 ? 1.0 / range : 0x1p100, 0x1p-100, 0x1p100);
  for (int a = 0; a < 3; ++a) p.invSpacing[a] = float(v.minSpacing() / v.spacing()[a] * scale);
  p.gradientFloor = float(gradientFloor(v) * v.minSpacing() * scale);
}

MarchParams marchParamsFor(const FrameParams& f, const Volume& volume, const TfTables& tables,
                           const std::vector<MarchStep>& step, float dt,
                           const CameraFrame& camera) {
  MarchParams m;
  m.vol = marchVolumeOf(volume);
  m.dt = dt;
  m.tuning.reuseCorners = cellsPerStepAtMost(m.dt, volume.spacing()) <= kReuseCornersAt;
  bindTables(m, tables, step, volume);
  m.termination = f.sampling.earlyTermination > 0 ? float(1.0 - f.sampling.earlyTermination) : 2.0f;
  m.preIntegration = f.sampling.preIntegration;
  m.lighting = f.lighting.mode;
  m.ka = float(f.lighting.ka);
  m.kd = float(f.lighting.kd);
  m.ks = float(f.lighting.ks);
  m.shininess = float(f.lighting.shininess);
  m.headlight = f.lighting.headlight;
  if (!f.lighting.headlight) {
    const glm::dvec3 l = fixedLightDirection(f.lighting, camera);
    for (int a = 0; a < 3; ++a) m.light[a] = float(l[a]);
  }
  return m;
}

RaySetupParams raySetupFor(const FrameParams& f, const Volume& volume, const CameraFrame& camera) {
  RaySetupParams rs;
  rs.camera = f.camera;
  rs.frame = camera;
  rs.width = f.width;
  rs.height = f.height;
  const glm::dvec3 boxMin = volume.boxMin(), boxMax = volume.boxMax(), sp = volume.spacing();
  for (int a = 0; a < 3; ++a) {
    rs.boxMin[a] = boxMin[a];
    rs.boxMax[a] = boxMax[a];
    rs.origin[a] = volume.origin()[a];
    rs.invSpacing[a] = 1.0 / sp[a];
  }
  return rs;
}

}  // namespace voxplore
