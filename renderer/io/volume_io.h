// Opening any supported volume file with one call: the format is chosen by the file's
// extension and checked against its magic bytes.
#pragma once

#include <optional>
#include <string>

#include "core/volume.h"
#include "io/raw.h"
#include "io/volume_header.h"

namespace voxplore {

struct LoadOptions {
  std::optional<RawDescriptor> raw;  ///< headerless raw files
  std::string dataset;               ///< HDF5: the dataset's path; VTK: the array's name
  std::string series;                ///< DICOM: the series' SeriesInstanceUID or 1-based index
  std::optional<glm::dvec3> origin;  ///< overrides the file's origin
  Progress progress;
};

/// The path of the built-in sample volume (builtinSampleVolume()): loadVolume and sessions
/// accept it like a file name.
inline constexpr const char* kBuiltinSamplePath = "builtin:sample";

enum class VolumeFormat {
  Raw,
  Nrrd,
  Nifti,
  Hdf5,
  TiffStack,
  VtkLegacy,
  VtkImageData,
  MetaImage,
  Dicom
};
const char* volumeFormatName(VolumeFormat f);

/// The format a path would be read as; throws Error naming the file when none fits.
VolumeFormat detectVolumeFormat(const std::string& path, bool rawGiven);

/// Reads any supported volume: NRRD, NIfTI-1, HDF5, VTK, MetaImage, DICOM (a folder, DICOMDIR or
/// one file of a series), TIFF stack or folder of slices, raw with a descriptor. Throws Error with
/// one sentence naming the file.
Volume loadVolume(const std::string& path, const LoadOptions& options = {});
/// The file's header only: format, dims, types, spacing, memory needed; validated as loadVolume
/// validates headers, without reading voxels (the origin option is not applied).
VolumeHeader probeVolume(const std::string& path, const LoadOptions& options = {});

/// File name patterns of the supported formats, for file dialogs and the dataset browser.
std::vector<std::string> supportedVolumeExtensions();

}  // namespace voxplore
