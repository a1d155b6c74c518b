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
  std::string dataset;  ///< HDF5: the dataset's path; VTK: the array's name; NetCDF: the variable
  std::string series;   ///< DICOM: the series' SeriesInstanceUID or 1-based index
  std::optional<glm::dvec3> origin;  ///< overrides the file's origin
  /// The time step of a file with several (4D NRRD, NIfTI, HDF5, NetCDF, a series of numbered
  /// files); none: step 0 of a 4D file, the file itself of a numbered series.
  std::optional<std::size_t> time;
  std::optional<std::size_t> channel;  ///< a multi-channel TIFF stack's channel (default 0)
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
  Netcdf,
  Dicom
};
const char* volumeFormatName(VolumeFormat f);

/// The format a path would be read as; throws Error naming the file when none fits.
VolumeFormat detectVolumeFormat(const std::string& path, bool rawGiven);

/// Reads any supported volume: NRRD, NIfTI-1, HDF5, VTK, MetaImage, NetCDF, DICOM (a folder,
/// DICOMDIR or one file of a series), TIFF stack or folder of slices, raw with a descriptor.
/// Throws Error with one sentence naming the file.
/// Time series (io/time_series.h): options.time chooses the step of a 4D file or of the series
/// of numbered files a file (or folder) belongs to; without it a numbered file reads itself and
/// a folder or 4D file its step 0. A step whose dims, type or spacing differ from step 0's is
/// refused with one sentence naming its file.
Volume loadVolume(const std::string& path, const LoadOptions& options = {});
/// The file's header only: format, dims, types, spacing, memory needed; validated as loadVolume
/// validates headers, without reading voxels (the origin option is not applied).
VolumeHeader probeVolume(const std::string& path, const LoadOptions& options = {});

/// loadVolume and probeVolume of the file alone, never grouped with numbered files beside it
/// into a series (io/time_series.h): for the series machinery itself.
Volume loadVolumeFile(const std::string& path, const LoadOptions& options = {});
VolumeHeader probeVolumeFile(const std::string& path, const LoadOptions& options = {});

/// File name patterns of the supported formats, for file dialogs and the dataset browser.
std::vector<std::string> supportedVolumeExtensions();

}  // namespace voxplore
