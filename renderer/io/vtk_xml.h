// The XML ImageData reader's parts (io/vtk.h): the layout the XML declares, read with expat
// (vtk_xml.cpp), and the decoding of one DataArray's values (vtk_xml_data.cpp).
#pragma once

#include <glm/mat3x3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/volume.h"
#include "io/file_util.h"
#include "io/vtk.h"

namespace voxplore {

struct VtiArray {
  VtkArray info;
  std::optional<FileType> type;  ///< none: a type Voxplore does not read
  std::string format;            ///< "ascii", "binary" or "appended"
  std::uint64_t offset = 0;      ///< appended: from the byte after the '_'
  std::string text;              ///< inline data of the array to read (load only)
};

struct VtiLayout {
  std::string path, what;
  bool bigEndian = false, uint64Header = false, zlib = false;
  Dims dims{0, 0, 0};
  glm::dvec3 spacing{1.0}, origin{0.0};
  glm::dmat3 axes{1.0};  ///< Direction (row-major in the file): column a is axis a's direction
  std::vector<VtiArray> arrays;
  std::optional<std::size_t> chosen;
  bool appended = false, appendedBase64 = false;
  std::uint64_t appendedStart = 0;  ///< the byte after AppendedData's '_'
};

/// Parses and checks the XML up to the appended data; keeps the chosen array's inline text
/// when `keepText`.
VtiLayout parseVti(const std::string& path, const std::string& array, bool keepText);

/// Decodes the chosen array into a volume (sizes checked against the extent before decoding).
Volume readVtiArray(const VtiLayout& l, const Progress& progress);

}  // namespace voxplore
