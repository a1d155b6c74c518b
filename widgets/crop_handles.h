// The crop box as the 3D view draws it: its twelve edges and a handle at the centre of each of
// its six faces, projected with the frame's camera (projectPoint) into widget pixels, and the
// drag of a handle turned into the face's new position along its axis (world units).
#pragma once

#include <QPointF>
#include <QSize>
#include <Qt>
#include <array>
#include <vector>

#include "core/camera.h"
#include "render/clip.h"

namespace voxplore::widgets {

/// A face of the box: index 2 * axis + (high ? 1 : 0).
constexpr int cropFaceIndex(int axis, bool high) {
  return 2 * axis + (high ? 1 : 0);
}

struct CropOverlay {
  struct Edge {
    QPointF a, b;  ///< widget pixels
    bool front{};  ///< on a face that faces the camera
    int axis = 0;  ///< the world axis it runs along
  };
  struct Handle {
    bool shown = false;      ///< the face's centre projects into the view
    bool grabbable = false;  ///< shown, and its axis not seen (nearly) end on
    bool front = false;      ///< the face faces the camera
    QPointF at;              ///< widget pixels
    QPointF perUnit;         ///< widget pixels the handle moves per world unit along +axis
    double value = 0.0;      ///< the face's position along its axis (world)
  };
  std::vector<Edge> edges;
  std::array<Handle, 6> handles;  ///< by cropFaceIndex
};

/// A handle whose axis shows shorter on screen than this fraction of a unit across the view is
/// seen end on: not grabbable (dragging along it would move the face by huge amounts).
inline constexpr double kEdgeOnRatio = 0.1;
/// Handles within this many widget pixels of the mouse are grabbed.
inline constexpr double kHandleRadius = 8.0;

/// The overlay of `box` seen by `camera` in frames of `frameSize` shown stretched over a widget
/// of `widgetSize`. Edges with an end behind a perspective eye's plane are left out.
CropOverlay cropOverlay(const Camera& camera, const CropBox& box, QSize frameSize,
                        QSize widgetSize);

/// The grabbable handle nearest `position` within kHandleRadius (a front one before a back one
/// as near), or -1.
int cropHandleAt(const CropOverlay& overlay, QPointF position);

/// The face's position after the mouse moved `moved` widget pixels from where the drag began:
/// the motion projected on the handle's screen direction, in world units, from `start`.
double draggedFaceValue(const CropOverlay::Handle& handle, double start, QPointF moved);

/// The resize cursor closest to the handle's screen direction.
Qt::CursorShape resizeCursor(const CropOverlay::Handle& handle);

}  // namespace voxplore::widgets
