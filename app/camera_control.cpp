#include "camera_control.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

namespace voxplore::app {

namespace {
/// Rotates v about the unit axis by `deg` degrees.
glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double deg) {
  const double a = glm::radians(deg), c = std::cos(a), s = std::sin(a);
  return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
}
}  // namespace

Camera orbitCamera(const Camera& camera, double dAz, double dEl, glm::dvec3 worldUp) {
  Camera c = camera;
  const glm::dvec3 up = glm::normalize(worldUp);
  glm::dvec3 v = c.eye - c.center;
  v = rotate(v, up, dAz);
  glm::dvec3 u = rotate(c.up, up, dAz);
  const glm::dvec3 right = glm::normalize(glm::cross(-v, u));
  const glm::dvec3 v2 = rotate(v, right, dEl);
  // Stop short of the poles so up never becomes parallel to the view.
  if (std::abs(glm::dot(glm::normalize(v2), up)) < 0.995) {
    v = v2;
    u = rotate(u, right, dEl);
  }
  c.eye = c.center + v;
  c.up = u;
  return c;
}

double viewHeight(const Camera& c) {
  return c.projection == Projection::Orthographic
             ? c.height
             : 2.0 * glm::length(c.eye - c.center) * std::tan(glm::radians(c.fovY / 2));
}

Camera panCamera(const Camera& camera, double dx, double dy) {
  Camera c = camera;
  const CameraFrame cf = cameraFrame(c);
  const glm::dvec3 shift = (dx * cf.right + dy * cf.up) * viewHeight(c);
  c.eye += shift;
  c.center += shift;
  return c;
}

Camera zoomCamera(const Camera& camera, double factor) {
  Camera c = camera;
  if (c.projection == Projection::Orthographic)
    c.height *= factor;
  else
    c.eye = c.center + (c.eye - c.center) * factor;
  return c;
}

Camera fitCameraAlong(const Camera& camera, glm::dvec3 forward, glm::dvec3 up, glm::dvec3 boxMin,
                      glm::dvec3 boxMax, double aspect) {
  Camera c = camera;
  const glm::dvec3 f = glm::normalize(forward);
  glm::dvec3 u = up - f * glm::dot(up, f);
  if (glm::length(u) < 1e-9) u = std::abs(f.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
  const glm::dvec3 center = 0.5 * (boxMin + boxMax);
  const double radius = std::max(0.5 * glm::length(boxMax - boxMin), 1e-9);
  c.center = center;
  c.eye = center - f * fitDistance(radius, c.fovY, aspect);
  c.up = glm::normalize(u - f * glm::dot(u, f));
  c.height = 2.0 * radius * 1.02 / std::min(1.0, aspect);
  return c;
}

Camera fitCameraToBox(const Camera& camera, glm::dvec3 boxMin, glm::dvec3 boxMax, double aspect) {
  return fitCameraAlong(camera, camera.center - camera.eye, camera.up, boxMin, boxMax, aspect);
}

}  // namespace voxplore::app
