// The MetaImage header: 'Key = Value' lines, keys case-sensitive as in ITK, up to the
// ElementDataFile line, which ends the header.
#include <cmath>
#include <cstdio>
#include <glm/matrix.hpp>
#include <sstream>

#include "core/error.h"
#include "core/parse.h"
#include "io/metaimage_internal.h"

namespace voxplore::metaimage {

namespace {

constexpr std::uint64_t kMaxHeaderBytes = 1 << 20;

/// The keys this reader knows (MetaIO's image and object fields), as ITK spells them.
const std::vector<std::string>& knownKeys() {
  static const std::vector<std::string> keys = {"ObjectType",
                                                "ObjectSubType",
                                                "NDims",
                                                "DimSize",
                                                "ElementType",
                                                "ElementSpacing",
                                                "ElementSize",
                                                "Offset",
                                                "Origin",
                                                "Position",
                                                "TransformMatrix",
                                                "Rotation",
                                                "Orientation",
                                                "CenterOfRotation",
                                                "AnatomicalOrientation",
                                                "BinaryData",
                                                "BinaryDataByteOrderMSB",
                                                "ElementByteOrderMSB",
                                                "CompressedData",
                                                "CompressedDataSize",
                                                "HeaderSize",
                                                "ElementNumberOfChannels",
                                                "ElementDataFile",
                                                "Comment",
                                                "Name",
                                                "ID",
                                                "ParentID",
                                                "Color",
                                                "Modality",
                                                "ElementMin",
                                                "ElementMax",
                                                "SequenceID",
                                                "ElementNBits",
                                                "ElementToIntensityFunctionSlope",
                                                "ElementToIntensityFunctionOffset",
                                                "AcquisitionDate"};
  return keys;
}

/// The known key spelt `key` in another case, or empty.
std::string caseMismatch(const std::string& key) {
  for (const std::string& k : knownKeys())
    if (k != key && asciiLower(k) == asciiLower(key)) return k;
  return {};
}

std::string shown(const std::string& line) {
  std::string s = line.substr(0, 60);
  for (char& ch : s)
    if (!std::isprint(static_cast<unsigned char>(ch))) ch = '?';
  return s;
}

/// Adds one 'Key = Value' line (':' is accepted where '=' is missing, as MetaIO does).
void addLine(HeaderText& h, const std::string& line, const std::string& what) {
  auto sep = line.find('=');
  if (sep == std::string::npos) sep = line.find(':');
  if (sep == std::string::npos)
    fail(what, ": header line '", shown(line), "' is not 'Key = Value'");
  const std::string key = trimSpace(line.substr(0, sep));
  if (key.empty()) fail(what, ": header line '", shown(line), "' has no key");
  if (const std::string right = caseMismatch(key); !right.empty())
    fail(what, ": header key '", shown(key), "' must be spelt '", right,
         "' (MetaImage keys are case-sensitive)");
  if (h.values.count(key)) fail(what, ": ", shown(key), " is given twice");
  h.values[key] = trimSpace(line.substr(sep + 1));
}

}  // namespace

HeaderText readHeaderText(const File& file, const std::string& what) {
  HeaderText h;
  std::string line;
  std::uint64_t pos = 0;
  bool any = false;
  int c;
  while (true) {
    c = std::fgetc(file.get());
    if (c != EOF) {
      ++pos;
      if (pos > kMaxHeaderBytes) fail(what, ": header is longer than 1 MB");
      if (c != '\n') {
        line += static_cast<char>(c);
        continue;
      }
    }
    const std::string t = trimSpace(line);
    if (!t.empty()) {
      if (!any && t.find('=') == std::string::npos)
        fail(what, ": not a MetaImage header (the first line is not 'Key = Value')");
      any = true;
      addLine(h, t, what);
      if (h.values.count("ElementDataFile")) break;  // the last field: the data follow
    }
    line.clear();
    if (c == EOF) break;
  }
  if (!any) fail(what, ": not a MetaImage header (the file is empty)");
  if (!h.values.count("ElementDataFile"))
    fail(what, ": required field 'ElementDataFile' is missing (it must be the last field)");
  h.dataOffset = pos;
  return h;
}

namespace {

/// The field's value, or nullptr.
const std::string* find(const HeaderText& h, const std::string& key) {
  const auto it = h.values.find(key);
  return it == h.values.end() ? nullptr : &it->second;
}

/// The first of the aliases given; refuses two that disagree.
const std::string* findAlias(const HeaderText& h, std::initializer_list<const char*> keys,
                             const std::string& what, std::string* used) {
  const std::string* found = nullptr;
  for (const char* k : keys)
    if (const std::string* v = find(h, k)) {
      if (found && splitWords(*found) != splitWords(*v))
        fail(what, ": ", *used, " and ", k, " disagree");
      if (!found) {
        found = v;
        *used = k;
      }
    }
  return found;
}

std::int64_t parseInteger(const std::string& token, const std::string& what,
                          const std::string& field) {
  const auto v = parseInt64(token);
  if (!v) fail(what, ": ", field, " = '", shown(token), "' is not an integer in range");
  return *v;
}

/// Exactly `n` finite numbers.
std::vector<double> parseNumbers(const std::string& value, std::size_t n, const std::string& what,
                                 const std::string& field, const std::string& count) {
  const auto words = splitWords(value);
  if (words.size() != n)
    fail(what, ": ", field, " has ", words.size(), " value", words.size() == 1 ? "" : "s", ", ",
         count);
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) {
    const auto v = parseDouble(words[i]);
    if (!v || !std::isfinite(*v))
      fail(what, ": ", field, "[", i, "] = '", shown(words[i]), "' is not a finite number");
    out.push_back(*v);
  }
  return out;
}

bool parseBool(const HeaderText& h, const std::string& key, bool fallback,
               const std::string& what) {
  const std::string* v = find(h, key);
  if (!v) return fallback;
  const std::string l = asciiLower(*v);
  if (l == "true" || l == "1") return true;
  if (l == "false" || l == "0") return false;
  fail(what, ": ", key, " = '", shown(*v), "', must be True or False");
}

FileType parseElementType(const std::string& name, const std::string& what) {
  static const std::map<std::string, FileType> kTypes = {
      {"MET_CHAR", FileType::Int8},       {"MET_UCHAR", FileType::UInt8},
      {"MET_SHORT", FileType::Int16},     {"MET_USHORT", FileType::UInt16},
      {"MET_INT", FileType::Int32},       {"MET_UINT", FileType::UInt32},
      {"MET_LONG", FileType::Int32},      {"MET_ULONG", FileType::UInt32},
      {"MET_LONG_LONG", FileType::Int64}, {"MET_ULONG_LONG", FileType::UInt64},
      {"MET_FLOAT", FileType::Float32},   {"MET_DOUBLE", FileType::Float64}};
  const auto it = kTypes.find(name);
  if (it != kTypes.end()) return it->second;
  if (name.ends_with("_ARRAY") || name == "MET_FLOAT_MATRIX")
    fail(what, ": ElementType = ", shown(name),
         " is an array type; Voxplore reads scalar voxels (MET_UCHAR to MET_DOUBLE)");
  fail(what, ": ElementType = '", shown(name),
       "' is not a scalar type Voxplore reads (MET_CHAR, MET_UCHAR, MET_SHORT, MET_USHORT, "
       "MET_INT, MET_UINT, MET_LONG, MET_ULONG, MET_LONG_LONG, MET_ULONG_LONG, MET_FLOAT, "
       "MET_DOUBLE)");
}

/// NDims and DimSize; the volume's dims (2D: depth 1; 4D: the fourth size must be 1).
void parseSizes(const HeaderText& h, Layout& l) {
  const std::string& what = l.what;
  const std::string* nd = find(h, "NDims");
  if (!nd) fail(what, ": required field 'NDims' is missing");
  const std::int64_t ndims = parseInteger(*nd, what, "NDims");
  if (ndims < 2 || ndims > 4)
    fail(what, ": NDims = ", ndims, "; Voxplore reads 2D and 3D images (and 4D ones of one frame)");
  l.ndims = static_cast<int>(ndims);
  const std::string* ds = find(h, "DimSize");
  if (!ds) fail(what, ": required field 'DimSize' is missing");
  const auto words = splitWords(*ds);
  if (words.size() != static_cast<std::size_t>(ndims))
    fail(what, ": DimSize has ", words.size(), " value", words.size() == 1 ? "" : "s",
         ", NDims says ", ndims);
  for (std::size_t a = 0; a < words.size(); ++a) {
    const std::int64_t n = parseInteger(words[a], what, format("DimSize[", a, "]"));
    if (n <= 0) fail(what, ": DimSize[", a, "] = ", n, ", must be > 0");
    l.sizes.push_back(n);
  }
  if (ndims == 4 && l.sizes[3] != 1)
    fail(what, ": DimSize[3] = ", l.sizes[3],
         ": a 4D image of several frames; Voxplore reads one 3D volume");
  l.dims = {l.sizes[0], l.sizes[1], ndims >= 3 ? l.sizes[2] : 1};
  checkedVolumeBytes(l.dims, fileTypeSize(l.type), what);
}

/// ElementSpacing (ElementSize when it is missing) and Offset (or Origin, Position).
void parseGeometry(const HeaderText& h, Layout& l) {
  const std::string& what = l.what;
  const std::size_t n = static_cast<std::size_t>(l.ndims);
  const std::string count = format("NDims says ", n);
  // ElementSize is the voxel's extent, which MetaIO takes for the spacing when none is given;
  // both are checked.
  for (const char* spacingKey : {"ElementSize", "ElementSpacing"})
    if (const std::string* sp = find(h, spacingKey)) {
      const auto v = parseNumbers(*sp, n, what, spacingKey, count);
      for (std::size_t a = 0; a < n; ++a) {
        if (!(v[a] > 0.0)) fail(what, ": ", spacingKey, "[", a, "] = ", v[a], ", must be > 0");
        if (a < 3) l.spacing[static_cast<int>(a)] = v[a];
      }
    }
  l.anatomical = find(h, "AnatomicalOrientation") != nullptr;
  std::string key;
  if (const std::string* o = findAlias(h, {"Offset", "Origin", "Position"}, what, &key)) {
    const auto v = parseNumbers(*o, n, what, key, count);
    for (std::size_t a = 0; a < std::min<std::size_t>(n, 3); ++a)
      l.origin[static_cast<int>(a)] = v[a];
  }
  if (const std::string* m =
          findAlias(h, {"TransformMatrix", "Rotation", "Orientation"}, what, &key)) {
    const auto v = parseNumbers(*m, n * n, what, key, format("NDims = ", n, " needs ", n * n));
    // ITK lists each axis's direction in turn (2D: padded with the identity).
    for (std::size_t a = 0; a < std::min<std::size_t>(n, 3); ++a)
      for (std::size_t c = 0; c < std::min<std::size_t>(n, 3); ++c)
        l.axes[static_cast<int>(a)][static_cast<int>(c)] = v[a * n + c];
    const double det = glm::determinant(l.axes);
    if (!(std::abs(det) > 1e-12)) fail(what, ": ", key, " is singular (determinant ", det, ")");
  }
}

}  // namespace

