#include "io/volume_ops.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <vector>

#include "core/error.h"

namespace voxplore {

void flipAxis(Volume& volume, int axis) {
  const Dims d = volume.dims();
  const std::size_t vs = voxelSize(volume.type());
  std::uint8_t* data = volume.data();
  const std::int64_t nx = d[0], ny = d[1], nz = d[2];
  if (axis == 0) {
    tbb::parallel_for(std::int64_t{0}, ny * nz, [&](std::int64_t row) {
      std::uint8_t* r = data + static_cast<std::size_t>(row * nx) * vs;
      for (std::int64_t a = 0, b = nx - 1; a < b; ++a, --b)
        std::swap_ranges(r + a * vs, r + (a + 1) * vs, r + b * vs);
    });
  } else if (axis == 1) {
    const std::size_t rowBytes = static_cast<std::size_t>(nx) * vs;
    tbb::parallel_for(std::int64_t{0}, nz, [&](std::int64_t z) {
      std::uint8_t* slice = data + static_cast<std::size_t>(z * ny) * rowBytes;
      for (std::int64_t a = 0, b = ny - 1; a < b; ++a, --b)
        std::swap_ranges(slice + a * rowBytes, slice + (a + 1) * rowBytes, slice + b * rowBytes);
    });
  } else {
    const std::size_t sliceBytes = static_cast<std::size_t>(nx * ny) * vs;
    tbb::parallel_for(std::int64_t{0}, nz / 2, [&](std::int64_t a) {
      const std::int64_t b = nz - 1 - a;
      std::swap_ranges(data + a * sliceBytes, data + (a + 1) * sliceBytes, data + b * sliceBytes);
    });
  }
  const bool flipped[3] = {axis == 0, axis == 1, axis == 2};
  volume.setOrigin(originAfterFlips(volume.origin(), d, volume.spacing(), flipped));
}

glm::dvec3 originAfterFlips(glm::dvec3 origin, const Dims& dims, glm::dvec3 spacing,
                            const bool flipped[3]) {
  for (int a = 0; a < 3; ++a)
    if (flipped[a]) origin[a] -= double(dims[static_cast<std::size_t>(a)] - 1) * spacing[a];
  return origin;
}

Orientation orientationOf(const glm::dmat3& axes, glm::dvec3 t, const Dims& dims,
                          glm::dvec3 spacing, const std::string& what) {
  glm::dmat3 d;
  for (int a = 0; a < 3; ++a) {
    const double n = glm::length(axes[a]);
    if (!std::isfinite(n) || !(n > 0))
      fail(what, ": the direction of axis ", a + 1, " is zero or not finite");
    d[a] = axes[a] / n;
  }
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      if (std::abs(glm::dot(d[a], d[b])) > 1e-3)
        fail(what, ": axes ", a + 1, " and ", b + 1, " are not perpendicular (a sheared grid, ",
             std::acos(std::clamp(glm::dot(d[a], d[b]), -1.0, 1.0)) * 180.0 / 3.141592653589793,
             " degrees apart); Voxplore opens only rotated grids");
  Orientation o;
  // Each axis towards the positive side of the world axis it is closest to.
  std::array<double, 3> dominance{};
  for (int a = 0; a < 3; ++a) {
    int w = 0;
    for (int c = 1; c < 3; ++c)
      if (std::abs(d[a][c]) > std::abs(d[a][w])) w = c;
    o.flip[a] = d[a][w] < 0;
    dominance[a] = std::abs(d[a][w]);
  }
  auto flipped = [&](int a) { return o.flip[a] ? -d[a] : d[a]; };
  if (glm::determinant(glm::dmat3(flipped(0), flipped(1), flipped(2))) < 0) {
    // A reflection is left: keep the reversed axis least aligned with a world axis as it is in
    // the file (an already rotated grid stays so), or else reverse the least aligned axis.
    int a = -1;
    for (int c = 0; c < 3; ++c)
      if (o.flip[c] && (a < 0 || dominance[c] < dominance[a])) a = c;
    if (a < 0)
      for (int c = 0; c < 3; ++c)
        if (a < 0 || dominance[c] < dominance[a]) a = c;
    o.flip[a] = !o.flip[a];
  }
  glm::dmat3 r(flipped(0), flipped(1), flipped(2));
  // The nearest rotation (polar decomposition by Newton's iteration, exact to rounding here).
  for (int it = 0; it < 4; ++it) r = 0.5 * (r + glm::transpose(glm::inverse(r)));
  bool aligned = true;
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c)
      if (std::abs(r[a][c] - (a == c ? 1.0 : 0.0)) > 1e-6) aligned = false;
  o.direction = aligned ? glm::dmat3(1.0) : r;
  // Voxel 0 after the flips: the far end of each reversed axis (along the world axis itself when
  // the grid is axis-aligned, so that such files are placed exactly as before).
  o.origin = t;
  for (int a = 0; a < 3; ++a) {
    if (!o.flip[a]) continue;
    const double length = double(dims[static_cast<std::size_t>(a)] - 1) * spacing[a];
    if (aligned)
      o.origin[a] -= length;
    else
      o.origin += d[a] * length;
  }
  return o;
}

void applyOrientation(Volume& volume, const Orientation& orientation) {
  for (int a = 0; a < 3; ++a)
    if (orientation.flip[a]) flipAxis(volume, a);
  volume.setOrigin(orientation.origin);
  volume.setDirection(orientation.direction);
}

}  // namespace voxplore
