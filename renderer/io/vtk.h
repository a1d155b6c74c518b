// VTK image data, the files ParaView users keep: legacy `.vtk` files with DATASET
// STRUCTURED_POINTS (ASCII, or BINARY big-endian as VTK writes it) and XML ImageData `.vti`
// files (inline ascii and base64 DataArrays, appended raw or base64 data, uncompressed or
// vtkZLibDataCompressor blocks, UInt32 and UInt64 headers, either byte order).
//
// One scalar array of one component on the points is read: the one named by `array` (the
// --dataset option), else the file's active scalars (XML: PointData Scalars), else the first.
#pragma once

#include <string>
#include <vector>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// One data array a VTK file declares.
struct VtkArray {
  std::string name;
  std::string type;  ///< the file's type name ("float", "UInt16")
  int components = 1;
  bool onPoints = true;  ///< POINT_DATA / PointData (else cells)
};

/// What `voxplore info` says of a VTK file beyond the header.
struct VtkDescription {
  VolumeHeader header;
  std::string encoding;  ///< "binary, big-endian", "appended raw, zlib, UInt64 header, ..."
  std::vector<VtkArray> arrays;
  std::string array;  ///< the array read
};

/// True when the file starts with the legacy "# vtk DataFile Version" line.
bool isVtkLegacyFile(const std::string& path);
/// True when the file starts as an XML VTKFile of type ImageData.
bool isVtiFile(const std::string& path);

/// Reads a legacy STRUCTURED_POINTS file; validates every field before allocating; throws
/// Error with one sentence naming the file and the field.
Volume readVtkLegacy(const std::string& path, const std::string& array = {},
                     const Progress& progress = {});
/// The legacy file's header, encoding and arrays (the voxel data is skipped, not decoded).
VtkDescription describeVtkLegacy(const std::string& path, const std::string& array = {});

/// Reads an XML ImageData file as readVtkLegacy reads a legacy one.
Volume readVti(const std::string& path, const std::string& array = {},
               const Progress& progress = {});
/// The XML file's header, encoding and arrays (the voxel data is not decoded).
VtkDescription describeVti(const std::string& path, const std::string& array = {});

}  // namespace voxplore
