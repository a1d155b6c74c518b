#include "crop_handles.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace voxplore::widgets {

namespace {

/// World points to widget pixels: projectPoint in the frame, then the frame stretched over the
/// widget (a frame pixel's centre is at px + 0.5).
struct Projector {
  const Camera& camera;
  CameraFrame frame;
  int width, height;
  double kx, ky;

  bool operator()(glm::dvec3 world, QPointF* out) const {
    double px = 0, py = 0;
    if (!projectPoint(camera, frame, world, width, height, &px, &py)) return false;
    if (!std::isfinite(px) || !std::isfinite(py)) return false;
    *out = QPointF((px + 0.5) * kx, (py + 0.5) * ky);
    return true;
  }
};

/// The face through `point` with outward `normal` is seen from its outside.
bool facesCamera(const Camera& c, const CameraFrame& f, glm::dvec3 point, glm::dvec3 normal) {
  const glm::dvec3 toEye = c.projection == Projection::Orthographic ? -f.forward : c.eye - point;
  return glm::dot(normal, toEye) > 0.0;
}

double length(QPointF p) {
  return std::hypot(p.x(), p.y());
}

}  // namespace

CropOverlay cropOverlay(const Camera& camera, const CropBox& box, QSize frameSize,
                        QSize widgetSize) {
  CropOverlay o;
  if (frameSize.isEmpty() || widgetSize.isEmpty()) return o;
  const Projector project{camera,
                          cameraFrame(camera),
                          frameSize.width(),
                          frameSize.height(),
                          double(widgetSize.width()) / frameSize.width(),
                          double(widgetSize.height()) / frameSize.height()};
  const CameraFrame& cf = project.frame;
  const glm::dvec3 centre = 0.5 * (box.lo + box.hi);
  // Screen directions are measured over a hundredth of the box's size, where a perspective
  // projection is close to linear.
  const double step =
      0.01 * std::max({glm::length(box.hi - box.lo), 1e-9 * glm::length(centre), 1e-12});
  for (int a = 0; a < 3; ++a) {
    for (int high = 0; high < 2; ++high) {
      CropOverlay::Handle& h = o.handles[std::size_t(cropFaceIndex(a, high))];
      glm::dvec3 at = centre, normal(0.0), along(0.0);
      at[a] = high ? box.hi[a] : box.lo[a];
      normal[a] = high ? 1.0 : -1.0;
      along[a] = step;
      h.value = at[a];
      h.front = facesCamera(camera, cf, at, normal);
      QPointF p, q, r;
      if (!project(at, &p) || !project(at + along, &q) || !project(at + cf.right * step, &r))
        continue;
      h.shown = true;
      h.at = p;
      h.perUnit = (q - p) / step;
      // Against a unit across the view at the same point: the sine of the axis' angle to the
      // view direction (exactly so for an orthographic camera).
      const double across = length(r - p) / step;
      h.grabbable = across > 0.0 && length(h.perUnit) >= kEdgeOnRatio * across;
    }
  }
  // Four edges along each axis a, at the low or high side of the other two axes b and c; an
  // edge is in front when either face it bounds is.
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int sb = 0; sb < 2; ++sb) {
      for (int sc = 0; sc < 2; ++sc) {
        glm::dvec3 p0(0.0);
        p0[b] = sb ? box.hi[b] : box.lo[b];
        p0[c] = sc ? box.hi[c] : box.lo[c];
        p0[a] = box.lo[a];
        glm::dvec3 p1 = p0;
        p1[a] = box.hi[a];
        CropOverlay::Edge e;
        e.axis = a;
        if (!project(p0, &e.a) || !project(p1, &e.b)) continue;
        e.front = o.handles[std::size_t(cropFaceIndex(b, sb))].front ||
                  o.handles[std::size_t(cropFaceIndex(c, sc))].front;
        o.edges.push_back(e);
      }
    }
  }
  return o;
}

int cropHandleAt(const CropOverlay& overlay, QPointF position) {
  int best = -1;
  double bestDistance = 0.0;
  for (int i = 0; i < 6; ++i) {
    const CropOverlay::Handle& h = overlay.handles[std::size_t(i)];
    if (!h.grabbable) continue;
    const double d = length(h.at - position);
    if (d > kHandleRadius) continue;
    // Within a pixel of each other, the handle of a front face wins.
    const bool better =
        best < 0 || d < bestDistance - 1.0 ||
        (d < bestDistance + 1.0 && h.front && !overlay.handles[std::size_t(best)].front);
    if (better) {
      best = i;
      bestDistance = d;
    }
  }
  return best;
}

double draggedFaceValue(const CropOverlay::Handle& handle, double start, QPointF moved) {
  const QPointF s = handle.perUnit;
  const double s2 = QPointF::dotProduct(s, s);
  if (!(s2 > 0.0)) return start;
  return start + QPointF::dotProduct(moved, s) / s2;
}

Qt::CursorShape resizeCursor(const CropOverlay::Handle& handle) {
  // The direction's angle in [0, 180) degrees, widget y pointing down.
  double deg = std::atan2(handle.perUnit.y(), handle.perUnit.x()) * 180.0 / M_PI;
  deg = std::fmod(deg + 360.0, 180.0);
  if (deg < 22.5 || deg >= 157.5) return Qt::SizeHorCursor;
  if (deg < 67.5) return Qt::SizeFDiagCursor;  // down and to the right
  if (deg < 112.5) return Qt::SizeVerCursor;
  return Qt::SizeBDiagCursor;  // up and to the right
}

}  // namespace voxplore::widgets
