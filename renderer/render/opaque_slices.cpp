#include "render/opaque_slices.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>

#include "core/error.h"

namespace voxplore {

const char* sliceColoringName(SliceColoring c) {
  return c == SliceColoring::Gray ? "gray" : "tf";
}

void OpaqueSlices::validate(const std::string& what) const {
  if (planes.size() > std::size_t(kMaxOpaqueSlices))
    fail(what, ": ", planes.size(), " opaque slices, at most ", kMaxOpaqueSlices);
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const OpaqueSlice& s = planes[i];
    if (s.axis < 0 || s.axis > 2)
      fail(what, ": slice ", i + 1, " has axis ", s.axis, ", must be 0 (x), 1 (y) or 2 (z)");
    if (!std::isfinite(s.index)) fail(what, ": slice ", i + 1, "'s index must be a finite number");
    if (!std::isfinite(s.level)) fail(what, ": slice ", i + 1, "'s level must be a finite number");
    if (!(s.window > 0) || !std::isfinite(s.window))
      fail(what, ": slice ", i + 1, "'s window = ", s.window, ", must be a finite number above 0");
  }
}

bool firstSliceHit(const OpaqueSlices& slices, const Volume& volume, const Ray& ray, double ta,
                   double tb, double* ts, int* which) {
  bool hit = false;
  for (std::size_t i = 0; i < slices.planes.size(); ++i) {
    const OpaqueSlice& s = slices.planes[i];
    const int a = s.axis;
    const double d = ray.direction[a];
    if (d == 0.0) continue;  // parallel: never meets it
    const double plane = volume.origin()[a] + s.index * volume.spacing()[a];
    const double t = (plane - ray.origin[a]) / d;
    if (!(t >= ta && t <= tb)) continue;
    if (!hit || t < *ts) {
      *ts = t;
      *which = int(i);
      hit = true;
    }
  }
  return hit;
}

double windowLevelFraction(double v, double window, double level) {
  return std::clamp((v - (level - 0.5 * window)) / window, 0.0, 1.0);
}

glm::dvec3 sliceColorOf(const OpaqueSlice& slice, const TransferFunction& tf, double v) {
  if (slice.coloring == SliceColoring::TransferFunction) return glm::clamp(tf.colorAt(v), 0.0, 1.0);
  return glm::dvec3(windowLevelFraction(v, slice.window, slice.level));
}

}  // namespace voxplore
