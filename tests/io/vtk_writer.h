// Writes VTK image data for the tests as VTK itself writes it: legacy STRUCTURED_POINTS (ASCII,
// or BINARY big-endian) and XML ImageData (.vti) with inline ascii or base64 DataArrays, or
// appended raw or base64 data, uncompressed or in vtkZLibDataCompressor blocks, UInt32 or
// UInt64 headers, either byte order. Every option is open so that malformed files can be made.
#pragma once

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/volume.h"

namespace voxplore::test {

/// The ten scalar types of VTK files: legacy name (empty: none), XML name, NRRD name, size.
struct VtkType {
  const char* legacy;
  const char* xml;
  const char* nrrd;
  std::size_t size;
  bool isFloat, isSigned;
};
inline const std::vector<VtkType>& vtkTypes() {
  static const std::vector<VtkType> t = {{"unsigned_char", "UInt8", "uint8", 1, false, false},
                                         {"char", "Int8", "int8", 1, false, true},
                                         {"unsigned_short", "UInt16", "uint16", 2, false, false},
                                         {"short", "Int16", "int16", 2, false, true},
                                         {"unsigned_int", "UInt32", "uint32", 4, false, false},
                                         {"int", "Int32", "int32", 4, false, true},
                                         {"", "UInt64", "uint64", 8, false, false},
                                         {"", "Int64", "int64", 8, false, true},
                                         {"float", "Float32", "float", 4, true, true},
                                         {"double", "Float64", "double", 8, true, true}};
  return t;
}

/// One array: its values as little-endian bytes and as ASCII text (exact).
struct VtkArrayData {
  std::string name;
  VtkType type;
  std::string bytes;  ///< little-endian
  std::string ascii;  ///< the same values, space-separated, exact
  int components = 1;
};

/// n values of the type, a ramp over much of its range with fractions for the float types.
inline VtkArrayData vtkRamp(const std::string& name, const VtkType& t, std::size_t n,
                            int seed = 0) {
  VtkArrayData a{name, t, {}, {}, 1};
  std::ostringstream text;
  text.precision(17);
  for (std::size_t i = 0; i < n; ++i) {
    const long long k = static_cast<long long>(i * 37 + static_cast<std::size_t>(seed) * 11);
    std::uint8_t b[8] = {};
    if (t.isFloat) {
      const double d = double(k % 1000) * 0.37 - 100.0 / 3.0;
      if (t.size == 4) {
        const float f = static_cast<float>(d);
        std::memcpy(b, &f, 4);
        text.precision(9);
        text << f;
      } else {
        std::memcpy(b, &d, 8);
        text.precision(17);
        text << d;
      }
    } else {
      const int bits = static_cast<int>(t.size * 8);
      const unsigned long long mask = bits == 64 ? ~0ull : (1ull << bits) - 1;
      const unsigned long long u = (static_cast<unsigned long long>(k) * 2654435761ull) & mask;
      std::memcpy(b, &u, t.size);  // little-endian host
      if (t.isSigned) {
        long long s = static_cast<long long>(u);
        if (bits < 64 && (u >> (bits - 1))) s = static_cast<long long>(u) - (1ll << bits);
        text << s;
      } else {
        text << u;
      }
    }
    a.bytes.append(reinterpret_cast<const char*>(b), t.size);
    text << (i % 9 == 8 ? "\n" : " ");
  }
  a.ascii = text.str();
  return a;
}

inline std::string swapped(std::string bytes, std::size_t size) {
  for (std::size_t i = 0; i + size <= bytes.size(); i += size)
    std::reverse(bytes.begin() + static_cast<std::ptrdiff_t>(i),
                 bytes.begin() + static_cast<std::ptrdiff_t>(i + size));
  return bytes;
}

struct VtkGrid {
  Dims dims{5, 4, 3};
  double spacing[3] = {0.5, 0.75, 2.0};
  double origin[3] = {1, -2, 3};
};

inline std::string triple(const double v[3]) {
  std::ostringstream o;
  o.precision(17);
  o << v[0] << " " << v[1] << " " << v[2];
  return o.str();
}

/// A legacy file; binary data are big-endian, each array followed by a newline as VTK writes.
inline std::string vtkLegacyFile(const VtkGrid& g, const std::vector<VtkArrayData>& arrays,
                                 bool binary, const std::string& cellData = "") {
  std::ostringstream o;
  o << "# vtk DataFile Version 3.0\nwritten by the Voxplore tests\n"
    << (binary ? "BINARY" : "ASCII") << "\nDATASET STRUCTURED_POINTS\n"
    << "DIMENSIONS " << g.dims[0] << " " << g.dims[1] << " " << g.dims[2] << "\n"
    << "SPACING " << triple(g.spacing) << "\nORIGIN " << triple(g.origin) << "\n"
    << cellData << "POINT_DATA " << g.dims[0] * g.dims[1] * g.dims[2] << "\n";
  for (const auto& a : arrays) {
    o << "SCALARS " << a.name << " " << a.type.legacy;
    if (a.components != 1) o << " " << a.components;
    o << "\nLOOKUP_TABLE default\n";
    if (binary)
      o << swapped(a.bytes, a.type.size) << "\n";
    else
      o << a.ascii << "\n";
  }
  return o.str();
}

struct VtiOptions {
  std::string format = "appended";  ///< ascii, binary or appended
  bool base64 = false;              ///< appended data encoding
  bool zlib = false;
  bool uint64Header = false;
  bool bigEndian = false;
  std::size_t blockSize = 32768;
  std::int64_t extentStart[3] = {0, 0, 0};
  std::string direction;    ///< nine numbers, or none
  std::string scalars;      ///< PointData Scalars attribute, or none
  bool headerApart = true;  ///< base64: the header encoded apart (as VTK does for zlib)
};

inline std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t j = 0; j < 3; ++j)
      v = v << 8 | (j < n ? static_cast<std::uint8_t>(bytes[i + j]) : 0u);
    for (std::size_t j = 0; j < 4; ++j) out += j <= n ? k[(v >> (18 - 6 * j)) & 63] : '=';
  }
  return out;
}

