#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>

#include "core/error.h"
#include "core/parse.h"
#include "io/file_util.h"
#include "io/vtk.h"

namespace voxplore {

namespace {

constexpr std::size_t kMaxLineBytes = 4096;

/// Buffered reading of a legacy file's text: tokens and lines, with the byte position kept, so
/// that binary data can be found and skipped.
class Scanner {
 public:
  Scanner(const std::string& path, std::string what)
      : file_(path, "rb"), what_(std::move(what)), size_(fileSize(path)) {}

  std::uint64_t tell() const { return pos_; }
  std::uint64_t size() const { return size_; }
  void seek(std::uint64_t offset) {
    file_.seek(offset);
    pos_ = offset;
    begin_ = end_ = 0;
  }
  /// The next byte, or -1 at the end of the file.
  int get() {
    if (begin_ == end_) {
      end_ = std::fread(buf_, 1, sizeof buf_, file_.get());
      begin_ = 0;
      if (end_ == 0) return -1;
    }
    ++pos_;
    return static_cast<unsigned char>(buf_[begin_++]);
  }
  void unget() {
    --begin_;
    --pos_;
  }
  /// The next whitespace-separated token ("" at the end of the file); `field` names it in the
  /// sentence when it is too long.
  std::string token(const char* field) {
    int c;
    while ((c = get()) != -1 && std::isspace(c)) {
    }
    std::string t;
    while (c != -1 && !std::isspace(c)) {
      if (t.size() >= kMaxLineBytes) fail(what_, ": ", field, " is longer than 4096 bytes");
      t += static_cast<char>(c);
      c = get();
    }
    if (c != -1) unget();
    return t;
  }
  /// The rest of the current line, without its '\r\n' or '\n'; nothing when at the end.
  std::optional<std::string> line(const char* field) {
    std::string l;
    int c;
    while ((c = get()) != -1 && c != '\n') {
      if (l.size() >= kMaxLineBytes) fail(what_, ": ", field, " is longer than 4096 bytes");
      l += static_cast<char>(c);
    }
    if (c == -1 && l.empty()) return std::nullopt;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    return l;
  }

 private:
  File file_;
  std::string what_;
  std::uint64_t size_;
  std::uint64_t pos_ = 0;
  char buf_[1 << 16];
  std::size_t begin_ = 0, end_ = 0;
};

std::optional<FileType> legacyType(const std::string& name) {
  const std::string n = asciiLower(name);
  if (n == "unsigned_char") return FileType::UInt8;
  if (n == "char") return FileType::Int8;
  if (n == "unsigned_short") return FileType::UInt16;
  if (n == "short") return FileType::Int16;
  if (n == "unsigned_int") return FileType::UInt32;
  if (n == "int") return FileType::Int32;
  if (n == "float") return FileType::Float32;
  if (n == "double") return FileType::Float64;
  return std::nullopt;
}

/// Bytes per value of types only skipped, never read (0: unknown, the walk stops there).
std::size_t skippedTypeSize(const std::string& name) {
  if (const auto t = legacyType(name)) return fileTypeSize(*t);
  const std::string n = asciiLower(name);
  if (n == "long" || n == "unsigned_long" || n == "vtktypeint64" || n == "vtktypeuint64" ||
      n == "vtkidtype")
    return 8;
  return 0;
}

/// One array's data in the file.
struct LegacyArray {
  VtkArray info;
  std::uint64_t offset = 0;  ///< the first byte of its values
  std::uint64_t tuples = 0;
};

struct LegacyLayout {
  bool binary = false;
  Dims dims{0, 0, 0};
  glm::dvec3 spacing{1.0}, origin{0.0};
  std::vector<LegacyArray> arrays;
  std::optional<std::size_t> chosen;  ///< index into arrays
  bool sawPointData = false, sawCellData = false;
};

class LegacyParser {
 public:
  LegacyParser(const std::string& path, const std::string& array, bool all)
      : path_(path), what_(baseName(path)), want_(array), all_(all), in_(path, what_) {}

  /// The header and the arrays up to the one to read (or all of them, when constructed so).
  LegacyLayout parse();
  /// Refuses a file without a point array to read, or whose array Voxplore cannot read.
  void checkChosen(const LegacyLayout& l) const;
  /// Reads the chosen array's values.
  Volume read(const LegacyLayout& l, const Progress& progress);

