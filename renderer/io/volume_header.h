// What a volume file declares, read from its header only: for the dataset browser and `info`
// on files too large to load at once.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "core/volume.h"

namespace voxplore {

struct VolumeHeader {
  std::string format;  ///< "NRRD", "NIfTI-1", "HDF5", "TIFF stack", "raw"
  Dims dims{0, 0, 0};
  std::string fileType;                   ///< the file's scalar type, e.g. "uint8", "float64"
  VoxelType storedAs = VoxelType::UInt8;  ///< what Voxplore keeps in memory
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  bool compressed = false;

  /// The voxels in memory; throws Error naming the format when the size overflows.
  std::uint64_t memoryBytes() const {
    return checkedVolumeBytes(dims, voxelSize(storedAs), format);
  }
};

}  // namespace voxplore
