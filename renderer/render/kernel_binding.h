// The host side of the kernels: the MarchParams and RaySetupParams a frame hands them, from
// the volume, the frame's parameters and the transfer function's tables. The kernels read
// only these PODs; what they point at (voxels, tables) must outlive them.
#pragma once

#include <vector>

#include "core/camera.h"
#include "core/volume.h"
#include "kernels/march.h"
#include "kernels/ray_setup.h"
#include "render/frame.h"
#include "render/tf_tables.h"

namespace voxplore {

/// The kernels' read-only view of a volume (it must outlive the view).
MarchVolume marchVolumeOf(const Volume& volume);
/// Points the kernel parameters at the TF tables and the step table (kept alive by the caller)
/// and sets the lookup range and the gradient units (setGradientUnits).
void bindTables(MarchParams& p, const TfTables& tables, const std::vector<MarchStep>& step,
                const Volume& volume);
/// The factors the kernels multiply index-space differences by (invSpacing) and the unlit
/// floor in the same units, scaled so gradients stay within single precision for any data.
void setGradientUnits(MarchParams& p, const Volume& volume);
/// Every march parameter of a frame sampled with step dt (world units): the volume, the tables
/// (bindTables; `step` is stepTable(tables, dt)), early termination, pre-integration, lighting
/// (a fixed light's world direction from the camera) and the SIMD kernel's tuning for dt.
MarchParams marchParamsFor(const FrameParams& f, const Volume& volume, const TfTables& tables,
                           const std::vector<MarchStep>& step, float dt, const CameraFrame& camera);
/// The ray set-up kernel's parameters: the frame's camera and image, the volume's box, origin
/// and spacing.
RaySetupParams raySetupFor(const FrameParams& f, const Volume& volume, const CameraFrame& camera);

}  // namespace voxplore