 private:
  std::string path_, what_, want_;
  bool all_;
  Scanner in_;

  double number(const std::string& field) {
    const std::string t = in_.token(field.c_str());
    if (t.empty()) fail(what_, ": ", field, " is missing (the file ends)");
    const auto v = parseDouble(t);
    if (!v || !std::isfinite(*v)) fail(what_, ": ", field, " = '", t, "' is not a finite number");
    return *v;
  }
  std::int64_t integer(const std::string& field) {
    const std::string t = in_.token(field.c_str());
    if (t.empty()) fail(what_, ": ", field, " is missing (the file ends)");
    const auto v = parseInt64(t);
    if (!v) fail(what_, ": ", field, " = '", t, "' is not an integer in range");
    return *v;
  }
  void readPreamble(LegacyLayout& l);
  void readGeometry(LegacyLayout& l, std::string& key);
  /// Skips `count` values of `size` bytes (binary) or `count` tokens (ASCII).
  void skipValues(const LegacyLayout& l, std::uint64_t count, std::size_t size,
                  const std::string& field);
  bool walkAttribute(LegacyLayout& l, const std::string& key, bool onPoints, std::uint64_t n);
  bool readScalars(LegacyLayout& l, bool onPoints, std::uint64_t n);
  bool readField(LegacyLayout& l, bool onPoints, std::uint64_t n);
  bool wanted(const LegacyLayout& l, const std::string& name) const {
    return want_.empty() ? !l.chosen : name == want_;
  }
};

void LegacyParser::readPreamble(LegacyLayout& l) {
  const auto version = in_.line("the version line");
  if (!version || version->rfind("# vtk DataFile Version", 0) != 0)
    fail(what_, ": not a VTK legacy file (no '# vtk DataFile Version' line)");
  if (!in_.line("the title line")) fail(what_, ": the title line is missing (the file ends)");
  const auto form = in_.line("the format line");
  const std::string f = asciiLower(form ? *form : "");
  const auto b = f.find_first_not_of(" \t"), e = f.find_last_not_of(" \t");
  const std::string word = b == std::string::npos ? "" : f.substr(b, e - b + 1);
  if (word == "binary")
    l.binary = true;
  else if (word != "ascii")
    fail(what_, ": the format line = '", form ? form->substr(0, 40) : "",
         "', must be ASCII or BINARY");
  const std::string dataset = in_.token("DATASET");
  if (asciiLower(dataset) != "dataset")
    fail(what_, ": expected DATASET after the format line, found '", dataset.substr(0, 40), "'");
  const std::string kind = in_.token("DATASET");
  if (asciiLower(kind) != "structured_points")
    fail(what_, ": DATASET = '", kind.substr(0, 40),
         "'; Voxplore reads STRUCTURED_POINTS (image data) only");
}

void LegacyParser::readGeometry(LegacyLayout& l, std::string& key) {
  bool haveDims = false;
  while (true) {
    key = asciiLower(in_.token("a keyword"));
    if (key == "dimensions") {
      for (int a = 0; a < 3; ++a) {
        l.dims[a] = integer(format("DIMENSIONS[", a, "]"));
        if (l.dims[a] <= 0) fail(what_, ": DIMENSIONS[", a, "] = ", l.dims[a], ", must be > 0");
      }
      haveDims = true;
    } else if (key == "spacing" || key == "aspect_ratio") {
      const char* name = key == "spacing" ? "SPACING" : "ASPECT_RATIO";
      for (int a = 0; a < 3; ++a) {
        l.spacing[a] = number(format(name, "[", a, "]"));
        if (!(l.spacing[a] > 0))
          fail(what_, ": ", name, "[", a, "] = ", l.spacing[a], ", must be > 0");
      }
    } else if (key == "origin") {
      for (int a = 0; a < 3; ++a) l.origin[a] = number(format("ORIGIN[", a, "]"));
    } else if (key == "field") {
      readField(l, false, 0);  // the dataset's field data (TIME, ...): never voxels
    } else {
      break;
    }
  }
  if (!haveDims) fail(what_, ": DIMENSIONS is missing");
  checkedVolumeBytes(l.dims, 8, what_);
}

void LegacyParser::skipValues(const LegacyLayout& l, std::uint64_t count, std::size_t size,
                              const std::string& field) {
  if (l.binary) {
    const std::uint64_t at = in_.tell();
    if (size != 0 && count > (in_.size() - at) / size)
      fail(what_, ": ", field, " declares ", count, " values but the file ends before them");
    in_.seek(at + count * size);
    return;
  }
  for (std::uint64_t i = 0; i < count; ++i)
    if (in_.token(field.c_str()).empty())
      fail(what_, ": ", field, " holds ", i, " of its ", count, " values (the file ends)");
}

/// Records a SCALARS array and skips its values unless it is the one to read; false when the
/// walk must stop (its values cannot be skipped, or it is the array to read).
bool LegacyParser::readScalars(LegacyLayout& l, bool onPoints, std::uint64_t n) {
  LegacyArray a;
  a.info.name = in_.token("SCALARS' name");
  a.info.type = in_.token("SCALARS' type");
  a.info.onPoints = onPoints;
  a.tuples = n;
  const std::string field = "SCALARS " + a.info.name.substr(0, 40);
  if (a.info.type.empty()) fail(what_, ": ", field, " has no type");
  const std::string rest = in_.line(field.c_str()).value_or("");
  if (rest.find_first_not_of(" \t") != std::string::npos) {
    const auto c = parseInt64(rest.substr(rest.find_first_not_of(" \t")));
    if (!c || *c < 1 || *c > 4)
      fail(what_, ": ", field, " components = '", rest.substr(0, 40), "', must be 1 to 4");
    a.info.components = static_cast<int>(*c);
  }
  const std::string table = in_.token("LOOKUP_TABLE");
  if (asciiLower(table) != "lookup_table")
    fail(what_, ": ", field, " is not followed by its LOOKUP_TABLE line");
  if (in_.token("LOOKUP_TABLE's name").empty())
    fail(what_, ": ", field, ": LOOKUP_TABLE has no name");
  in_.line("LOOKUP_TABLE");
  a.offset = in_.tell();
  const bool chosen = onPoints && wanted(l, a.info.name);
  l.arrays.push_back(a);
  if (chosen) l.chosen = l.arrays.size() - 1;
  const std::size_t size = skippedTypeSize(a.info.type);
  if (l.binary && size == 0) {
    if (chosen) return false;  // refused when read, with its type named
    fail(what_, ": ", field, " type = '", a.info.type.substr(0, 40), "' is not a VTK type");
  }
  if (chosen && !all_) return false;
  skipValues(l, n * static_cast<std::uint64_t>(a.info.components), size, field);
  return true;
}

bool LegacyParser::readField(LegacyLayout& l, bool onPoints, std::uint64_t n) {
  in_.token("FIELD's name");
  const std::int64_t count = integer("FIELD's number of arrays");
  if (count < 0 || count > 100000) fail(what_, ": FIELD has ", count, " arrays");
  for (std::int64_t i = 0; i < count; ++i) {
    LegacyArray a;
    a.info.name = in_.token("a FIELD array's name");
    const std::string field = "FIELD array " + a.info.name.substr(0, 40);
    if (asciiLower(a.info.name) == "null_array") continue;
    const std::int64_t comps = integer(field + " components");
    const std::int64_t tuples = integer(field + " tuples");
    a.info.type = in_.token("a FIELD array's type");
    if (comps < 1 || tuples < 0 || comps > 1 << 20)
      fail(what_, ": ", field, " declares ", comps, " components of ", tuples, " tuples");
    in_.line(field.c_str());
    a.info.components = static_cast<int>(comps);
    a.info.onPoints = onPoints;
    a.tuples = static_cast<std::uint64_t>(tuples);
    a.offset = in_.tell();
    const bool chosen = onPoints && n > 0 && a.tuples == n && wanted(l, a.info.name);
    l.arrays.push_back(a);
    if (chosen) l.chosen = l.arrays.size() - 1;
    const std::size_t size = skippedTypeSize(a.info.type);
    if (l.binary && size == 0) {
      if (chosen) return false;
      fail(what_, ": ", field, " type = '", a.info.type.substr(0, 40), "' is not a VTK type");
    }
    if (a.tuples > std::numeric_limits<std::uint64_t>::max() / (1 << 20))
      fail(what_, ": ", field, " is too large");
    if (chosen && !all_) return false;
    skipValues(l, a.tuples * static_cast<std::uint64_t>(comps), size, field);
  }
  return true;
}

/// One attribute of a POINT_DATA or CELL_DATA section; false when the walk is to stop (an
/// attribute Voxplore does not know, or the array to read was found and `all` is false).
bool LegacyParser::walkAttribute(LegacyLayout& l, const std::string& key, bool onPoints,
                                 std::uint64_t n) {
  if (key == "scalars") {
    if (!readScalars(l, onPoints, n)) return false;
  } else if (key == "field") {
    if (!readField(l, onPoints, n)) return false;
  } else if (key == "vectors" || key == "normals" || key == "tensors") {
    const std::string name = in_.token("an attribute's name");
    const std::string type = in_.token("an attribute's type");
    in_.line("an attribute");
    const std::size_t size = skippedTypeSize(type);
    if (l.binary && size == 0) return false;
    skipValues(l, n * (key == "tensors" ? 9 : 3), size, asciiLower(key) + " " + name.substr(0, 40));
  } else {
    return false;
  }
  return all_ || !l.chosen;
}

LegacyLayout LegacyParser::parse() {
  LegacyLayout l;
  readPreamble(l);
  std::string key;
  readGeometry(l, key);
  const std::uint64_t points = static_cast<std::uint64_t>(l.dims[0] * l.dims[1] * l.dims[2]);
  bool onPoints = false;
  std::uint64_t n = 0;
  while (!key.empty()) {
    if (key == "point_data" || key == "cell_data") {
      onPoints = key == "point_data";
      const std::int64_t count = integer(onPoints ? "POINT_DATA" : "CELL_DATA");
      if (count < 0) fail(what_, ": ", onPoints ? "POINT_DATA" : "CELL_DATA", " = ", count);
      n = static_cast<std::uint64_t>(count);
      if (onPoints && n != points)
        fail(what_, ": POINT_DATA = ", n, ", but DIMENSIONS give ", points, " points");
      (onPoints ? l.sawPointData : l.sawCellData) = true;
    } else if (!l.sawCellData && !l.sawPointData) {
      fail(what_, ": expected POINT_DATA after the geometry, found '", key.substr(0, 40), "'");
    } else if (!walkAttribute(l, key, onPoints, n)) {
      break;
    }
    key = asciiLower(in_.token("a keyword"));
  }
  return l;
}

template <typename T>
void parseValues(Scanner& in, std::uint8_t* dst, std::uint64_t n, const std::string& what,
                 const std::string& field, const std::string& typeName, const Progress& progress) {
  T* out = reinterpret_cast<T*>(dst);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::string t = in.token(field.c_str());
    if (t.empty()) fail(what, ": ", field, " holds ", i, " of its ", n, " values (the file ends)");
    char* end = nullptr;
    errno = 0;
    T v{};
    bool ok = true;
    if constexpr (std::is_floating_point_v<T>) {
      v = std::is_same_v<T, float> ? static_cast<T>(std::strtof(t.c_str(), &end))
                                   : static_cast<T>(std::strtod(t.c_str(), &end));
    } else {
      const long long x = std::strtoll(t.c_str(), &end, 10);
      ok = errno == 0 && x >= static_cast<long long>(std::numeric_limits<T>::min()) &&
           x <= static_cast<long long>(std::numeric_limits<T>::max());
      v = static_cast<T>(x);
    }
    if (!ok || end != t.c_str() + t.size())
      fail(what, ": ", field, " value ", i, " = '", t.substr(0, 40), "' is not a valid ", typeName,
           " value");
    std::memcpy(out + i, &v, sizeof v);
    if (progress && (i & 0xfffff) == 0xfffff && !progress(double(i) / double(n)))
      fail("loading cancelled");
  }
}

void LegacyParser::checkChosen(const LegacyLayout& l) const {
  if (!l.chosen) {
    if (!want_.empty()) {
      std::string names;
      for (const auto& a : l.arrays)
        if (a.info.onPoints) names += (names.empty() ? "" : ", ") + a.info.name;
      fail(what_, ": no point array is named '", want_, "'",
           names.empty() ? std::string() : " (the file has " + names + ")");
    }
    if (l.sawCellData && !l.sawPointData)
      fail(what_,
           ": the file has CELL_DATA only; the volume's values must be on points "
           "(POINT_DATA)");
    fail(what_, ": POINT_DATA holds no SCALARS array");
  }
  const LegacyArray& a = l.arrays[*l.chosen];
  const std::string field = "array " + a.info.name.substr(0, 40);
  const auto type = legacyType(a.info.type);
  if (!type)
    fail(what_, ": ", field, " type = '", a.info.type.substr(0, 40),
         "' is not one Voxplore reads (unsigned_char, char, unsigned_short, short, unsigned_int, "
         "int, float, double)");
  if (a.info.components != 1)
    fail(what_, ": ", field, " has ", a.info.components,
         " components; Voxplore reads scalar arrays of 1 component");
}

Volume LegacyParser::read(const LegacyLayout& l, const Progress& progress) {
  checkChosen(l);
  const LegacyArray& a = l.arrays[*l.chosen];
  const std::string field = "array " + a.info.name.substr(0, 40);
  const auto type = legacyType(a.info.type);
  if (l.binary) return loadPayload(path_, a.offset, 0, false, l.dims, *type, true, what_, progress);
  PayloadBuffer buf(l.dims, *type, what_);
  in_.seek(a.offset);
  const std::uint64_t n = buf.bytes() / fileTypeSize(*type);
  switch (*type) {
    case FileType::UInt8:
      parseValues<std::uint8_t>(in_, buf.data(), n, what_, field, a.info.type, progress);
      break;
    case FileType::Int8:
      parseValues<std::int8_t>(in_, buf.data(), n, what_, field, a.info.type, progress);
      break;
    case FileType::UInt16:
      parseValues<std::uint16_t>(in_, buf.data(), n, what_, field, a.info.type, progress);
      break;
    case FileType::Int16:
      parseValues<std::int16_t>(in_, buf.data(), n, what_, field, a.info.type, progress);
      break;
    case FileType::UInt32:
      parseValues<std::uint32_t>(in_, buf.data(), n, what_, field, a.info.type, progress);
      break;
    case FileType::Int32:
      parseValues<std::int32_t>(in_, buf.data(), n, what_, field, a.info.type, progress);
      break;
    case FileType::Float32:
      parseValues<float>(in_, buf.data(), n, what_, field, a.info.type, progress);
      break;
    default:
      parseValues<double>(in_, buf.data(), n, what_, field, a.info.type, progress);
      break;
  }
  return buf.finish(false);
}

}  // namespace

