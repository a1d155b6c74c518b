// Cutting into a volume: a crop box and up to six clip planes (docs/rendering-model.md,
// section 9). Both renderers find a ray's interval in the clipped region with clipInterval and
// count the lattice samples inside it; the fast one also culls the BVH nodes it cuts away.
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"

namespace voxplore {

inline constexpr int kMaxClipPlanes = 6;

struct CropBox {
  glm::dvec3 lo{0.0}, hi{0.0};  ///< world coordinates, lo <= hi per component
  bool operator==(const CropBox&) const = default;
};

struct Clip {
  std::optional<CropBox> box;      ///< absent: the volume's box
  std::vector<glm::dvec4> planes;  ///< (nx, ny, nz, d): keeps n . x <= d (world coordinates)
  bool capped = false;             ///< opaque caps where rays enter through a cut

  bool active() const { return box.has_value() || !planes.empty(); }
  /// Finite numbers, lo <= hi, normals not zero, at most kMaxClipPlanes planes.
  void validate(const std::string& what) const;
  bool operator==(const Clip&) const = default;
};

/// The part [ta, tb] of [t0, t1] where the ray is inside the crop box (closed, slab by slab as
/// intersectBox) and every plane's closed half-space; false when there is none. A sample at t
/// counts exactly when ta <= t <= tb (model section 9).
bool clipInterval(const Clip& clip, const Ray& ray, double t0, double t1, double* ta, double* tb,
                  glm::dvec3* entryNormal = nullptr);
/// `entryNormal` (when given) receives the unit normal of the cut the ray enters through at ta
/// when ta > t0 (a crop box face or a plane), else 0.

/// The crop box met with the volume's box (lo > hi on some axis when they do not meet).
CropBox clippedBox(const Clip& clip, glm::dvec3 boxMin, glm::dvec3 boxMax);

/// Where a box [lo, hi] lies against the clipped region, allowing `margin` (world units) for
/// rounding: Outside when no point of it can be in the region (wholly outside the crop box or
/// wholly outside one plane's half-space), Inside when every point is (by the margin), else
/// Straddles.
enum class ClipSide { Outside, Inside, Straddles };
ClipSide classifyBox(const Clip& clip, glm::dvec3 lo, glm::dvec3 hi, double margin);

}  // namespace voxplore
