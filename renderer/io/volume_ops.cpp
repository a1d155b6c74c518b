#include "io/volume_ops.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <vector>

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

}  // namespace voxplore
