// Headerless raw volumes: dims, type, endianness and spacing are given by the caller, as the
// descriptor string "256x256x108:int16le:0.957,0.957,1.5" (spacing optional).
#pragma once

#include <string>

#include "core/volume.h"
#include "io/file_util.h"

namespace voxplore {

/// What the caller says about a raw file.
struct RawDescriptor {
  Dims dims{0, 0, 0};
  FileType type = FileType::UInt8;
  bool bigEndian = false;
  glm::dvec3 spacing{1, 1, 1};
  std::uint64_t headerBytes = 0;  ///< bytes to skip at the start of the file
};

/// Parses "NXxNYxNZ:TYPE[:SX,SY,SZ]"; TYPE is uint8, int8, or int16/uint16/int32/uint32/
/// float32/float64 with suffix le or be (le when omitted). Throws Error naming the part.
RawDescriptor parseRawDescriptor(const std::string& text);
/// The descriptor's text form (type spelled with its endian suffix).
std::string rawTypeName(FileType type, bool bigEndian);
/// Parses a raw type name such as "int16le"; throws Error naming `what`.
void parseRawType(const std::string& name, const std::string& what, FileType* type,
                  bool* bigEndian);

/// Reads a raw file; the file must hold at least the declared bytes (checked before allocating).
Volume readRaw(const std::string& path, const RawDescriptor& descriptor,
               const Progress& progress = {});

}  // namespace voxplore
