#include "render/slice.h"

#include <algorithm>
#include <type_traits>
#include <utility>

namespace voxplore {

namespace {

/// The grey of `v` for window start `lo` and 255 / width `scale`: the one formula both the
/// slice loop and windowLevelGray use, so that they agree to the bit.
inline std::uint8_t grayOf(double v, double lo, double scale) {
  const double t = (v - lo) * scale;
  if (!(t > 0.0)) return 0;
  if (t >= 255.0) return 255;
  return static_cast<std::uint8_t>(t + 0.5);
}

/// The window's start and scale for width and level; a width of zero or less acts as a step.
std::pair<double, double> windowOf(double width, double level) {
  const double w = std::max(width, 1e-300);
  return {level - 0.5 * w, 255.0 / w};
}

}  // namespace

std::uint8_t windowLevelGray(double value, double width, double level) {
  const auto [lo, scale] = windowOf(width, level);
  return grayOf(value, lo, scale);
}

SliceShape sliceShape(const Volume& volume, int axis) {
  const Dims& d = volume.dims();
  SliceShape s;
  s.u = axis == 0 ? 1 : 0;
  s.v = axis == 2 ? 1 : 2;
  s.width = d[std::size_t(s.u)];
  s.height = d[std::size_t(s.v)];
  return s;
}

void sliceGray(const Volume& volume, int axis, std::int64_t index, double width, double level,
               std::uint8_t* out, std::ptrdiff_t rowBytes) {
  const Dims& d = volume.dims();
  const SliceShape s = sliceShape(volume, axis);
  if (volume.voxelCount() == 0) return;
  const std::int64_t stride[3] = {1, d[0], d[0] * d[1]};
  index = std::clamp<std::int64_t>(index, 0, d[std::size_t(axis)] - 1);
  const auto [lo, scale] = windowOf(width, level);
  const std::int64_t su = stride[s.u], sv = stride[s.v];
  const std::int64_t base = index * stride[axis];
  dispatchVoxelType(volume.type(), [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    const T* voxels = volume.as<T>();
    for (std::int64_t r = 0; r < s.height; ++r) {
      const T* p = voxels + base + (s.height - 1 - r) * sv;
      std::uint8_t* line = out + r * rowBytes;
      for (std::int64_t u = 0; u < s.width; ++u) line[u] = grayOf(double(p[u * su]), lo, scale);
    }
  });
}

}  // namespace voxplore
