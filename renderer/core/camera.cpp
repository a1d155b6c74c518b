#include "core/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>

#include "core/error.h"

namespace voxplore {

namespace {
constexpr double kPi = 3.14159265358979323846;
double radians(double deg) {
  return deg * kPi / 180.0;
}
bool finite3(glm::dvec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

void Camera::validate(const std::string& what) const {
  if (!finite3(eye)) fail(what, ": camera eye must be finite");
  if (!finite3(center)) fail(what, ": camera center must be finite");
  if (!finite3(up)) fail(what, ": camera up must be finite");
  const glm::dvec3 f = center - eye;
  if (!(glm::length(f) > 0)) fail(what, ": camera eye and center must differ");
  if (!(glm::length(up) > 0)) fail(what, ": camera up must not be zero");
  if (!(glm::length(glm::cross(glm::normalize(f), glm::normalize(up))) > 1e-12))
    fail(what, ": camera up must not be parallel to the view direction");
  if (projection == Projection::Perspective && !(fovY > 0 && fovY < 180))
    fail(what, ": camera fovY = ", fovY, ", must be in (0, 180) degrees");
  if (projection == Projection::Orthographic && !(height > 0 && std::isfinite(height)))
    fail(what, ": camera height = ", height, ", must be finite and > 0");
}

CameraFrame cameraFrame(const Camera& c) {
  CameraFrame fr;
  fr.forward = glm::normalize(c.center - c.eye);
  fr.right = glm::normalize(glm::cross(fr.forward, c.up));
  fr.up = glm::cross(fr.right, fr.forward);
  fr.tanHalfFov = std::tan(radians(c.fovY) * 0.5);
  return fr;
}

Ray pixelRay(const Camera& c, const CameraFrame& fr, double px, double py, int width, int height) {
  const double aspect = double(width) / double(height);
  const double sx = 2.0 * (px + 0.5) / width - 1.0;
  const double sy = 1.0 - 2.0 * (py + 0.5) / height;
  Ray ray;
  if (c.projection == Projection::Perspective) {
    const double t = fr.tanHalfFov;
    ray.origin = c.eye;
    ray.direction = glm::normalize(sx * aspect * t * fr.right + sy * t * fr.up + fr.forward);
  } else {
    const double half = 0.5 * c.height;
    ray.origin = c.eye + sx * aspect * half * fr.right + sy * half * fr.up;
    ray.direction = fr.forward;
  }
  return ray;
}

Camera orbitCamera(glm::dvec3 focal, double az, double el, double distance, double fovY) {
  const double a = radians(az), e = radians(el);
  const glm::dvec3 offset(std::sin(a) * std::cos(e), -std::cos(a) * std::cos(e), std::sin(e));
  Camera c;
  c.center = focal;
  c.eye = focal + distance * offset;
  c.fovY = fovY;
  c.up = std::abs(std::cos(e)) < 1e-6
             ? glm::dvec3(-std::sin(a), std::cos(a), 0.0) * (el > 0 ? 1.0 : -1.0)
             : glm::dvec3(0, 0, 1);
  return c;
}

Camera turnAboutUp(const Camera& camera, double degrees) {
  const glm::dvec3 k = glm::normalize(camera.up);
  const glm::dvec3 v = camera.eye - camera.center;
  const double a = radians(degrees), c = std::cos(a), s = std::sin(a);
  // Rodrigues' rotation of v about k.
  Camera out = camera;
  out.eye = camera.center + v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1.0 - c);
  return out;
}

double fitDistance(double radius, double fovY, double aspect) {
  const double halfV = radians(fovY) * 0.5;
  const double halfH = std::atan(std::tan(halfV) * aspect);
  return radius / std::sin(std::min(halfV, halfH)) * 1.02;
}

Camera fitCamera(glm::dvec3 boxMin, glm::dvec3 boxMax, double az, double el, double aspect,
                 Projection projection, double fovY) {
  const glm::dvec3 center = 0.5 * (boxMin + boxMax);
  const double radius = std::max(0.5 * glm::length(boxMax - boxMin), 1e-9);
  Camera c = orbitCamera(center, az, el, fitDistance(radius, fovY, aspect), fovY);
  c.projection = projection;
  c.height = 2.0 * radius * 1.02 / std::min(1.0, aspect);
  return c;
}

namespace {

// Screen coordinates (sx, sy) in [-1, 1] of the point's pixel ray, as in pixelRay.
bool screenPoint(const Camera& c, const CameraFrame& fr, glm::dvec3 p, double aspect, double* sx,
                 double* sy) {
  const glm::dvec3 v = p - c.eye;
  if (c.projection == Projection::Perspective) {
    const double z = glm::dot(v, fr.forward);
    // At or behind the eye's plane (or nearly): no pixel ray meets it.
    if (!(z > 1e-9 * glm::length(v))) return false;
    *sx = glm::dot(v, fr.right) / (z * fr.tanHalfFov * aspect);
    *sy = glm::dot(v, fr.up) / (z * fr.tanHalfFov);
  } else {
    const double half = 0.5 * c.height;
    *sx = glm::dot(v, fr.right) / (aspect * half);
    *sy = glm::dot(v, fr.up) / half;
  }
  return std::isfinite(*sx) && std::isfinite(*sy);
}

}  // namespace

bool projectPoint(const Camera& c, const CameraFrame& fr, glm::dvec3 world, int width, int height,
                  double* px, double* py) {
  double sx, sy;
  if (!screenPoint(c, fr, world, double(width) / double(height), &sx, &sy)) return false;
  // Pixel (px, py) has sx = 2 (px + 0.5) / width - 1 and sy = 1 - 2 (py + 0.5) / height.
  *px = (sx + 1.0) * 0.5 * width - 0.5;
  *py = (1.0 - sy) * 0.5 * height - 0.5;
  return true;
}

PixelRect boxPixels(const Camera& c, const CameraFrame& fr, glm::dvec3 lo, glm::dvec3 hi, int width,
                    int height) {
  const PixelRect all{0, 0, width - 1, height - 1};
  const double aspect = double(width) / double(height);
  double sx0 = std::numeric_limits<double>::infinity(), sy0 = sx0, sx1 = -sx0, sy1 = -sx0;
  for (int i = 0; i < 8; ++i) {
    const glm::dvec3 p((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    double sx, sy;
    // A corner no pixel ray meets (behind the eye's plane): the projection is unbounded.
    if (!screenPoint(c, fr, p, aspect, &sx, &sy)) return all;
    sx0 = std::min(sx0, sx);
    sx1 = std::max(sx1, sx);
    sy0 = std::min(sy0, sy);
    sy1 = std::max(sy1, sy);
  }
  // Pixel (px, py) has sx = 2 (px + 0.5) / width - 1 and sy = 1 - 2 (py + 0.5) / height.
  auto clampPixel = [](double v, int n) {
    return static_cast<int>(std::clamp(v, -2.0, double(n) + 1.0));
  };
  PixelRect r;
  r.x0 = std::max(0, clampPixel(std::floor((sx0 + 1.0) * 0.5 * width - 0.5) - 1.0, width));
  r.x1 = std::min(width - 1, clampPixel(std::ceil((sx1 + 1.0) * 0.5 * width - 0.5) + 1.0, width));
  r.y0 = std::max(0, clampPixel(std::floor((1.0 - sy1) * 0.5 * height - 0.5) - 1.0, height));
  r.y1 =
      std::min(height - 1, clampPixel(std::ceil((1.0 - sy0) * 0.5 * height - 0.5) + 1.0, height));
  return r;
}

bool intersectBox(const Ray& ray, glm::dvec3 lo, glm::dvec3 hi, double* t0, double* t1) {
  double tn = -std::numeric_limits<double>::infinity();
  double tf = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double o = ray.origin[a], d = ray.direction[a];
    if (d == 0.0) {
      // Parallel to the slab (+0 or -0 alike): inside it or a miss, never 0 * inf.
      if (o < lo[a] || o > hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / d;
    double ta = (lo[a] - o) * inv, tb = (hi[a] - o) * inv;
    if (ta > tb) std::swap(ta, tb);
    tn = std::max(tn, ta);
    tf = std::min(tf, tb);
  }
  if (!(tn <= tf)) return false;
  *t0 = tn;
  *t1 = tf;
  return true;
}

}  // namespace voxplore
