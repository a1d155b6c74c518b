// Writes MetaImage headers and voxel bytes for the tests, as ITK's MetaIO writes them, and the
// same voxels as a NRRD header for the NRRD reader to compare with.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace voxplore::test {

/// A MetaIO element type, its NRRD twin and its size in bytes.
struct MetaType {
  const char* met;
  const char* nrrd;
  int size;
  bool isFloat;
  bool isSigned;
};

inline const std::vector<MetaType>& metaTypes() {
  static const std::vector<MetaType> types = {
      {"MET_UCHAR", "uint8", 1, false, false},       {"MET_CHAR", "int8", 1, false, true},
      {"MET_USHORT", "uint16", 2, false, false},     {"MET_SHORT", "int16", 2, false, true},
      {"MET_UINT", "uint32", 4, false, false},       {"MET_INT", "int32", 4, false, true},
      {"MET_ULONG", "uint32", 4, false, false},      {"MET_LONG", "int32", 4, false, true},
      {"MET_ULONG_LONG", "uint64", 8, false, false}, {"MET_LONG_LONG", "int64", 8, false, true},
      {"MET_FLOAT", "float", 4, true, true},         {"MET_DOUBLE", "double", 8, true, true}};
  return types;
}

/// n voxels of the type with distinct values (negative ones for signed types, fractions for
/// floating point), in either byte order.
inline std::string typedRamp(const MetaType& t, std::size_t n, bool bigEndian) {
  std::string out(n * static_cast<std::size_t>(t.size), '\0');
  for (std::size_t i = 0; i < n; ++i) {
    const double v = t.isSigned ? double(i) * 7.0 - 60.0 : double(i) * 7.0 + 3.0;
    unsigned char b[8] = {};
    if (t.isFloat && t.size == 4) {
      const float f = static_cast<float>(v + 0.25);
      std::memcpy(b, &f, 4);
    } else if (t.isFloat) {
      const double d = v + 0.125;
      std::memcpy(b, &d, 8);
    } else {
      const auto x = static_cast<std::int64_t>(v);
      std::memcpy(b, &x, 8);  // little-endian host: the low bytes first
    }
    for (int k = 0; k < t.size; ++k)
      out[i * std::size_t(t.size) + std::size_t(k)] =
          static_cast<char>(b[bigEndian ? t.size - 1 - k : k]);
  }
  return out;
}

/// One zlib stream of the bytes (what MetaIO writes for CompressedData = True).
inline std::string zlibBytes(const std::string& bytes) {
  uLongf size = compressBound(static_cast<uLong>(bytes.size()));
  std::string out(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(out.data()), &size,
                reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uLong>(bytes.size()),
                6) != Z_OK)
    throw std::runtime_error("compress2 failed");
  out.resize(size);
  return out;
}

/// A MetaImage header as MetaIO writes it, ending with the ElementDataFile line.
inline std::string metaHeader(const std::string& type, const std::string& dimSize,
                              const std::string& dataFile, const std::string& extra = "",
                              int ndims = 3) {
  std::string h = "ObjectType = Image\nNDims = " + std::to_string(ndims) + "\n";
  h += "DimSize = " + dimSize + "\n";
  h += extra;
  h += "ElementType = " + type + "\n";
  h += "ElementDataFile = " + dataFile + "\n";
  return h;
}

}  // namespace voxplore::test
