// Shared by the MetaImage reader's two halves: the header's fields (metaimage_header.cpp) and
// where their voxels are (metaimage.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <glm/mat3x3.hpp>
#include <map>
#include <string>
#include <vector>

#include "io/file_util.h"

namespace voxplore::metaimage {

/// The header's 'Key = Value' lines up to ElementDataFile, and what follows it.
struct HeaderText {
  std::map<std::string, std::string> values;  ///< by key, as spelt in the file
  std::uint64_t dataOffset = 0;               ///< the first byte after the ElementDataFile line
};

/// Everything the header says about the voxels and their place in the world.
struct Layout {
  std::string what;                 ///< the header's file name, for messages
  FileType type{};                  ///< the file's scalar type
  std::string typeName;             ///< ElementType as written, e.g. MET_SHORT
  int ndims = 3;                    ///< NDims (2, 3, or 4 with a fourth size of 1)
  std::vector<std::int64_t> sizes;  ///< DimSize, NDims values
  Dims dims{0, 0, 0};               ///< the volume's dims (depth 1 for 2D)
  bool compressed = false;          ///< CompressedData: zlib streams
  bool swap = false;                ///< big-endian data of more than one byte
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  glm::dmat3 axes{1.0};              ///< TransformMatrix: column a is index axis a's direction
  bool anatomical = false;           ///< AnatomicalOrientation given: world coordinates are LPS
  std::int64_t headerSize = 0;       ///< HeaderSize: 0 none, -1 data at the end of the file
  std::uint64_t compressedSize = 0;  ///< CompressedDataSize, 0 when not given
  std::string dataFile;              ///< ElementDataFile as written
};

/// Reads the header's lines up to ElementDataFile (at most 1 MB); refuses anything that is not
/// 'Key = Value', a known key spelt in another case, and a key given twice.
HeaderText readHeaderText(const File& file, const std::string& what);

/// Checks every field and fills the layout (the data files are located afterwards).
Layout parseLayout(const HeaderText& header, const std::string& what);

}  // namespace voxplore::metaimage
