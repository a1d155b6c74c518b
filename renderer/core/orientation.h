// Patient directions of an oriented volume (docs/rendering-model.md, section 1): which way a
// world or volume-frame direction points in the patient (left, posterior, superior...), the
// anatomical plane of each slice axis, and a one-line description for `info`.
#pragma once

#include <glm/vec3.hpp>
#include <string>

#include "core/camera.h"
#include "core/volume.h"

namespace voxplore {

/// The world direction of a patient direction: 'L', 'R', 'A', 'P', 'S' or 'I' (upper case) in
/// the given patient axes; a zero vector when `axes` is None or the letter unknown.
glm::dvec3 patientDirection(PatientAxes axes, char letter);

/// The letter of the patient direction a world direction is closest to ('L', 'P', ...), or
/// 'x', 'y', 'z' (lower case, '-' before it for a negative direction: "-x") without patient
/// axes.
std::string directionLabel(PatientAxes axes, glm::dvec3 world);

/// The anatomical plane of the slices across index axis `axis` (their normal):
/// "sagittal" (left-right), "coronal" (anterior-posterior) or "axial" (superior-inferior);
/// empty when the volume has no patient axes.
std::string anatomicalPlane(const Volume& volume, int axis);

/// A camera whose eye and up were chosen in world directions about its centre (fitCamera's
/// orbit angles, a standard view), in the volume's frame: eye and up turned by R^T about the
/// centre, so that the image shows the volume as it lies in the world. The camera unchanged
/// when the volume is not oriented.
Camera cameraInFrame(const Camera& world, const Volume& volume);

/// "i→R  j→A  k→S  (RAS)" for a volume with patient axes, followed by the rotation when the
/// volume is oriented: "rotated: i (0.98, 0.17, 0), j (...), k (...)".
std::string describeOrientation(const Volume& volume);

}  // namespace voxplore
