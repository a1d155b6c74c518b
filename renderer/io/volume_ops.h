// Whole-volume operations readers need: axis flips (negative NRRD space directions, NIfTI
// orientation) keep every voxel at its world position.
#pragma once

#include "core/volume.h"

namespace voxplore {

/// Reverses the voxel order along `axis` and moves the origin so that each voxel keeps its world
/// position given a direction of -spacing on that axis: origin[axis] -= (n-1) * spacing[axis].
void flipAxis(Volume& volume, int axis);

/// The origin flipAxis leaves for a header's origin, dims and spacing when the axes marked in
/// `flipped` are flipped: what a probe reports so that it agrees with the load.
glm::dvec3 originAfterFlips(glm::dvec3 origin, const Dims& dims, glm::dvec3 spacing,
                            const bool flipped[3]);

}  // namespace voxplore