inline std::string headerInts(const std::vector<std::uint64_t>& v, const VtiOptions& o) {
  std::string s;
  for (std::uint64_t x : v) {
    std::uint8_t b[8];
    std::memcpy(b, &x, 8);
    const std::size_t n = o.uint64Header ? 8 : 4;
    std::string one(reinterpret_cast<const char*>(b), n);
    if (o.bigEndian) std::reverse(one.begin(), one.end());
    s += one;
  }
  return s;
}

/// An array's binary data as VTK encodes them: the header and the (compressed) bytes, base64
/// when `b64` (the header apart for zlib, as VTK writes it).
inline std::string vtiData(const VtkArrayData& a, const VtiOptions& o, bool b64) {
  const std::string bytes = o.bigEndian ? swapped(a.bytes, a.type.size) : a.bytes;
  if (!o.zlib) {
    const std::string h = headerInts({bytes.size()}, o);
    if (!b64) return h + bytes;
    return o.headerApart ? base64(h) + base64(bytes) : base64(h + bytes);
  }
  std::vector<std::uint64_t> header;
  std::string blocks;
  const std::size_t n = bytes.empty() ? 0 : (bytes.size() + o.blockSize - 1) / o.blockSize;
  header.push_back(n);
  header.push_back(o.blockSize);
  header.push_back(bytes.size() % o.blockSize);
  for (std::size_t b = 0; b < n; ++b) {
    const std::string in = bytes.substr(b * o.blockSize, o.blockSize);
    uLongf len = compressBound(static_cast<uLong>(in.size()));
    std::string out(len, '\0');
    if (compress2(reinterpret_cast<Bytef*>(out.data()), &len,
                  reinterpret_cast<const Bytef*>(in.data()), static_cast<uLong>(in.size()),
                  6) != Z_OK)
      throw std::runtime_error("compress2 failed");
    out.resize(len);
    header.push_back(len);
    blocks += out;
  }
  const std::string h = headerInts(header, o);
  return b64 ? base64(h) + base64(blocks) : h + blocks;
}

inline std::string vtiFile(const VtkGrid& g, const std::vector<VtkArrayData>& arrays,
                           const VtiOptions& o, const std::vector<VtkArrayData>& cells = {}) {
  std::ostringstream x;
  std::string extent;
  for (int a = 0; a < 3; ++a)
    extent += std::to_string(o.extentStart[a]) + " " +
              std::to_string(o.extentStart[a] + g.dims[static_cast<std::size_t>(a)] - 1) +
              (a < 2 ? " " : "");
  double origin[3];
  for (int a = 0; a < 3; ++a) origin[a] = g.origin[a] - double(o.extentStart[a]) * g.spacing[a];
  x << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\""
    << (o.bigEndian ? "BigEndian" : "LittleEndian") << "\" header_type=\""
    << (o.uint64Header ? "UInt64" : "UInt32") << "\""
    << (o.zlib ? " compressor=\"vtkZLibDataCompressor\"" : "") << ">\n"
    << "  <ImageData WholeExtent=\"" << extent << "\" Origin=\"" << triple(origin)
    << "\" Spacing=\"" << triple(g.spacing) << "\""
    << (o.direction.empty() ? "" : " Direction=\"" + o.direction + "\"") << ">\n"
    << "    <Piece Extent=\"" << extent << "\">\n"
    << "      <PointData" << (o.scalars.empty() ? "" : " Scalars=\"" + o.scalars + "\"") << ">\n";
  std::string appended;
  auto arrayXml = [&](const VtkArrayData& a) {
    x << "        <DataArray type=\"" << a.type.xml << "\" Name=\"" << a.name
      << "\" NumberOfComponents=\"" << a.components << "\" format=\"" << o.format << "\"";
    if (o.format == "appended") {
      x << " offset=\"" << appended.size() << "\"/>\n";
      appended += vtiData(a, o, o.base64);
    } else if (o.format == "binary") {
      x << ">\n          " << vtiData(a, o, true) << "\n        </DataArray>\n";
    } else {
      x << ">\n" << a.ascii << "\n        </DataArray>\n";
    }
  };
  for (const auto& a : arrays) arrayXml(a);
  x << "      </PointData>\n      <CellData>\n";
  for (const auto& a : cells) arrayXml(a);
  x << "      </CellData>\n    </Piece>\n  </ImageData>\n";
  if (o.format == "appended")
    x << "  <AppendedData encoding=\"" << (o.base64 ? "base64" : "raw") << "\">\n   _" << appended
      << "\n  </AppendedData>\n";
  x << "</VTKFile>\n";
  return x.str();
}

/// An attached NRRD of the same values (little-endian, raw), for reading with the NRRD reader.
inline std::string nrrdOf(const VtkGrid& g, const VtkArrayData& a) {
  std::ostringstream o;
  o.precision(17);
  o << "NRRD0004\ntype: " << a.type.nrrd << "\ndimension: 3\nsizes: " << g.dims[0] << " "
    << g.dims[1] << " " << g.dims[2] << "\nspace dimension: 3\nspace directions: (" << g.spacing[0]
    << ",0,0) (0," << g.spacing[1] << ",0) (0,0," << g.spacing[2] << ")\nspace origin: ("
    << g.origin[0] << "," << g.origin[1] << "," << g.origin[2]
    << ")\nendian: little\nencoding: raw\n\n"
    << a.bytes;
  return o.str();
}

}  // namespace voxplore::test