Layout parseLayout(const HeaderText& h, const std::string& what) {
  Layout l;
  l.what = what;
  if (const std::string* ot = find(h, "ObjectType"); ot && *ot != "Image")
    fail(what, ": ObjectType = '", shown(*ot), "'; Voxplore reads MetaImage files of an Image");
  const std::string* et = find(h, "ElementType");
  if (!et) fail(what, ": required field 'ElementType' is missing");
  l.typeName = *et;
  l.type = parseElementType(*et, what);
  parseSizes(h, l);
  if (const std::string* ch = find(h, "ElementNumberOfChannels")) {
    const std::int64_t n = parseInteger(*ch, what, "ElementNumberOfChannels");
    if (n != 1)
      fail(what, ": ElementNumberOfChannels = ", n, "; Voxplore reads scalar volumes (1 channel)");
  }
  parseGeometry(h, l);
  if (!parseBool(h, "BinaryData", true, what))
    fail(what,
         ": BinaryData = False (voxels as text) is not supported; Voxplore reads binary data");
  const bool msb = parseBool(h, "BinaryDataByteOrderMSB", false, what);
  const bool elementMsb = parseBool(h, "ElementByteOrderMSB", msb, what);
  if (find(h, "BinaryDataByteOrderMSB") && elementMsb != msb)
    fail(what, ": BinaryDataByteOrderMSB and ElementByteOrderMSB disagree");
  l.swap = elementMsb && fileTypeSize(l.type) > 1;
  l.compressed = parseBool(h, "CompressedData", false, what);
  if (const std::string* cs = find(h, "CompressedDataSize")) {
    const std::int64_t n = parseInteger(*cs, what, "CompressedDataSize");
    if (n < 0) fail(what, ": CompressedDataSize = ", n, ", must be >= 0");
    l.compressedSize = static_cast<std::uint64_t>(n);
  }
  if (const std::string* hs = find(h, "HeaderSize")) {
    l.headerSize = parseInteger(*hs, what, "HeaderSize");
    if (l.headerSize < -1) fail(what, ": HeaderSize = ", l.headerSize, ", must be >= -1");
    if (l.headerSize == -1 && l.compressed)
      fail(what, ": HeaderSize = -1 (data at the end of the file) needs uncompressed data");
  }
  l.dataFile = *find(h, "ElementDataFile");
  if (l.dataFile.empty()) fail(what, ": ElementDataFile is empty");
  return l;
}

}  // namespace voxplore::metaimage
