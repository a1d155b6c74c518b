// DICOM series through GDCM: a folder (searched a few levels deep), a DICOMDIR, or any one file
// of a series. Slices are ordered by ImagePositionPatient along the slice normal; spacing comes
// from the positions along it and from PixelSpacing; RescaleSlope/Intercept map stored values to
// data units (Hounsfield units for CT), kept as uint8/int16/uint16 where the mapping allows, else
// float32. Every transfer syntax GDCM decodes (JPEG lossless, JPEG-LS, JPEG 2000, RLE, ...) and
// enhanced multi-frame objects (per-frame positions in the functional groups) are read. Uneven
// spacing, missing slices, mixed sizes or orientations and gantry tilt are refused with one
// sentence. A series with temporal positions (TemporalPositionIdentifier, or each position
// repeated, as 4D CT and MR give) is a time series whose steps are read one at a time. The
// orientation is applied (docs/rendering-model.md, section 1): axes flipped so that
// spacing stays positive and the rest a rotation of the volume, in LPS patient axes.
//
// Identifying tags (the patient's name and ID) appear only in DicomSeries, for `voxplore info`
// and the dataset browser: never in a volume's notes, an error message or a session.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// One image series a path holds, for listing.
struct DicomSeries {
  int index = 0;  ///< 1-based, the order listDicomSeries gives
  std::string uid;
  std::string patientName;  ///< identifying: show in `info` and the browser only
  std::string patientId;    ///< identifying: show in `info` and the browser only
  std::string study;        ///< StudyDescription
  std::string description;  ///< SeriesDescription
  std::string modality;
  int number = 0;  ///< SeriesNumber
  std::int64_t files = 0;
  std::int64_t slices = 0;    ///< frames of all files (of all time steps)
  std::size_t timeSteps = 1;  ///< temporal positions (TemporalPositionIdentifier or repeats)
  Dims dims{0, 0, 0};
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< row-major, LPS
  std::string orientation;                                     ///< "axial", "oblique (...)", ...
  std::string transferSyntax;                                  ///< readable name
  std::string fileType;                                        ///< e.g. "int16"
  VoxelType storedAs = VoxelType::Int16;
  std::string problem;  ///< why the series cannot be read as a volume; empty when it can
};

/// True when the file starts with the DICOM preamble and "DICM", or is named DICOMDIR.
bool isDicomFile(const std::string& path);
/// True when the folder holds a DICOMDIR, or a file with the DICM magic or a .dcm name a few
/// levels deep.
bool isDicomFolder(const std::string& path);

/// The image series of a folder, DICOMDIR or file; throws Error when there is none.
std::vector<DicomSeries> listDicomSeries(const std::string& path);

/// Reads one series: `series` is its SeriesInstanceUID or 1-based index, and may be empty when
/// the path holds one series only; of a series with temporal positions, step `time` (ordered by
/// TemporalPositionIdentifier, or by the repeats of each slice position). Throws Error with one
/// sentence naming the file and the field, also when the steps' grids differ.
Volume readDicom(const std::string& path, const std::string& series, const Progress& progress = {},
                 std::size_t time = 0);
/// The SeriesInstanceUID of the series `series` names (a UID or a 1-based index), with
/// readDicom's choice and its errors: what a session keeps.
std::string dicomSeriesUid(const std::string& path, const std::string& series);

/// The series' header (with its time steps), with readDicom's checks, without decoding pixels.
VolumeHeader probeDicom(const std::string& path, const std::string& series);

}  // namespace voxplore
