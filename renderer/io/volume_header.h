// What a volume file declares, read from its header only: for the dataset browser and `info`
// on files too large to load at once.
#pragma once

#include <array>
#include <cstdint>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/volume.h"

namespace voxplore {

struct VolumeHeader {
  std::string format;  ///< "NRRD", "NIfTI-1", "HDF5", "TIFF stack", "raw", "MetaImage", "NetCDF"
  Dims dims{0, 0, 0};
  std::string fileType;                   ///< the file's scalar type, e.g. "uint8", "float64"
  VoxelType storedAs = VoxelType::UInt8;  ///< what Voxplore keeps in memory
  glm::dvec3 spacing{1.0};
  /// The spacing's unit where only the reader knows it ("\u00b5m" for an OME-TIFF's physical
  /// sizes); spatialUnit reads the other formats' units from their headers.
  std::string unit;
  glm::dvec3 origin{0.0};
  bool compressed = false;
  /// Where the voxels are when the header names other files (MetaImage), e.g. "scan.raw".
  std::string dataFiles;
  /// The rotation the volume is placed with (Volume::direction, model section 1), after the
  /// axis flips that keep spacing positive: set only when it is not the identity.
  std::optional<glm::dmat3> direction;
  /// The patient axes the file's world coordinates are in, when it says.
  PatientAxes patientAxes = PatientAxes::None;
  /// Volumes over time: the steps of a 4D file or of a series of numbered files (1: a volume).
  std::size_t timeSteps = 1;
  /// The channels of a multi-channel stack (OME-TIFF), their names ("" when unnamed); empty
  /// for one channel. `channel` is the one read.
  std::vector<std::string> channels;
  std::size_t channel = 0;

  /// The voxels in memory; throws Error naming the format when the size overflows.
  std::uint64_t memoryBytes() const {
    return checkedVolumeBytes(dims, voxelSize(storedAs), format);
  }
};

}  // namespace voxplore
