// Shared by the DICOM reader's parts: one file's header (dicom_header.cpp), the series a path
// holds (dicom_scan.cpp), their geometry (dicom_geometry.cpp) and their voxels
// (dicom_pixels.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/volume.h"

namespace voxplore::dicom {

/// Where one frame lies: ImagePositionPatient and ImageOrientationPatient (row then column
/// direction cosines), from the file's top level or, in an enhanced multi-frame object, from the
/// frame's functional groups.
struct FramePlane {
  std::optional<glm::dvec3> position;
  std::optional<std::array<double, 6>> orientation;
  std::optional<std::array<double, 2>> pixelSpacing;  ///< row spacing, column spacing (mm)
  /// ImagerPixelSpacing (0018,1164): the spacing at the detector, which projection images
  /// (X-ray, some secondary captures) give instead of PixelSpacing.
  std::optional<std::array<double, 2>> imagerPixelSpacing;
  double slope = 1.0;
  double intercept = 0.0;
};

/// What one file's header says, read without its pixel data.
struct FileHeader {
  std::string path;
  std::string what;  ///< the file's name, for messages
  std::string sopClass;
  std::string seriesUid;
  std::string studyUid;
  std::string sopInstanceUid;  ///< the image's own UID: two files of one UID are one image
  std::string patientName;     ///< identifying: shown by `info` only
  std::string patientId;       ///< identifying: shown by `info` only
  std::string studyDescription;
  std::string seriesDescription;
  std::string modality;
  std::string transferSyntax;  ///< the transfer syntax UID
  std::string photometric;
  int seriesNumber = 0;
  int instanceNumber = 0;
  /// TemporalPositionIdentifier (0020,0100): the time step the file belongs to, when given.
  std::optional<int> temporalPosition;
  std::int64_t rows = 0;
  std::int64_t columns = 0;
  std::int64_t frames = 1;
  int samplesPerPixel = 1;
  int bitsAllocated = 0;
  int bitsStored = 0;
  int highBit = 0;
  int pixelRepresentation = 0;  ///< 0 unsigned, 1 two's complement
  bool hasPixelData = false;
  std::vector<FramePlane> planes;  ///< one per frame
};

/// True when the transfer syntax UID is one of the encapsulated (compressed) ones, or deflate.
bool isCompressedSyntax(const std::string& uid);
/// A readable name of a transfer syntax UID ("explicit VR little endian", "JPEG 2000", ...).
std::string syntaxName(const std::string& uid);

/// Reads one file's header up to its pixel data; checks the image fields every reader needs
/// (rows, columns, frames, bits, samples) and throws Error naming the file and the field.
/// A DICOM file that holds no image (a DICOMDIR, a report) has hasPixelData = false and rows 0.
FileHeader readFileHeader(const std::string& path);
/// Checks the files in one forked child before their headers are read one by one: a fork per
/// file costs more than reading a slice (checkFilesInChild).
void checkFiles(const std::vector<std::string>& paths);

/// True when the file starts with a 128-byte preamble and "DICM".
bool hasDicomMagic(const std::string& path);

/// The files of one series, as found (before ordering).
struct SeriesFiles {
  std::string uid;
  std::vector<FileHeader> files;
  std::vector<std::string> notes;  ///< what the grouping left out (copies of one image)
};

/// The image series a path holds: a folder (searched a few levels deep), a DICOMDIR, or one file
/// (with the files of its series beside it). Series are in SeriesNumber order, then by UID.
/// Throws Error naming the path when it holds no DICOM image.
std::vector<SeriesFiles> scanSeries(const std::string& path);

/// A series' time steps (dicom_time.cpp), each the files of one step in step order: by
/// TemporalPositionIdentifier (0020,0100) when the files carry it, else, when every position
/// repeats N times (4D CT and MR without that tag), the k-th file of each position (by
/// InstanceNumber, then name) in step k. One step for a series of neither. Throws Error with one
/// sentence when only some files carry the identifier.
std::vector<SeriesFiles> temporalSteps(const SeriesFiles& series, const std::string& what);

/// One slice of the volume: a frame of a file.
struct Slice {
  const FileHeader* file = nullptr;
  std::int64_t frame = 0;
  double slope = 1.0;
  double intercept = 0.0;
};

/// A series' grid: slices in order along the normal, dims, spacing, origin (ImagePositionPatient
/// of the first slice), direction (columns: row direction, column direction, normal; LPS).
struct Geometry {
  std::vector<Slice> slices;
  Dims dims{0, 0, 0};
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major
  std::vector<std::string> notes;                              ///< warnings that do not refuse
};

/// Orders the series' slices by position along the normal and checks that they make one regular
/// grid: same size and orientation, no gantry tilt, no missing slice, even spacing. Throws Error
/// with one sentence naming the series (`what`) and the problem.
Geometry seriesGeometry(const SeriesFiles& series, const std::string& what);

/// "axial", "coronal", "sagittal" or "oblique" for a direction matrix.
std::string orientationName(const std::array<double, 9>& direction);

/// How the series' stored values map to data units: the voxel type kept and whether a rescale
/// is applied.
struct ValueMapping {
  std::string fileType;  ///< e.g. "int16", "uint16 (12 bits)"
  VoxelType storedAs = VoxelType::UInt16;
};
ValueMapping valueMapping(const Geometry& g);

/// Decodes every slice (GDCM decompresses), applies RescaleSlope/Intercept and returns the
/// volume in index order (not yet flipped or finalized).
Volume decodeSeries(const Geometry& g, const std::string& what, const Progress& progress);

}  // namespace voxplore::dicom
