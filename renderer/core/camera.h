// Camera: perspective (vertical field of view) or orthographic (view height) with eye, centre
// and up; pixel rays exactly as docs/rendering-model.md, section 6. An orbit parameterisation
// (azimuth, elevation, distance about a focal point) and a "fit the volume" default.
#pragma once

#include <glm/vec3.hpp>
#include <string>

namespace voxplore {

enum class Projection { Perspective, Orthographic };

struct Ray {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0.0, 0.0, 1.0};  ///< unit length
};

struct Camera {
  Projection projection = Projection::Perspective;
  glm::dvec3 eye{0.0, -3.0, 0.0};
  glm::dvec3 center{0.0};
  glm::dvec3 up{0.0, 0.0, 1.0};
  double fovY = 30.0;   ///< degrees, perspective
  double height = 1.0;  ///< world units, orthographic

  /// Throws Error naming `what` when eye == centre, up is parallel to the view, or the field
  /// of view / height is out of range.
  void validate(const std::string& what) const;
  bool operator==(const Camera&) const = default;
};

/// The camera's orthonormal frame: forward f, right r, orthonormalised up u'.
struct CameraFrame {
  glm::dvec3 forward, right, up;
  double tanHalfFov = 0.0;  ///< tan(fovY / 2), perspective
};
CameraFrame cameraFrame(const Camera& camera);

/// The ray through the centre of pixel (px, py) of a width x height image (py = 0 at the top).
/// Perspective rays start at the eye; orthographic rays start on the plane through the eye.
Ray pixelRay(const Camera& camera, const CameraFrame& frame, double px, double py, int width,
             int height);

/// The inverse of pixelRay: the pixel coordinates (px, py) whose ray passes through `world`
/// (pixelRay(px, py) then meets it; fractional, outside [0, width) x [0, height) when off the
/// image). False for a perspective camera when the point is at or behind the eye's plane.
bool projectPoint(const Camera& camera, const CameraFrame& frame, glm::dvec3 world, int width,
                  int height, double* px, double* py);

/// Orbit about `focal`: azimuth about +z (0 looks along +y from -y), elevation above the xy
/// plane, both in degrees; up is +z (or +y when looking straight down or up).
Camera orbitCamera(glm::dvec3 focal, double azimuthDeg, double elevationDeg, double distance,
                   double fovYDeg = 30.0);

/// The camera turned by `degrees` about its up axis through its centre (a turntable): the eye
/// rotates (counter-clockwise seen from above), centre, up and lens stay.
Camera turnAboutUp(const Camera& camera, double degrees);

/// The distance at which a sphere of `radius` fills the view of a perspective camera.
double fitDistance(double radius, double fovYDeg, double aspect);

/// A camera that shows the whole box from the given orbit angles (perspective or orthographic).
Camera fitCamera(glm::dvec3 boxMin, glm::dvec3 boxMax, double azimuthDeg, double elevationDeg,
                 double aspect, Projection projection = Projection::Perspective,
                 double fovYDeg = 30.0);

/// Pixels [x0, x1] x [y0, y1] (inclusive, clamped to the image; empty when x0 > x1 or y0 > y1)
/// outside which no pixel ray of the camera meets the box: the bounding rectangle of the box's
/// projected corners, widened by a pixel for rounding. The whole image when the box reaches
/// the eye's plane of a perspective camera (the projection is then unbounded).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool overlaps(int bx0, int by0, int bx1, int by1) const {
    return bx0 <= x1 && bx1 >= x0 && by0 <= y1 && by1 >= y0;
  }
};
PixelRect boxPixels(const Camera& camera, const CameraFrame& frame, glm::dvec3 boxMin,
                    glm::dvec3 boxMax, int width, int height);

/// Ray-box intersection by slabs, exact for direction components of +0 and -0: returns false
/// when the ray misses; otherwise the entry and exit parameters (t0 may be negative).
/// A zero-thickness box is crossed in zero length (t0 == t1) or missed.
bool intersectBox(const Ray& ray, glm::dvec3 boxMin, glm::dvec3 boxMax, double* t0, double* t1);

}  // namespace voxplore
