#include "core/orientation.h"

#include <cmath>
#include <sstream>

namespace voxplore {

namespace {
/// The world axis a direction is closest to, and its sign.
int dominantAxis(glm::dvec3 v, bool* negative) {
  int w = 0;
  for (int c = 1; c < 3; ++c)
    if (std::abs(v[c]) > std::abs(v[w])) w = c;
  *negative = v[w] < 0;
  return w;
}

/// The letters of +x, +y, +z and of -x, -y, -z.
const char* positiveLetters(PatientAxes axes) {
  return axes == PatientAxes::LPS ? "LPS" : "RAS";
}
const char* negativeLetters(PatientAxes axes) {
  return axes == PatientAxes::LPS ? "RAI" : "LPI";
}
}  // namespace

glm::dvec3 patientDirection(PatientAxes axes, char letter) {
  if (axes == PatientAxes::None) return glm::dvec3(0.0);
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 v(0.0);
    v[a] = 1.0;
    if (positiveLetters(axes)[a] == letter) return v;
    if (negativeLetters(axes)[a] == letter) return -v;
  }
  return glm::dvec3(0.0);
}

std::string directionLabel(PatientAxes axes, glm::dvec3 world) {
  bool negative = false;
  const int a = dominantAxis(world, &negative);
  if (axes == PatientAxes::None) return std::string(negative ? "-" : "") + "xyz"[a];
  return std::string(1, (negative ? negativeLetters(axes) : positiveLetters(axes))[a]);
}

std::string anatomicalPlane(const Volume& volume, int axis) {
  if (volume.patientAxes() == PatientAxes::None) return {};
  bool negative = false;
  // In both LPS and RAS, x is left-right, y anterior-posterior, z superior-inferior.
  switch (dominantAxis(volume.direction()[axis], &negative)) {
    case 0:
      return "sagittal";
    case 1:
      return "coronal";
    default:
      return "axial";
  }
}

Camera cameraInFrame(const Camera& world, const Volume& volume) {
  if (!volume.oriented()) return world;
  Camera c = world;
  c.eye = c.center + volume.frameDirection(world.eye - world.center);
  c.up = volume.frameDirection(world.up);
  return c;
}

std::string describeOrientation(const Volume& volume) {
  std::ostringstream out;
  const glm::dmat3& r = volume.direction();
  if (volume.patientAxes() != PatientAxes::None) {
    for (int a = 0; a < 3; ++a)
      out << (a ? "  " : "") << "ijk"[a] << "→" << directionLabel(volume.patientAxes(), r[a]);
    out << "  (" << patientAxesName(volume.patientAxes()) << ")";
  }
  if (volume.oriented()) {
    out << (volume.patientAxes() != PatientAxes::None ? "; " : "") << "rotated:";
    out.precision(6);
    // Rounding residue printed as 0.
    auto clean = [](double x) { return std::abs(x) < 1e-12 ? 0.0 : x; };
    for (int a = 0; a < 3; ++a)
      out << (a ? ", " : " ") << "ijk"[a] << " (" << clean(r[a].x) << ", " << clean(r[a].y) << ", "
          << clean(r[a].z) << ")";
  }
  return out.str();
}

}  // namespace voxplore
