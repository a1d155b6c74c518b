#include "render/clip.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "core/error.h"

namespace voxplore {

void Clip::validate(const std::string& what) const {
  if (box) {
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(box->lo[a]) || !std::isfinite(box->hi[a]))
        fail(what, ": the crop box must be finite numbers");
      if (box->lo[a] > box->hi[a])
        fail(what, ": the crop box's corner ", "xyz"[a], " = ", box->lo[a],
             " is beyond its far corner's ", box->hi[a]);
    }
  }
  if (planes.size() > std::size_t(kMaxClipPlanes))
    fail(what, ": ", planes.size(), " clip planes, at most ", kMaxClipPlanes);
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const glm::dvec4& p = planes[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.w))
      fail(what, ": clip plane ", i + 1, " must be finite numbers");
    if (p.x == 0 && p.y == 0 && p.z == 0) fail(what, ": clip plane ", i + 1, " has a zero normal");
  }
}

bool clipInterval(const Clip& clip, const Ray& ray, double t0, double t1, double* ta, double* tb,
                  glm::dvec3* entryNormal) {
  double lo = t0, hi = t1;
  glm::dvec3 normal(0.0);
  if (clip.box) {
    double bn, bf;
    if (!intersectBox(ray, clip.box->lo, clip.box->hi, &bn, &bf)) return false;
    if (bn > lo) {
      lo = bn;
      // The face entered: the slab whose near time is the box's entry.
      for (int a = 0; a < 3; ++a) {
        const double d = ray.direction[a];
        if (d == 0.0) continue;
        const double inv = 1.0 / d;  // (as intersectBox computes it)
        const double near = ((d > 0 ? clip.box->lo[a] : clip.box->hi[a]) - ray.origin[a]) * inv;
        if (near == bn) {
          normal = glm::dvec3(0.0);
          normal[a] = d > 0 ? -1.0 : 1.0;
        }
      }
    }
    hi = std::min(hi, bf);
  }
  for (const glm::dvec4& p : clip.planes) {
    const glm::dvec3 n(p);
    const double along = glm::dot(n, ray.direction), rest = p.w - glm::dot(n, ray.origin);
    if (along == 0.0) {
      if (rest < 0.0) return false;  // parallel, outside
      continue;
    }
    const double t = rest / along;  // n . x(t) <= d: t <= t for along > 0, t >= t for along < 0
    if (along > 0.0) {
      hi = std::min(hi, t);
    } else if (t > lo) {
      lo = t;
      normal = glm::normalize(n);
    }
  }
  if (!(lo <= hi)) return false;
  *ta = lo;
  *tb = hi;
  if (entryNormal) *entryNormal = lo > t0 ? normal : glm::dvec3(0.0);
  return true;
}

CropBox clippedBox(const Clip& clip, glm::dvec3 boxMin, glm::dvec3 boxMax) {
  if (!clip.box) return CropBox{boxMin, boxMax};
  return CropBox{glm::max(boxMin, clip.box->lo), glm::min(boxMax, clip.box->hi)};
}

ClipSide classifyBox(const Clip& clip, glm::dvec3 lo, glm::dvec3 hi, double margin) {
  bool inside = true;
  if (clip.box) {
    for (int a = 0; a < 3; ++a) {
      if (lo[a] > clip.box->hi[a] + margin || hi[a] < clip.box->lo[a] - margin)
        return ClipSide::Outside;
      if (lo[a] < clip.box->lo[a] + margin || hi[a] > clip.box->hi[a] - margin) inside = false;
    }
  }
  for (const glm::dvec4& p : clip.planes) {
    // The box's corners furthest against and along the normal: if even the first is outside,
    // all are; if even the second is inside, all are.
    double least = 0.0, most = 0.0;
    for (int a = 0; a < 3; ++a) {
      least += p[a] * (p[a] > 0 ? lo[a] : hi[a]);
      most += p[a] * (p[a] > 0 ? hi[a] : lo[a]);
    }
    const double m = margin * glm::length(glm::dvec3(p));
    if (least > p.w + m) return ClipSide::Outside;
    if (most > p.w - m) inside = false;
  }
  return inside ? ClipSide::Inside : ClipSide::Straddles;
}

}  // namespace voxplore
