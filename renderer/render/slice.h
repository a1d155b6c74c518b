// Axis-aligned slices of a volume as grey images through a window/level, or in the transfer
// function's colours, one pixel per voxel: the slice views' images (widgets/slice_view.h),
// Qt-free so the benchmark times them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/transfer_function.h"
#include "core/volume.h"

namespace voxplore {

/// The grey level (0 to 255) of `value` through window `width` centred on `level`: values at or
/// below level - width/2 are black, at or above level + width/2 white (a width of zero or less
/// acts as a step at the level).
std::uint8_t windowLevelGray(double value, double width, double level);

/// A slice across `axis` (0 x, 1 y, 2 z): its in-plane axes (x slice: y, z; y slice: x, z;
/// z slice: x, y) and size in voxels.
struct SliceShape {
  int u = 0, v = 0;  ///< the in-plane axes; v points up
  std::int64_t width = 0, height = 0;
};
SliceShape sliceShape(const Volume& volume, int axis);

/// Slice `index` (clamped into the volume) across `axis` through window/level into `out`, rows
/// `rowBytes` apart (at least the slice's width), row 0 the last voxel along v. A tight loop
/// per voxel type, no per-pixel calls.
void sliceGray(const Volume& volume, int axis, std::int64_t index, double width, double level,
               std::uint8_t* out, std::ptrdiff_t rowBytes);

/// The transfer function's colour of `value` as 0xffRRGGBB: each component of colorAt(value),
/// clamped to [0, 1], times 255 rounded to nearest (the display's rounding, widgets/display.h).
/// The opacity is not applied: a slice shows the colour alone, as medical viewers colour
/// slices through a lookup table.
std::uint32_t transferFunctionPixel(const TransferFunction& tf, double value);

/// Slice `index` (clamped) across `axis` in the transfer function's colours into `out`
/// (0xffRRGGBB pixels, rows `rowPixels` apart, row 0 the last voxel along v): each pixel
/// transferFunctionPixel of its voxel. Integer volumes with fewer distinct values than the slice
/// has voxels read a table of every value.
void sliceColor(const Volume& volume, int axis, std::int64_t index, const TransferFunction& tf,
                std::uint32_t* out, std::ptrdiff_t rowPixels);

}  // namespace voxplore
