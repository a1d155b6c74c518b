// Opaque slices in the 3D view (docs/rendering-model.md, section 12): up to three axis-aligned
// planes of the volume's index space, each drawn as an opaque textured slice in the slice
// views' colours, where a ray first meets it in its counted interval. Both renderers find the
// plane a ray meets with firstSliceHit and colour it with sliceColorOf.
#pragma once

#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/transfer_function.h"
#include "core/volume.h"

namespace voxplore {

inline constexpr int kMaxOpaqueSlices = 3;

/// How a slice maps the field's value to a colour: grey through a window/level, or the
/// transfer function's colour c(v) (unlit, without its opacity), as the slice views show it.
enum class SliceColoring { Gray, TransferFunction };
const char* sliceColoringName(SliceColoring c);

struct OpaqueSlice {
  int axis = 0;        ///< the volume's index axis: 0 x, 1 y, 2 z
  double index = 0.0;  ///< the plane i_axis = index (continuous; voxel centres at integers)
  SliceColoring coloring = SliceColoring::Gray;
  double window = 1.0, level = 0.5;  ///< grey: data units, window > 0
  bool operator==(const OpaqueSlice&) const = default;
};

struct OpaqueSlices {
  std::vector<OpaqueSlice> planes;  ///< at most kMaxOpaqueSlices; none: no slices
  bool active() const { return !planes.empty(); }
  /// Axes 0 to 2, finite indices, windows and levels, window > 0, at most kMaxOpaqueSlices.
  void validate(const std::string& what) const;
  bool operator==(const OpaqueSlices&) const = default;
};

/// The first time t_s in [ta, tb] at which the ray meets one of the planes (the world plane
/// x_axis = origin_axis + index * spacing_axis); `which` receives its position in the list (the
/// first listed on a tie). A ray parallel to a plane never meets it. False when it meets none.
bool firstSliceHit(const OpaqueSlices& slices, const Volume& volume, const Ray& ray, double ta,
                   double tb, double* ts, int* which);

/// The window/level grey of a value, in [0, 1]: clamp((v - (level - window/2)) / window, 0, 1),
/// windowLevelGray's formula (render/slice.h) before its rounding to 8 bits.
double windowLevelFraction(double v, double window, double level);

/// A slice's colour at the field's value v there (docs/rendering-model.md, section 12).
glm::dvec3 sliceColorOf(const OpaqueSlice& slice, const TransferFunction& tf, double v);

}  // namespace voxplore
