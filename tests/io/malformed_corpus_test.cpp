// A generated corpus of malformed files, from the valid samples of every format: truncated at
// every header field (and, for HDF5 and TIFF, every few bytes), header values that overflow,
// declared sizes beyond the file, and decompression bombs of 1000:1. Each must be refused with
// one sentence naming the file; peak memory stays within max(file size, memory budget) + 64 MB.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <regex>

#include "core/error.h"
#include "io/volume_io.h"
#include "metaimage_writer.h"
#include "netcdf_writer.h"
#include "sample_files.h"
#include "test_util.h"
#include "vtk_writer.h"

namespace voxplore {
namespace {

struct Mutant {
  std::string name;   // file name (extension picks the reader)
  std::string bytes;  // the whole file
  std::string raw;    // raw descriptor, if any
};

std::string replaceLine(const std::string& file, const std::string& key, const std::string& value) {
  const std::regex line("(^|\n)" + key + ":[^\n]*");
  return std::regex_replace(file, line, "$1" + key + ": " + value,
                            std::regex_constants::format_first_only);
}

/// Replaces the value of a MetaImage 'Key = value' line.
std::string replaceMetaLine(const std::string& file, const std::string& key,
                            const std::string& value) {
  const std::regex line("(^|\n)" + key + " = [^\n]*");
  return std::regex_replace(file, line, "$1" + key + " = " + value,
                            std::regex_constants::format_first_only);
}

/// MetaImage header lines that no sample can hold and load: each replaces the sample's line, or
/// is added when the sample has none (a line the sample has, added, is a key given twice).
const std::vector<std::pair<std::string, std::string>>& metaImageLines() {
  static const std::vector<std::pair<std::string, std::string>> lines = {
      {"ObjectType", "Mesh"},
      {"NDims", "0"},
      {"NDims", "1"},
      {"NDims", "5"},
      {"NDims", "-3"},
      {"NDims", "3000000000"},
      {"NDims", "x"},
      {"NDims", ""},
      {"DimSize", "4294967296 4294967296 4294967296"},
      {"DimSize", "9223372036854775807 2 2"},
      {"DimSize", "18446744073709551616 1 1"},
      {"DimSize", "0 4 3"},
      {"DimSize", "5 -4 3"},
      {"DimSize", "5 4"},
      {"DimSize", "50 40 30"},
      {"DimSize", "5 4 3 2"},
      {"DimSize", "1e3 4 3"},
      {"DimSize", "nan 4 3"},
      {"ElementType", "MET_COMPLEX"},
      {"ElementType", ""},
      {"ElementType", "MET_FLOAT_ARRAY"},
      {"ElementType", "met_uchar"},
      {"ElementType", "MET_ASCII_CHAR"},
      {"ElementNumberOfChannels", "3"},
      {"ElementNumberOfChannels", "0"},
      {"ElementSpacing", "nan 1 1"},
      {"ElementSpacing", "1e309 1 1"},
      {"ElementSpacing", "0 1 1"},
      {"ElementSpacing", "-1 1 1"},
      {"ElementSpacing", "1 1"},
      {"ElementSpacing", "1 1 1 1"},
      {"ElementSpacing", "1e300 1 1"},
      {"ElementSize", "0 1 1"},
      {"ElementSize", "1 1"},
      {"Offset", "inf 0 0"},
      {"Offset", "1 2"},
      {"Offset", "1e31 0 0"},
      {"Origin", "1 2 x"},
      {"TransformMatrix", "1 0 0 1"},
      {"TransformMatrix", "1 0 0 1 0 0 0 0 1"},
      {"TransformMatrix", "nan 0 0 0 1 0 0 0 1"},
      {"Rotation", "0 0 0 0 0 0 0 0 0"},
      {"BinaryData", "False"},
      {"BinaryData", "maybe"},
      {"BinaryDataByteOrderMSB", "middle"},
      {"ElementByteOrderMSB", "2"},
      {"CompressedData", "True"},
      {"CompressedData", "sometimes"},
      {"CompressedDataSize", "-1"},
      {"CompressedDataSize", "x"},
      {"CompressedDataSize", "18446744073709551616"},
      {"HeaderSize", "-2"},
      {"HeaderSize", "18446744073709551615"},
      {"HeaderSize", "100000"},
      {"ElementDataFile", "/nonexistent/x.raw"},
      {"ElementDataFile", ""},
      {"ElementDataFile", "x%s.raw"},
      {"ElementDataFile", "x%d.raw 1 2 0"},
      {"ElementDataFile", "LIST 9 9"}};
  return lines;
}

template <typename T>
std::string poke(std::string bytes, std::size_t offset, T value) {
  std::memcpy(bytes.data() + offset, &value, sizeof(T));
  return bytes;
}

std::string stem(const std::string& name) {
  return name.substr(0, name.find('.'));
}
std::string ext(const std::string& name) {
  return name.substr(name.find('.'));
}

/// The file with its first line that starts with `key` replaced by `line`.
std::string replaceVtkLine(const std::string& file, const std::string& key,
                           const std::string& line) {
  const auto at = file.rfind('\n' + key) != std::string::npos ? file.find('\n' + key) + 1
                  : file.rfind(key, 0) == 0                   ? 0
                                                              : std::string::npos;
  if (at == std::string::npos) return file;
  return file.substr(0, at) + line + file.substr(file.find('\n', at));
}

/// The file with the first `key="..."` attribute's value replaced (unchanged when absent).
std::string replaceAttribute(const std::string& file, const std::string& key,
                             const std::string& value) {
  const auto at = file.find(key + "=\"");
  if (at == std::string::npos) return file;
  const auto begin = at + key.size() + 2;
  return file.substr(0, begin) + value + file.substr(file.find('"', begin));
}

/// Legacy VTK files with one field wrong each.
void vtkLegacyMutants(const test::SampleFile& s,
                      const std::function<void(const std::string&, std::string)>& add) {
  const std::string lines[][2] = {{"DIMENSIONS", "DIMENSIONS 0 4 3"},
                                  {"DIMENSIONS", "DIMENSIONS 5 -4 3"},
                                  {"DIMENSIONS", "DIMENSIONS 5 4"},
                                  {"DIMENSIONS", "DIMENSIONS 4294967296 4294967296 4294967296"},
                                  {"DIMENSIONS", "DIMENSIONS 9223372036854775807 2 2"},
                                  {"DIMENSIONS", "DIMENSIONS 50 40 30"},
                                  {"DIMENSIONS", "DIMENSIONS 1e3 4 3"},
                                  {"DIMENSIONS", "DIMENSION 5 4 3"},
                                  {"SPACING", "SPACING nan 1 1"},
                                  {"SPACING", "SPACING 0 1 1"},
                                  {"SPACING", "SPACING -1 1 1"},
                                  {"SPACING", "SPACING 1e309 1 1"},
                                  {"SPACING", "ASPECT_RATIO 1 1"},
                                  {"ORIGIN", "ORIGIN inf 0 0"},
                                  {"ORIGIN", "ORIGIN 1e308 0 0"},
                                  {"ORIGIN", "ORIGIN x 0 0"},
                                  {"POINT_DATA", "POINT_DATA 61"},
                                  {"POINT_DATA", "POINT_DATA -1"},
                                  {"POINT_DATA", "POINT_DATA 99999999999999999999"},
                                  {"POINT_DATA", "CELL_DATA 24"},
                                  {"POINT_DATA", "FIELD f 1"},
                                  {"SCALARS", "SCALARS density bit"},
                                  {"SCALARS", "SCALARS density vtkIdType"},
                                  {"SCALARS", "SCALARS density float 3"},
                                  {"SCALARS", "SCALARS density float 0"},
                                  {"SCALARS", "SCALARS density complex"},
                                  {"SCALARS", "SCALARS density"},
                                  {"SCALARS", "VECTORS density float"},
                                  {"LOOKUP_TABLE", "LOOKUP_TABLE"},
                                  {"LOOKUP_TABLE", "COLOR_SCALARS x 1"},
                                  {"DATASET", "DATASET STRUCTURED_GRID"},
                                  {"DATASET", "DATASET"},
                                  {"DATASET", ""},
                                  {"BINARY", "HEX"},
                                  {"ASCII", "HEX"},
                                  {"# vtk", "# vtk DataFile Versio"}};
  for (const auto& [key, line] : lines) {
    const std::string b = replaceVtkLine(s.bytes, key, line);
    if (b != s.bytes) add("line", b);
  }
  add("long", s.bytes.substr(0, 40) + std::string(5000, 'x') + "\n" + s.bytes.substr(40));
}

/// XML ImageData files with one attribute, header field or data byte wrong each.
void vtiMutants(const test::SampleFile& s,
                const std::function<void(const std::string&, std::string)>& add) {
  const std::string attrs[][2] = {{"WholeExtent", "0 4 0 3 0"},
                                  {"WholeExtent", "0 4 0 3 0 -1"},
                                  {"WholeExtent", "0 4000000000 0 4000000000 0 4000000000"},
                                  {"WholeExtent", "0 49 0 39 0 29"},
                                  {"WholeExtent", "a b c d e f"},
                                  {"WholeExtent", "0 4 0 3 0 99999999999999999999"},
                                  {"Piece Extent", "0 4 0 3 0 1"},
                                  {"Spacing", "0 1 1"},
                                  {"Spacing", "nan 1 1"},
                                  {"Spacing", "1 1"},
                                  {"Origin", "inf 0 0"},
                                  {"Origin", "1e300 0 0"},
                                  {"DataArray type", "Bit"},
                                  {"DataArray type", "String"},
                                  {"NumberOfComponents", "3"},
                                  {"NumberOfComponents", "0"},
                                  {"NumberOfComponents", "-1"},
                                  {"format", "hex"},
                                  {"format", "appended"},
                                  {"offset", "-1"},
                                  {"offset", "99999999"},
                                  {"offset", "18446744073709551615"},
                                  {"offset", "3"},
                                  {"header_type", "UInt16"},
                                  {"byte_order", "MiddleEndian"},
                                  {"compressor", "vtkLZ4DataCompressor"},
                                  {"encoding", "hex"},
                                  {"VTKFile type", "PolyData"},
                                  {"PointData Scalars", "nothing"}};
  for (const auto& [key, value] : attrs) {
    const std::string b = replaceAttribute(s.bytes, key, value);
    if (b != s.bytes) add("attr", b);
  }
  add("cells", std::regex_replace(s.bytes, std::regex("PointData"), "CellData"));
  add("nopiece", std::regex_replace(s.bytes, std::regex("Piece"), "Peace"));
  add("twopieces", std::regex_replace(s.bytes, std::regex("</Piece>"),
                                      "</Piece><Piece Extent=\"0 4 0 3 0 2\"></Piece>"));
  add("notxml", "<VTKFile type=\"ImageData\"><ImageData" + s.bytes.substr(s.bytes.size() / 2));
  const std::size_t data = s.bytes.find("   _");
  if (data != std::string::npos)
    add("noscore", std::regex_replace(s.bytes, std::regex("   _"), "    "));
  const bool base64 = s.bytes.find("encoding=\"base64\"") != std::string::npos ||
                      s.bytes.find("format=\"binary\"") != std::string::npos;
  if (base64) {
    const std::size_t at = s.bytes.find(data == std::string::npos ? "\n          " : "   _") + 12;
    for (std::size_t k : {std::size_t(0), std::size_t(3), std::size_t(9), std::size_t(40)}) {
      std::string b = s.bytes;
      b[at + k] = '!';
      add("b64char", b);
      b[at + k] = '=';
      add("b64pad", b);
    }
  }
  if (data == std::string::npos || base64 || s.bytes.find("compressor") == std::string::npos)
    return;
  // The zlib header of the raw appended sample (UInt64): blocks, block size, last size, sizes.
  const std::size_t h = data + 4;
  add("blocks", poke(s.bytes, h, std::uint64_t(1) << 40));
  add("blocks0", poke(s.bytes, h, std::uint64_t(0)));
  add("blocks1", poke(s.bytes, h, std::uint64_t(1)));
  add("blocksize0", poke(s.bytes, h + 8, std::uint64_t(0)));
  add("blocksize", poke(s.bytes, h + 8, std::uint64_t(1) << 62));
  add("blocksize1", poke(s.bytes, h + 8, std::uint64_t(33)));
  add("last", poke(s.bytes, h + 16, std::uint64_t(64)));
  add("last1", poke(s.bytes, h + 16, std::uint64_t(23)));
  add("size", poke(s.bytes, h + 24, std::uint64_t(1) << 60));
  add("size0", poke(s.bytes, h + 24, std::uint64_t(0)));
  add("size1", poke(s.bytes, h + 24, std::uint64_t(1)));
  std::string corrupt = s.bytes;
  for (std::size_t k = h + 64; k < h + 72; ++k) corrupt[k] = static_cast<char>(corrupt[k] ^ 0x5a);
  add("zdata", corrupt);
}

/// A big-endian 32-bit word at `offset` (the classic NetCDF header's words).
std::string pokeBe32(std::string bytes, std::size_t offset, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) bytes[offset + i] = static_cast<char>(value >> (24 - 8 * i));
  return bytes;
}

/// Damaged NetCDF headers (the samples' dimension lengths and record count), and files that
/// libnetcdf writes but are no volume: attributes of the wrong type or count, no 3D variable,
/// a series without records, dimensions beyond the memory budget.
void netcdfMutants(const test::SampleFile& s,
                   const std::function<void(std::string, std::string)>& add) {
  if (s.name == "classic.nc") {
    // dims z, y, x of one-letter names: their lengths are the words at 24, 36 and 48.
    for (std::size_t at : {24u, 36u, 48u})
      for (std::uint32_t v : {0x7fffffffu, 0x00100000u, 0u})
        add("dim" + std::to_string(at), pokeBe32(s.bytes, at, v));
    add("magic", pokeBe32(s.bytes, 0, 0x43444609));
  }
  if (s.name == "series64.nc") {
    add("numrecs", pokeBe32(s.bytes, 4, 0x7fffffff));
    add("numrecs0", pokeBe32(s.bytes, 4, 0));
    add("numrecs3", pokeBe32(s.bytes, 4, 3));
  }
}

std::vector<Mutant> netcdfFiles(const std::filesystem::path& scratch) {
  std::vector<Mutant> m;
  const auto write = [&](const std::string& tag, const test::NcSpec& spec, int cmode) {
    const std::string name = "nc-" + std::to_string(m.size()) + "-" + tag + ".nc";
    test::writeNetcdf((scratch / name).string(), spec, cmode);
    m.push_back({name, test::readBytes((scratch / name).string()), ""});
    std::filesystem::remove(scratch / name);
  };
  const auto withAttr = [&](const std::string& tag, const test::NcAttr& a) {
    for (int cmode : {0, NC_NETCDF4}) {
      test::NcSpec spec = test::ncSmall(NC_SHORT);
      spec.vars[0].attrs = {a};
      write(tag, spec, cmode);
    }
  };
  withAttr("scaletext", {"scale_factor", "0.5"});
  withAttr("scale0", {"scale_factor", NC_FLOAT, {0}});
  withAttr("scale2", {"scale_factor", NC_FLOAT, {1, 2}});
  withAttr("scalenan", {"scale_factor", NC_DOUBLE, {std::nan("")}});
  withAttr("offsettext", {"add_offset", "10"});
  withAttr("offsetinf", {"add_offset", NC_DOUBLE, {INFINITY}});
  withAttr("missingtext", {"missing_value", "-999"});
  withAttr("missing20", {"missing_value", NC_SHORT, std::vector<double>(20, 1)});
  test::NcSpec flat = test::ncSmall(NC_FLOAT);
  flat.vars[0].dims = {"y", "x"};
  flat.vars[0].values.resize(20);
  write("flat", flat, 0);
  test::NcSpec text = test::ncSmall(NC_CHAR);
  text.vars[0].values.clear();
  write("char", text, 0);
  test::NcSpec none;
  none.dims = {{"z", 3}, {"y", 4}, {"x", 5}};
  write("novars", none, NC_NETCDF4);
  test::NcSpec empty;
  empty.dims = {{"time", 0}, {"z", 3}, {"y", 4}, {"x", 5}};
  empty.vars.push_back({"t", NC_FLOAT, {"time", "z", "y", "x"}, {}, {}, false, {}});
  write("norecords", empty, 0);
  write("norecords", empty, NC_NETCDF4);
  test::NcSpec huge;
  huge.dims = {{"z", 100000}, {"y", 100000}, {"x", 100000}};
  huge.vars.push_back({"big", NC_FLOAT, {"z", "y", "x"}, {}, {}, false, {1, 100, 100}});
  write("huge", huge, NC_NETCDF4);
  huge.dims = {{"z", 1024}, {"y", 1024}, {"x", 64}};
  huge.vars[0].chunks.clear();
  write("budget", huge, NC_NETCDF4);
  return m;
}

std::vector<Mutant> mutants(const std::vector<test::SampleFile>& samples) {
  std::vector<Mutant> m;
  auto add = [&](const test::SampleFile& s, const std::string& tag, std::string bytes,
                 std::string raw = "") {
    m.push_back({stem(s.name) + "-" + std::to_string(m.size()) + "-" + tag + ext(s.name),
                 std::move(bytes), raw.empty() ? s.raw : raw});
  };
  for (const auto& s : samples) {
    const std::string e = ext(s.name);
    // Truncated at every field, inside the payload, and one byte short.
    for (std::size_t off : s.fields)
      if (off < s.bytes.size()) add(s, "cut" + std::to_string(off), s.bytes.substr(0, off));
    if (s.headerBytes > 0 && s.headerBytes < s.bytes.size()) {
      add(s, "cutdata", s.bytes.substr(0, s.headerBytes + (s.bytes.size() - s.headerBytes) / 2));
      add(s, "cutlast", s.bytes.substr(0, s.bytes.size() - 1));
    }
    if (e == ".nii.gz" || e == ".raw")
      for (std::size_t off = 0; off < s.bytes.size(); off += 7)
        add(s, "cut" + std::to_string(off), s.bytes.substr(0, off));
    if (e == ".nrrd") {
      const std::string lines[][2] = {{"sizes", "4294967296 4294967296 4294967296"},
                                      {"sizes", "9223372036854775807 2 2"},
                                      {"sizes", "18446744073709551616 1 1"},
                                      {"sizes", "0 4 3"},
                                      {"sizes", "5 -4 3"},
                                      {"sizes", "5 4"},
                                      {"sizes", "50 40 30"},
                                      {"sizes", "5 4 3 2"},
                                      {"sizes", "1e3 4 3"},
                                      {"sizes", "nan 4 3"},
                                      {"dimension", "3000000000"},
                                      {"dimension", "0"},
                                      {"dimension", "-3"},
                                      {"type", "complex"},
                                      {"type", ""},
                                      {"encoding", "bzip2"},
                                      {"encoding", "hex"},
                                      {"endian", "middle"},
                                      {"spacings", "nan 1 1"},
                                      {"spacings", "1e309 1 1"},
                                      {"spacings", "0 1 1"},
                                      {"spacings", "1 1"},
                                      {"byte skip", "18446744073709551615"},
                                      {"byte skip", "-2"},
                                      {"space directions", "(1,1,0) (0,1,0) (0,0,1)"},
                                      {"space directions", "(nan,0,0) (0,1,0) (0,0,1)"},
                                      {"space directions", "(1e308,0,0) (0,1e308,0) (0,0,1e308)"},
                                      {"space origin", "(inf,0,0)"},
                                      {"data file", "/nonexistent/x.raw"},
                                      {"data file", "LIST"}};
      for (const auto& [key, value] : lines) {
        const std::string b = replaceLine(s.bytes, key, value);
        if (b != s.bytes)
          add(s, key.substr(0, 5), b);
        else
          add(s, "add-" + key.substr(0, 5),
              "NRRD0004\n" + key + ": " + value + "\n" + s.bytes.substr(9));
      }
      add(s, "nomagic", "NRRX" + s.bytes.substr(4));
      add(s, "noblank", s.bytes.substr(0, s.headerBytes - 1));
    }
    const auto addTo = [&](const std::string& tag, std::string bytes) {
      add(s, tag, std::move(bytes));
    };
    if (e == ".vtk") vtkLegacyMutants(s, addTo);
    if (e == ".vti") vtiMutants(s, addTo);
    if (e == ".nc") netcdfMutants(s, addTo);
    if (e == ".mha") {
      for (const auto& [key, value] : metaImageLines()) {
        const std::string b = replaceMetaLine(s.bytes, key, value);
        add(s, key.substr(0, 8), b != s.bytes ? b : key + " = " + value + "\n" + s.bytes);
      }
      add(s, "nokey", "NDims 3\n" + s.bytes);
      add(s, "case", "ndims = 3\n" + s.bytes);
      add(s, "nodata", s.bytes.substr(0, s.bytes.find("ElementDataFile")));
    }
    if (e == ".nii") {
      const std::size_t firstValueMutant = m.size();
      for (int i = 0; i < 4; ++i)  // dim[4..7] are unused for 3D data
        for (std::int16_t v :
             {std::int16_t(-1), std::int16_t(0), std::int16_t(32767), std::int16_t(-32768)})
          add(s, "dim" + std::to_string(i), poke(s.bytes, 40 + 2 * i, v));
      for (std::int16_t v : {std::int16_t(0), std::int16_t(3), std::int16_t(32), std::int16_t(128),
                             std::int16_t(-1)})
        add(s, "datatype", poke(s.bytes, 70, v));
      for (std::int16_t v : {std::int16_t(0), std::int16_t(7), std::int16_t(64)})
        add(s, "bitpix", poke(s.bytes, 72, v));
      for (int i = 1; i < 4; ++i)
        for (float v : {0.0f, -1.0f, std::nanf(""), INFINITY})
          add(s, "pixdim" + std::to_string(i), poke(s.bytes, 76 + 4 * i, v));
      for (float v : {0.0f, 100.0f, 1e30f, std::nanf(""), -352.0f, 1e9f})
        add(s, "voxoffset", poke(s.bytes, 108, v));
      add(s, "sclinter", poke(poke(s.bytes, 112, 2.0f), 116, INFINITY));
      add(s, "sizeof", poke(s.bytes, 0, std::int32_t(540)));
      add(s, "sizeof0", poke(s.bytes, 0, std::int32_t(0)));
      add(s, "magic", poke(s.bytes, 344, std::int32_t(0x00787878)));
      // The same header damage inside a gzip member.
      test::SampleFile gz = s;
      gz.name = stem(s.name) + "gz.nii.gz";
      for (std::size_t i = firstValueMutant, n = m.size(); i < n; ++i)
        add(gz, "gz", test::gzipBytes(m[i].bytes));
    }
  }
  // Decompression bombs of 1000:1 whose declared size exceeds the budget: 64 MiB of zeros.
  const std::string zeros = test::gzipBytes(std::string(64u << 20, '\0'));
  test::SampleFile bomb;
  bomb.name = "bomb.nrrd";
  add(bomb, "gzip",
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1024 1024 64\nencoding: gzip\n\n" + zeros);
  add(bomb, "gzipcut",
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 256 256 256\nencoding: gzip\n\n" +
          zeros.substr(0, zeros.size() / 8));
  // A .vti of 64 MiB of zeros in zlib blocks of 1 MiB (1000:1), beyond the budget.
  {
    test::VtkGrid g;
    g.dims = {1024, 1024, 64};
    test::VtkArrayData zerosArray{"zeros", test::vtkTypes()[0], std::string(64u << 20, '\0'), "",
                                  1};
    test::VtiOptions o;
    o.zlib = true;
    o.blockSize = 1 << 20;
    bomb.name = "bomb.vti";
    add(bomb, "zlib", test::vtiFile(g, {zerosArray}, o));
  }
  bomb.name = "bomb.mha";
  const std::string zlibZeros = test::zlibBytes(std::string(64u << 20, '\0'));
  add(bomb, "zlib",
      "NDims = 3\nDimSize = 1024 1024 64\nCompressedData = True\nElementType = MET_UCHAR\n"
      "ElementDataFile = LOCAL\n" +
          zlibZeros);
  add(bomb, "zlibcut",
      "NDims = 3\nDimSize = 256 256 256\nCompressedData = True\nElementType = MET_UCHAR\n"
      "ElementDataFile = LOCAL\n" +
          zlibZeros.substr(0, zlibZeros.size() / 8));
  std::string nii = test::SampleFile{}.bytes;
  for (const auto& s : samples)
    if (s.name == "i16.nii") nii = s.bytes.substr(0, 352);
  bomb.name = "bomb.nii.gz";
  add(bomb, "gzip",
      test::gzipBytes(poke(poke(poke(nii, 42, std::int16_t(1024)), 44, std::int16_t(1024)), 46,
                           std::int16_t(32)) +
                      std::string(64u << 20, '\0')));
  return m;
}

/// A line "Key:   N kB" of /proc/self/status, in bytes.
std::uint64_t statusBytes(const std::string& key) {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind(key + ":", 0) == 0) return std::stoull(line.substr(key.size() + 1)) * 1024;
  return 0;
}
/// Restarts the peak-RSS counter (VmHWM) from the current RSS (Linux >= 4.0).
bool resetPeakRss() {
  return bool(std::ofstream("/proc/self/clear_refs") << "5");
}

TEST(MalformedCorpus, EveryGeneratedMalformedFileIsRefusedWithOneSentenceWithinMemory) {
  test::TempDir tmp;
  const auto samples = test::sampleFiles(tmp.path());
  // The samples themselves load: the mutations below start from valid files.
  for (const auto& s : samples) {
    const std::string p = tmp.file("valid-" + s.name);
    test::writeBytes(p, s.bytes);
    LoadOptions o;
    if (!s.raw.empty()) o.raw = parseRawDescriptor(s.raw);
    EXPECT_NO_THROW(loadVolume(p, o)) << s.name;
  }
  const std::uint64_t budget = 32ull << 20;
  setMemoryBudget(budget);
  auto all = mutants(samples);
  for (Mutant& mu : netcdfFiles(tmp.path())) all.push_back(std::move(mu));
  const bool peakReset = resetPeakRss();
  const std::uint64_t before = statusBytes("VmRSS");
  std::uint64_t largestFile = 0;
  std::map<std::string, int> perFormat;
  int refused = 0;
  for (const auto& mu : all) {
    const std::string path = tmp.file(mu.name);
    test::writeBytes(path, mu.bytes);
    largestFile = std::max<std::uint64_t>(largestFile, mu.bytes.size());
    LoadOptions o;
    if (!mu.raw.empty()) o.raw = parseRawDescriptor(mu.raw);
    try {
      loadVolume(path, o);
      ADD_FAILURE() << mu.name << " (" << mu.bytes.size()
                    << " bytes) loaded, but is malformed; it starts "
                    << ::testing::PrintToString(mu.bytes.substr(0, 160));
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << mu.name << ": " << msg;
      EXPECT_NE(msg.find(mu.name), std::string::npos)
          << mu.name << ": the message does not name the file: " << msg;
      ++refused;
    } catch (const std::exception& e) {
      ADD_FAILURE() << mu.name << ": not a user error: " << e.what();
    }
    ++perFormat[ext(mu.name)];
    std::filesystem::remove(path);
  }
  setMemoryBudget(0);
  for (const auto& [format, n] : perFormat)
    std::cout << "  " << format << ": " << n << " malformed files\n";
  std::cout << "  " << refused << " of " << all.size() << " refused\n";
  EXPECT_GE(all.size(), 1000u);
#if !defined(__SANITIZE_ADDRESS__)
  // ASan keeps freed memory in quarantine, so peak RSS is only meaningful without it.
  ASSERT_TRUE(peakReset) << "cannot reset the peak RSS counter";
  const std::uint64_t peak = statusBytes("VmHWM");
  const std::uint64_t bound = before + std::max(largestFile, budget) + (64ull << 20);
  std::cout << "  peak RSS " << (peak >> 20) << " MiB, bound " << (bound >> 20) << " MiB (start "
            << (before >> 20) << " MiB)\n";
  EXPECT_LE(peak, bound);
#endif
}

}  // namespace
}  // namespace voxplore
