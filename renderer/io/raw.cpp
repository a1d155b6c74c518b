#include "io/raw.h"

#include <bit>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/parse.h"

namespace voxplore {

namespace {
std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) parts.push_back(part);
  if (!s.empty() && s.back() == sep) parts.push_back("");
  return parts;
}
}  // namespace

void parseRawType(const std::string& name, const std::string& what, FileType* type,
                  bool* bigEndian) {
  std::string base = name;
  *bigEndian = false;
  if (base.size() > 2 && (base.ends_with("le") || base.ends_with("be"))) {
    *bigEndian = base.ends_with("be");
    base.resize(base.size() - 2);
  }
  static const std::pair<const char*, FileType> kTypes[] = {
      {"uint8", FileType::UInt8},     {"int8", FileType::Int8},      {"int16", FileType::Int16},
      {"uint16", FileType::UInt16},   {"int32", FileType::Int32},    {"uint32", FileType::UInt32},
      {"float32", FileType::Float32}, {"float64", FileType::Float64}};
  for (const auto& [n, t] : kTypes) {
    if (base == n) {
      *type = t;
      if (fileTypeSize(t) == 1) *bigEndian = false;  // one byte has no order: uint8be == uint8
      return;
    }
  }
  fail(what, " type = '", name,
       "', must be uint8, int8, or int16, uint16, int32, uint32, float32, float64 with le or be");
}

std::string rawTypeName(FileType type, bool bigEndian) {
  std::string n = fileTypeName(type);
  if (fileTypeSize(type) > 1) n += bigEndian ? "be" : "le";
  return n;
}

RawDescriptor parseRawDescriptor(const std::string& text) {
  const std::string what = format("raw descriptor '", text, "'");
  const auto parts = split(text, ':');
  if (parts.size() < 2 || parts.size() > 3)
    fail(what, " must be DIMS:TYPE[:SPACING], e.g. 256x256x108:int16le:0.9,0.9,1.5");
  RawDescriptor d;
  const auto dimParts = split(parts[0], 'x');
  if (dimParts.size() != 3) fail(what, ": dims '", parts[0], "' must be NXxNYxNZ");
  for (int a = 0; a < 3; ++a) {
    const std::string& t = dimParts[static_cast<std::size_t>(a)];
    const auto parsed = parseInt64(t);
    if (!parsed) fail(what, ": dims[", a, "] = '", t, "' is not an integer");
    const std::int64_t v = *parsed;
    if (v <= 0) fail(what, ": dims[", a, "] = ", v, ", must be > 0");
    d.dims[a] = v;
  }
  checkedVolumeBytes(d.dims, 8, what);
  parseRawType(parts[1], what + ":", &d.type, &d.bigEndian);
  if (parts.size() == 3) {
    const auto sp = split(parts[2], ',');
    if (sp.size() != 3) fail(what, ": spacing '", parts[2], "' must be SX,SY,SZ");
    for (int a = 0; a < 3; ++a) {
      const std::string& t = sp[static_cast<std::size_t>(a)];
      const auto parsed = parseDouble(t);
      if (!parsed) fail(what, ": spacing[", a, "] = '", t, "' is not a number");
      const double v = *parsed;
      if (!std::isfinite(v) || v <= 0)
        fail(what, ": spacing[", a, "] = ", v, ", must be finite and > 0");
      d.spacing[a] = v;
    }
  }
  return d;
}

Volume readRaw(const std::string& path, const RawDescriptor& d, const Progress& progress) {
  const std::string what = baseName(path);
  constexpr bool kHostBig = std::endian::native == std::endian::big;
  Volume v = loadPayload(path, d.headerBytes, 0, false, d.dims, d.type, d.bigEndian != kHostBig,
                         what, progress);
  v.setSpacing(d.spacing);
  v.source = path;
  v.finalize();
  return v;
}

}  // namespace voxplore
