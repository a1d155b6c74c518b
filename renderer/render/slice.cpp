#include "render/slice.h"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <utility>
#include <vector>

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
  // Plain variables, not a structured binding: clang 14 (the fuzz preset) cannot capture one.
  const std::pair<double, double> window = windowOf(width, level);
  const double lo = window.first, scale = window.second;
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

std::uint32_t transferFunctionPixel(const TransferFunction& tf, double value) {
  const glm::dvec3 c = tf.colorAt(value);
  const auto channel = [](double x) {
    if (!(x > 0.0)) return std::uint32_t(0);
    if (x >= 1.0) return std::uint32_t(255);
    return std::uint32_t(x * 255.0 + 0.5);
  };
  return 0xff000000u | channel(c.r) << 16 | channel(c.g) << 8 | channel(c.b);
}

void sliceColor(const Volume& volume, int axis, std::int64_t index, const TransferFunction& tf,
                std::uint32_t* out, std::ptrdiff_t rowPixels) {
  const Dims& d = volume.dims();
  const SliceShape s = sliceShape(volume, axis);
  if (volume.voxelCount() == 0) return;
  const std::int64_t stride[3] = {1, d[0], d[0] * d[1]};
  index = std::clamp<std::int64_t>(index, 0, d[std::size_t(axis)] - 1);
  const std::int64_t su = stride[s.u], sv = stride[s.v];
  const std::int64_t base = index * stride[axis];
  dispatchVoxelType(volume.type(), [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    const T* voxels = volume.as<T>();
    // A table of every value between the volume's extremes, when that is fewer lookups.
    std::vector<std::uint32_t> table;
    double lo = 0.0;
    if constexpr (std::is_integral_v<T>) {
      lo = std::floor(volume.minValue());
      const double n = std::floor(volume.maxValue()) - lo + 1.0;
      if (n >= 1.0 && n < double(s.width * s.height)) {
        table.resize(std::size_t(n));
        for (std::size_t i = 0; i < table.size(); ++i)
          table[i] = transferFunctionPixel(tf, lo + double(i));
      }
    }
    for (std::int64_t r = 0; r < s.height; ++r) {
      const T* p = voxels + base + (s.height - 1 - r) * sv;
      std::uint32_t* line = out + r * rowPixels;
      if (!table.empty()) {
        const auto first = std::int64_t(lo);
        for (std::int64_t u = 0; u < s.width; ++u)
          line[u] = table[std::size_t(std::int64_t(p[u * su]) - first)];
      } else {
        for (std::int64_t u = 0; u < s.width; ++u)
          line[u] = transferFunctionPixel(tf, double(p[u * su]));
      }
    }
  });
}

}  // namespace voxplore
