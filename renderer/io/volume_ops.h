// Whole-volume operations readers need: axis flips (negative NRRD space directions, NIfTI
// orientation) keep every voxel at its world position, and a file's direction matrix becomes
// the volume's rotation (docs/rendering-model.md, section 1).
#pragma once

#include <array>
#include <glm/mat3x3.hpp>
#include <string>

#include "core/volume.h"

namespace voxplore {

/// Reverses the voxel order along `axis` and moves the origin so that each voxel keeps its world
/// position given a direction of -spacing on that axis: origin[axis] -= (n-1) * spacing[axis].
void flipAxis(Volume& volume, int axis);

/// The origin flipAxis leaves for a header's origin, dims and spacing when the axes marked in
/// `flipped` are flipped: what a probe reports so that it agrees with the load.
glm::dvec3 originAfterFlips(glm::dvec3 origin, const Dims& dims, glm::dvec3 spacing,
                            const bool flipped[3]);

/// A file's placement in the model's terms: which index axes to reverse, where voxel 0 then is,
/// and the rotation R that is left (the identity for an axis-aligned file).
struct Orientation {
  std::array<bool, 3> flip{false, false, false};
  glm::dvec3 origin{0.0};
  glm::dmat3 direction{1.0};
  bool rotated() const { return direction != glm::dmat3(1.0); }
};

/// The orientation of a grid whose voxel (i, j, k) sits at world t + i sx d0 + j sy d1 + k sz d2,
/// where the columns of `axes` give the directions d (any length > 0). Axes are reversed so that
/// each points to the positive side of the world axis it is closest to, with one reversal taken
/// back (or one more made) when that leaves a reflection, so that R is a proper rotation and an
/// axis-aligned grid is left with the identity; R is then made exactly orthonormal, and
/// set to the identity when every axis is within 1e-6 of a world axis. Throws Error prefixed by
/// `what` when a direction is zero or not finite, or when two directions are not perpendicular
/// within 1e-3 (a sheared grid, such as a gantry tilt, which Voxplore does not resample).
Orientation orientationOf(const glm::dmat3& axes, glm::dvec3 t, const Dims& dims,
                          glm::dvec3 spacing, const std::string& what);

/// Reverses the axes the orientation names and gives the volume its origin and direction.
void applyOrientation(Volume& volume, const Orientation& orientation);

}  // namespace voxplore
