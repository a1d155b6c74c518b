// Small valid volume files of every format the program reads, written by the same writers a
// user's tools would use (NRRD, NIfTI and MetaImage bytes by hand, HDF5 through its C API, TIFF
// through OpenImageIO). The fuzz targets' seed corpora and the generated malformed-file corpus
// start from these.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace voxplore::test {

struct SampleFile {
  std::string name;   ///< file name; the extension picks the reader
  std::string bytes;  ///< the whole file
  std::string raw;    ///< raw descriptor for headerless files, else empty
  /// Byte offsets of the header's fields (each field's first byte), for targeted mutations.
  std::vector<std::size_t> fields;
  std::size_t headerBytes = 0;  ///< where the voxel data starts (0 when not known)
};

/// Writes the samples into `scratch` (for the formats whose writers need a file) and returns
/// them: NRRD raw/gzip/float with spacings and directions, NIfTI-1 .nii and .nii.gz, HDF5
/// contiguous and chunked+deflate, multi-page TIFF uint8/uint16 and an OME-TIFF, VTK legacy binary
/// and ASCII, VTK ImageData appended raw and base64 with zlib, inline base64 and ascii, MetaImage
/// .mha big-endian, zlib-compressed and float64, a raw file, NetCDF classic, 64-bit offset (a
/// packed 4D series) and NetCDF-4 (deflate, chunked).
std::vector<SampleFile> sampleFiles(const std::filesystem::path& scratch);

/// Writes an OME-TIFF of `channels` channels (DimensionOrder XYCZT) of 5 x 4 x 3 uint16 voxels:
/// channel c's voxels are 1000 c + 100 z + the pixel's index.
void writeChannelTiff(const std::string& path, int channels);

/// Gzip-compresses bytes (a .gz member).
std::string gzipBytes(const std::string& bytes);

}  // namespace voxplore::test
