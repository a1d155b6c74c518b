// The camera edits of the desktop application's view, as plain functions of the camera: orbit
// about the focal point (z up, stopping short of the poles), pan in the view plane, zoom.
#pragma once

#include "core/camera.h"

namespace voxplore::app {

/// Rotates the eye about the focal point: `dAzimuthDeg` about world z, `dElevationDeg` about the
/// camera's right axis (refused within about 5.7 degrees of the poles, so up never becomes the
/// view direction).
Camera orbitCamera(const Camera& camera, double dAzimuthDeg, double dElevationDeg);
/// Moves eye and focal point together by (dx, dy) view heights along the camera's right and up.
Camera panCamera(const Camera& camera, double dx, double dy);
/// Scales the distance to the focal point (perspective) or the view height (orthographic);
/// factor < 1 moves closer.
Camera zoomCamera(const Camera& camera, double factor);
/// The world height of the view at the focal point.
double viewHeight(const Camera& camera);

}  // namespace voxplore::app
