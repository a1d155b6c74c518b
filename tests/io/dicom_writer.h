// DICOM files for the tests, written by GDCM's own writer: single-frame slices of a series (any
// pixel type, position, orientation, rescale; fields left out or spoilt on purpose), enhanced
// multi-frame objects, the compressed transfer syntaxes GDCM encodes, and DICOMDIRs.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

namespace voxplore::test {

struct DicomSpec {
  int columns = 5;
  int rows = 4;
  int bitsAllocated = 16;
  int bitsStored = 0;  ///< 0: bitsAllocated
  bool isSigned = true;
  /// Stored values, columns * rows * frames of them (x fastest, then y, then frame).
  std::vector<std::int32_t> values;
  int frames = 1;  ///< > 1: an enhanced CT multi-frame object with per-frame positions
  std::optional<glm::dvec3> position = glm::dvec3(0.0);
  /// Enhanced multi-frame: the position of each frame (in the order the frames are stored).
  std::vector<glm::dvec3> framePositions;
  std::optional<std::array<double, 6>> orientation = std::array<double, 6>{1, 0, 0, 0, 1, 0};
  /// As written: (row spacing, column spacing), or any text (for malformed values).
  std::optional<std::string> pixelSpacing = "0.7\\0.5";
  std::optional<std::string> imagerPixelSpacing;  ///< ImagerPixelSpacing (0018,1164), as written
  std::optional<double> slope;
  std::optional<double> intercept;
  std::string sliceThickness = "9";  ///< deliberately not the spacing of the positions
  std::string seriesUid = "1.2.826.0.1.3680043.2.1125.1.1";
  std::string studyUid = "1.2.826.0.1.3680043.2.1125.2.1";
  std::string patientName = "Doe^Jane";
  std::string patientId = "PID-0042";
  std::string modality = "CT";
  std::string seriesDescription = "test series";
  int seriesNumber = 1;
  int instanceNumber = 1;
  std::optional<int> temporalPosition;   ///< TemporalPositionIdentifier (0020,0100)
  std::optional<int> temporalPositions;  ///< NumberOfTemporalPositions (0020,0105)
  std::string photometric = "MONOCHROME2";
  std::string rowsText;          ///< when not empty: Rows written as this number instead
  std::string columnsText;       ///< when not empty: Columns written as this number instead
  std::string framesText;        ///< when not empty: NumberOfFrames written as this text
  int bitsAllocatedWritten = 0;  ///< when not 0: BitsAllocated written as this instead
  std::size_t truncateBy = 0;    ///< bytes cut from the end of the pixel data
};

/// Writes one file (explicit VR little endian) with GDCM's writer; throws std::runtime_error
/// when GDCM refuses.
void writeDicom(const std::string& path, const DicomSpec& spec);

/// Rewrites a file in another transfer syntax (its UID), through gdcm::ImageChangeTransferSyntax.
void recompressDicom(const std::string& path, const std::string& transferSyntaxUid);

/// Writes a DICOMDIR listing the files (paths relative to `root`, in DICOM file-ID form).
void writeDicomdir(const std::string& root, const std::vector<std::string>& relativeFiles);

/// A series of `slices` files in `dir` along the orientation's normal, `dz` apart from
/// `origin`, stored values v(i, j, k) = base + i + 10 j + 100 k; the files are named in a
/// shuffled order and their InstanceNumbers disagree with the positions. Returns the paths in
/// position order.
std::vector<std::string> writeDicomSeries(const std::string& dir, DicomSpec spec, int slices,
                                          double dz, glm::dvec3 origin, int base = 0,
                                          const std::string& prefix = "IM");

/// The stored value writeDicomSeries writes at (i, j, k).
inline std::int32_t seriesValue(int base, int i, int j, int k) {
  return base + i + 10 * j + 100 * k;
}

}  // namespace voxplore::test