bool isVtkLegacyFile(const std::string& path) {
  const auto head = readHead(path, 22);
  return std::string(head.begin(), head.end()) == "# vtk DataFile Version";
}

Volume readVtkLegacy(const std::string& path, const std::string& array, const Progress& progress) {
  fileSize(path);  // a clear sentence when the file is missing
  LegacyParser parser(path, array, false);
  const LegacyLayout l = parser.parse();
  Volume v = parser.read(l, progress);
  v.setSpacing(l.spacing);
  v.setOrigin(l.origin);
  v.source = path;
  v.finalize();
  return v;
}

VtkDescription describeVtkLegacy(const std::string& path, const std::string& array) {
  fileSize(path);
  VtkDescription d;
  LegacyLayout l;
  {
    // The header and the array to read, with readVtkLegacy's checks.
    LegacyParser parser(path, array, false);
    l = parser.parse();
    parser.checkChosen(l);
  }
  try {
    LegacyParser all(path, array, true);
    d.arrays.clear();
    for (const auto& a : all.parse().arrays) d.arrays.push_back(a.info);
  } catch (const Error&) {
    for (const auto& a : l.arrays) d.arrays.push_back(a.info);  // the arrays up to a fault
  }
  const auto& chosen = l.arrays[*l.chosen];
  d.array = chosen.info.name;
  d.encoding = l.binary ? "binary, big-endian" : "ascii";
  VolumeHeader& h = d.header;
  h.format = "VTK legacy";
  h.dims = l.dims;
  const FileType t = *legacyType(chosen.info.type);
  h.fileType = fileTypeName(t);
  h.storedAs = storageTypeFor(t);
  h.spacing = l.spacing;
  h.origin = l.origin;
  return d;
}

}  // namespace voxplore
