// The camera edits of the desktop application's view, as plain functions of the camera: orbit
// about the focal point (z up, stopping short of the poles), pan in the view plane, zoom.
#pragma once

#include "core/camera.h"

namespace voxplore::app {

/// Rotates the eye about the focal point: `dAzimuthDeg` about `worldUp` (world z, given in the
/// volume's frame for an oriented volume), `dElevationDeg` about the
/// camera's right axis (refused within about 5.7 degrees of the poles, so up never becomes the
/// view direction).
Camera orbitCamera(const Camera& camera, double dAzimuthDeg, double dElevationDeg,
                   glm::dvec3 worldUp = {0, 0, 1});
/// Moves eye and focal point together by (dx, dy) view heights along the camera's right and up.
Camera panCamera(const Camera& camera, double dx, double dy);
/// Scales the distance to the focal point (perspective) or the view height (orthographic);
/// factor < 1 moves closer.
Camera zoomCamera(const Camera& camera, double factor);
/// The world height of the view at the focal point.
double viewHeight(const Camera& camera);
/// The camera looking along `forward` (any length) at the box's centre with `up` (made
/// perpendicular to forward), at the distance (perspective) or view height (orthographic) that
/// shows the whole box, as fitCamera does; projection and field of view stay the camera's.
Camera fitCameraAlong(const Camera& camera, glm::dvec3 forward, glm::dvec3 up, glm::dvec3 boxMin,
                      glm::dvec3 boxMax, double aspect);
/// Fits the box keeping the camera's direction and up (fitCameraAlong).
Camera fitCameraToBox(const Camera& camera, glm::dvec3 boxMin, glm::dvec3 boxMax, double aspect);

}  // namespace voxplore::app
