// Setting up a packet's rays: the rendering model's pixel rays (core/camera.h: pixelRay) met
// with the volume's box (intersectBox) and rebased to voxel-index space, one row of eight pixels
// at a time. The scalar version is the definition; the SIMD one (Highway, double precision)
// performs the same operations in the same order, so the two agree bit for bit (tested), and
// the fast renderer's rays are the reference renderer's.
#pragma once

#include <cstdint>

#include "core/camera.h"

namespace voxplore {

inline constexpr int kRowRays = 8;  ///< one row of an 8x8 packet

struct RaySetupParams {
  Camera camera;
  CameraFrame frame;
  int width = 1, height = 1;
  double boxMin[3] = {0, 0, 0}, boxMax[3] = {0, 0, 0};
  double origin[3] = {0, 0, 0};      ///< the volume's, where index space starts
  double invSpacing[3] = {1, 1, 1};  ///< 1 / spacing
};

/// The rays of pixels (x0 + i, y), i < kRowRays (pixels past the image's width are computed
/// like the others). Where hit[i] is 0 the ray misses the box or meets it only behind its
/// start, and the other fields of lane i are unspecified.
struct RayRow {
  alignas(64) double t0[kRowRays], t1[kRowRays];  ///< the box interval, t0 >= 0
  alignas(64) double eye[3][kRowRays];            ///< ray origin in index space
  alignas(64) double invDir[3][kRowRays];         ///< 1 / index-space direction
  alignas(64) float o[3][kRowRays];               ///< index-space point at t0
  alignas(64) float dir[3][kRowRays];             ///< index-space direction
  alignas(64) float w[3][kRowRays];               ///< world direction (unit length)
  alignas(64) float inv[3][kRowRays];             ///< 1 / dir in single precision
  alignas(64) float len[kRowRays];                ///< t1 - t0
  alignas(64) std::int32_t hit[kRowRays];
};

using RaySetupFn = void (*)(const RaySetupParams& s, int x0, int y, RayRow* row);

void raySetupScalar(const RaySetupParams& s, int x0, int y, RayRow* row);
RaySetupFn raySetupSimd();  ///< the best compiled target the CPU supports (forceSimdTarget applies)

}  // namespace voxplore
