#include "io/nrrd.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/parse.h"
#include "io/file_util.h"
#include "io/volume_ops.h"

namespace voxplore {

namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 20;

FileType parseNrrdType(const std::string& raw, const std::string& what) {
  static const std::map<std::string, FileType> kTypes = {
      {"signed char", FileType::Int8},
      {"int8", FileType::Int8},
      {"int8_t", FileType::Int8},
      {"uchar", FileType::UInt8},
      {"unsigned char", FileType::UInt8},
      {"uint8", FileType::UInt8},
      {"uint8_t", FileType::UInt8},
      {"short", FileType::Int16},
      {"short int", FileType::Int16},
      {"signed short", FileType::Int16},
      {"signed short int", FileType::Int16},
      {"int16", FileType::Int16},
      {"int16_t", FileType::Int16},
      {"ushort", FileType::UInt16},
      {"unsigned short", FileType::UInt16},
      {"unsigned short int", FileType::UInt16},
      {"uint16", FileType::UInt16},
      {"uint16_t", FileType::UInt16},
      {"int", FileType::Int32},
      {"signed int", FileType::Int32},
      {"int32", FileType::Int32},
      {"int32_t", FileType::Int32},
      {"uint", FileType::UInt32},
      {"unsigned int", FileType::UInt32},
      {"uint32", FileType::UInt32},
      {"uint32_t", FileType::UInt32},
      {"longlong", FileType::Int64},
      {"long long", FileType::Int64},
      {"long long int", FileType::Int64},
      {"signed long long", FileType::Int64},
      {"signed long long int", FileType::Int64},
      {"int64", FileType::Int64},
      {"int64_t", FileType::Int64},
      {"ulonglong", FileType::UInt64},
      {"unsigned long long", FileType::UInt64},
      {"unsigned long long int", FileType::UInt64},
      {"uint64", FileType::UInt64},
      {"uint64_t", FileType::UInt64},
      {"float", FileType::Float32},
      {"double", FileType::Float64}};
  const auto it = kTypes.find(asciiLower(raw));
  if (it == kTypes.end()) fail(what, ": type = '", raw, "' is not a scalar type Voxplore reads");
  return it->second;
}

/// Parses a number strictly: the whole token must be a finite number.
double parseNumber(const std::string& token, const std::string& what, const std::string& field) {
  const auto v = parseDouble(token);
  if (!v) fail(what, ": ", field, " = '", token, "' is not a number");
  return *v;
}

std::int64_t parseInteger(const std::string& token, const std::string& what,
                          const std::string& field) {
  const auto v = parseInt64(token);
  if (!v) fail(what, ": ", field, " = '", token, "' is not an integer in range");
  return *v;
}

/// Parses "(a,b,c)" vectors, or "none"; `noneAt` gets the entry index of the first "none"
/// (counting vectors and nones), or -1.
std::vector<glm::dvec3> parseVectors(const std::string& value, const std::string& what,
                                     const std::string& field, int* noneAt) {
  std::vector<glm::dvec3> out;
  std::size_t pos = 0;
  *noneAt = -1;
  int entries = 0;
  while (true) {
    pos = value.find_first_not_of(" \t", pos);
    if (pos == std::string::npos) break;
    if (value.compare(pos, 4, "none") == 0) {
      if (*noneAt < 0) *noneAt = entries;
      ++entries;
      pos += 4;
      continue;
    }
    ++entries;
    if (value[pos] != '(') fail(what, ": ", field, " = '", value, "' is not a list of vectors");
    const auto close = value.find(')', pos);
    if (close == std::string::npos) fail(what, ": ", field, " has an unclosed '('");
    std::string inner = value.substr(pos + 1, close - pos - 1);
    for (char& c : inner)
      if (c == ',') c = ' ';
    const auto parts = splitWords(inner);
    if (parts.size() != 3) fail(what, ": ", field, " vectors must have 3 components");
    glm::dvec3 v;
    for (int a = 0; a < 3; ++a) {
      v[a] = parseNumber(parts[static_cast<std::size_t>(a)], what, field);
      if (!std::isfinite(v[a])) fail(what, ": ", field, " has a non-finite component");
    }
    out.push_back(v);
    pos = close + 1;
  }
  return out;
}

}  // namespace

namespace {

/// Everything the header says: where the voxels are and how to place them.
struct NrrdLayout {
  FileType type;
  Dims dims;
  std::size_t steps = 1;  ///< the time axis of a 4D file (its fourth axis), else 1
  std::uint64_t stepBytes = 0, totalBytes = 0;  ///< one step's and all steps' voxel bytes
  bool gzip = false, swap = false;
  glm::dvec3 spacing{1.0}, origin{0.0};
  glm::dmat3 axes{1.0};  ///< column a: index axis a's world direction (space directions)
  Orientation orientation;
  PatientAxes patient = PatientAxes::None;
  std::string dataPath;
  std::uint64_t offset = 0, inflatedSkip = 0;
};

/// The header's text: its lines, and where the attached data would start.
struct HeaderText {
  std::string text;              ///< the lines, each ending in '\n'
  std::uint64_t dataOffset = 0;  ///< the offset of the first byte after the header
  bool blankLineSeen = false;    ///< the header ended with a blank line (attached data)
};

/// The text lines up to a blank line (attached data) or the end of the file; refuses a header
/// over 1 MB or one without the NRRD magic.
HeaderText readHeaderText(const File& file, const std::string& what) {
  HeaderText h;
  h.text.reserve(4096);
  std::string line;
  int c;
  std::uint64_t pos = 0;
  while ((c = std::fgetc(file.get())) != EOF) {
    ++pos;
    if (pos > kMaxHeaderBytes) fail(what, ": header is longer than 1 MB");
    if (c == '\n') {
      if (trimSpace(line).empty() && !h.text.empty()) {
        h.blankLineSeen = true;
        break;
      }
      h.text += line;
      h.text += '\n';
      line.clear();
    } else {
      line += static_cast<char>(c);
    }
  }
  if (!line.empty()) h.text += line + '\n';
  h.dataOffset = pos;
  if (h.text.compare(0, 4, "NRRD") != 0) fail(what, ": not a NRRD file (no NRRD magic)");
  return h;
}

/// The header's fields by lower-case name, and the file's name for messages.
struct NrrdFields {
  std::map<std::string, std::string> values;
  std::string what;

  const std::string* find(const std::string& name) const {
    const auto it = values.find(name);
    return it == values.end() ? nullptr : &it->second;
  }
  const std::string& required(const std::string& name) const {
    const std::string* v = find(name);
    if (!v) fail(what, ": required field '", name, "' is missing");
    return *v;
  }
};

/// The 'field: value' lines after the magic; comments and 'key:=value' pairs are skipped.
NrrdFields parseFields(const std::string& header, const std::string& what) {
  NrrdFields fields;
  fields.what = what;
  std::istringstream lines(header);
  std::string line;
  std::getline(lines, line);  // magic
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(": ");
    if (colon == std::string::npos) {
      if (line.find(":=") != std::string::npos) continue;  // key/value pairs: not ours
      std::string shown = line.substr(0, 60);
      for (char& ch : shown)
        if (!std::isprint(static_cast<unsigned char>(ch))) ch = '?';
      fail(what, ": header line '", shown, "' is not 'field: value'");
    }
    fields.values[asciiLower(trimSpace(line.substr(0, colon)))] = trimSpace(line.substr(colon + 2));
  }
  return fields;
}

/// A 4D file's kinds, when given: the first three axes are space, the fourth time (a vector or
/// colour axis first is not a time series).
void checkKinds(const NrrdFields& fields) {
  const std::string* k = fields.find("kinds");
  if (!k) return;
  const auto kinds = splitWords(*k);
  if (kinds.size() != 4) fail(fields.what, ": kinds has ", kinds.size(), " entries, must be 4");
  for (std::size_t a = 0; a < 3; ++a) {
    const std::string kind = asciiLower(kinds[a]);
    if (kind != "domain" && kind != "space" && kind != "???" && kind != "none")
      fail(fields.what, ": kinds[", a, "] = '", kinds[a],
           "'; Voxplore reads 4D files whose first three axes are space and the fourth time");
  }
}

/// dimension (3, or 4 with time as the fourth axis) and sizes.
void parseSizes(const NrrdFields& fields, NrrdLayout& l) {
  const std::string& what = fields.what;
  const std::int64_t dimension = parseInteger(fields.required("dimension"), what, "dimension");
  if (dimension != 3 && dimension != 4)
    fail(what, ": dimension = ", dimension, ", must be 3 (a volume) or 4 (volumes over time)");
  const auto sizeWords = splitWords(fields.required("sizes"));
  if (sizeWords.size() != static_cast<std::size_t>(dimension))
    fail(what, ": sizes has ", sizeWords.size(), " entries, must be ", dimension);
  for (int a = 0; a < static_cast<int>(dimension); ++a) {
    const std::int64_t n =
        parseInteger(sizeWords[static_cast<std::size_t>(a)], what, format("sizes[", a, "]"));
    if (n <= 0) fail(what, ": sizes[", a, "] = ", n, ", must be > 0");
    if (a < 3)
      l.dims[a] = n;
    else
      l.steps = static_cast<std::size_t>(n);
  }
  if (dimension == 4) checkKinds(fields);
}

/// True for gzip encoding, false for raw.
bool parseEncoding(const NrrdFields& fields) {
  const std::string encoding = asciiLower(fields.required("encoding"));
  if (encoding == "gzip" || encoding == "gz") return true;
  if (encoding != "raw")
    fail(fields.what, ": encoding = '", encoding, "' is not supported (use raw or gzip)");
  return false;
}

/// True when the voxels must be byte-swapped (big endian, more than one byte each); endian is
/// required only then, but checked whenever it is given.
bool parseEndian(const NrrdFields& fields, FileType type) {
  bool swap = false;
  const std::string* endianField = fields.find("endian");
  if (fileTypeSize(type) > 1 || endianField) {
    const std::string endian = asciiLower(endianField ? *endianField : fields.required("endian"));
    if (endian == "big")
      swap = fileTypeSize(type) > 1;
    else if (endian != "little")
      fail(fields.what, ": endian = '", endian, "', must be little or big");
  }
  return swap;
}

/// Spacing and axis directions from space directions (or spacings), space origin, and the
/// patient axes of the space.
void parseGeometry(const NrrdFields& fields, NrrdLayout& l) {
  const std::string& what = fields.what;
  const bool fourD = splitWords(fields.required("sizes")).size() == 4;
  if (fields.find("space directions") && fields.find("spacings"))
    for (const auto& w : splitWords(*fields.find("spacings")))
      if (asciiLower(w) != "nan")
        fail(what,
             ": gives both space directions and spacings; NRRD allows spacings only as nan then");
  if (const std::string* sd = fields.find("space directions")) {
    int noneAt = -1;
    const auto vectors = parseVectors(*sd, what, "space directions", &noneAt);
    if (vectors.size() != 3) fail(what, ": space directions must give 3 vectors");
    if (fourD && noneAt != 3)
      fail(what, ": space directions must give 3 vectors and then none for the time axis");
    for (int a = 0; a < 3; ++a) {
      const glm::dvec3& v = vectors[static_cast<std::size_t>(a)];
      l.spacing[a] = glm::length(v);
      if (l.spacing[a] == 0.0) fail(what, ": space directions vector ", a + 1, " has zero length");
      l.axes[a] = v;
    }
  } else if (const std::string* sp = fields.find("spacings")) {
    const auto words = splitWords(*sp);
    const std::size_t axes = fourD ? 4 : 3;  // a time axis's spacing is not used
    if (words.size() != axes)
      fail(what, ": spacings has ", words.size(), " entries, must be ", axes);
    for (int a = 0; a < 3; ++a) {
      l.spacing[a] =
          parseNumber(words[static_cast<std::size_t>(a)], what, format("spacings[", a, "]"));
    }
  }
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(l.spacing[a]) || l.spacing[a] <= 0.0)
      fail(what, ": spacing[", a, "] = ", l.spacing[a], ", must be finite and > 0");
  if (const std::string* so = fields.find("space origin")) {
    int noneAt = -1;
    const auto vectors = parseVectors(*so, what, "space origin", &noneAt);
    if (vectors.size() != 1) fail(what, ": space origin must be one vector");
    l.origin = vectors[0];
  }
  if (const std::string* space = fields.find("space")) {
    const std::string sp = asciiLower(*space);
    if (sp == "right-anterior-superior" || sp == "ras") l.patient = PatientAxes::RAS;
    if (sp == "left-posterior-superior" || sp == "lps") l.patient = PatientAxes::LPS;
    if (sp == "left-anterior-superior" || sp == "las") {
      // RAS with x reversed.
      l.patient = PatientAxes::RAS;
      for (int a = 0; a < 3; ++a) l.axes[a].x = -l.axes[a].x;
      l.origin.x = -l.origin.x;
    }
  }
}

/// Where the voxels are: after the header, or in a detached data file.
void locateData(const NrrdFields& fields, const std::string& path, const HeaderText& header,
                NrrdLayout& l) {
  const std::string& what = fields.what;
  l.dataPath = path;
  l.offset = header.dataOffset;
  if (const std::string* df =
          fields.find("data file") ? fields.find("data file") : fields.find("datafile")) {
    if (df->rfind("LIST", 0) == 0 || splitWords(*df).size() > 1)
      fail(what, ": data file lists several files; Voxplore reads one data file");
    std::filesystem::path p(*df);
    if (p.is_relative()) p = std::filesystem::path(path).parent_path() / p;
    l.dataPath = p.string();
    l.offset = 0;
    std::error_code ec;
    if (df->find('\0') != std::string::npos || !std::filesystem::exists(p, ec))
      fail(what, ": data file ", baseName(l.dataPath), ": no such file");
    if (!std::filesystem::is_regular_file(p, ec))
      fail(what, ": data file ", baseName(l.dataPath), " is not a regular file");
  } else if (!header.blankLineSeen) {
    fail(what, ": header has no blank line before the data and names no data file");
  }
}

/// Moves the data offset past line skip lines and byte skip bytes (inflated bytes for gzip).
void applySkips(const NrrdFields& fields, NrrdLayout& l) {
  const std::string& what = fields.what;
  const std::uint64_t dataSize = fileSize(l.dataPath);
  if (const std::string* ls = fields.find("line skip")) {
    const std::int64_t lines = parseInteger(*ls, what, "line skip");
    if (lines < 0) fail(what, ": line skip = ", lines, ", must be >= 0");
    File df(l.dataPath, "rb");
    df.seek(l.offset);
    for (std::int64_t n = 0; n < lines; ++n) {
      int c;
      while ((c = std::fgetc(df.get())) != EOF && c != '\n') ++l.offset;
      if (c == EOF) fail(what, ": line skip = ", lines, " passes the end of the data file");
      ++l.offset;
    }
  }
  l.stepBytes = checkedVolumeBytes(l.dims, fileTypeSize(l.type), what);
  if (l.steps > (std::uint64_t{1} << 62) / l.stepBytes)
    fail(what, ": sizes[3] = ", l.steps, " time steps of ", l.stepBytes,
         " bytes each overflow 64 bits");
  l.totalBytes = l.stepBytes * l.steps;
  const std::uint64_t bytes = l.totalBytes;
  if (const std::string* bs = fields.find("byte skip")) {
    const std::int64_t skip = parseInteger(*bs, what, "byte skip");
    if (skip == -1) {
      if (l.gzip) fail(what, ": byte skip = -1 is only allowed with raw encoding");
      if (dataSize < bytes)
        fail(what, ": declares ", bytes, " bytes of voxels but the data file holds ", dataSize);
      l.offset = dataSize - bytes;
    } else if (skip < 0) {
      fail(what, ": byte skip = ", skip, ", must be >= -1");
    } else if (l.gzip) {
      l.inflatedSkip = static_cast<std::uint64_t>(skip);  // counts inflated bytes (NRRD spec)
    } else {
      l.offset += static_cast<std::uint64_t>(skip);
    }
  }
}

/// Reads and checks the whole header, in the order of its steps (so a file with several faults
/// is refused for the first of them).
NrrdLayout parseNrrdHeader(const std::string& path) {
  const std::string what = baseName(path);
  fileSize(path);  // a clear sentence when the file is missing
  File file(path, "rb");
  const HeaderText header = readHeaderText(file, what);
  const NrrdFields fields = parseFields(header.text, what);
  NrrdLayout l;
  l.type = parseNrrdType(fields.required("type"), what);
  parseSizes(fields, l);
  l.gzip = parseEncoding(fields);
  l.swap = parseEndian(fields, l.type);
  parseGeometry(fields, l);
  l.orientation = orientationOf(l.axes, l.origin, l.dims, l.spacing, what + ": space directions");
  locateData(fields, path, header, l);
  applySkips(fields, l);
  return l;
}

}  // namespace

Volume readNrrd(const std::string& path, const Progress& progress, std::size_t time) {
  const NrrdLayout l = parseNrrdHeader(path);
  const std::string what = baseName(path);
  if (time >= l.steps) fail(what, ": ", timeStepRange(l.steps, time));
  if (l.steps > 1 && !l.gzip) {
    const std::uint64_t size = fileSize(l.dataPath);
    if (l.offset > size || size - l.offset < l.totalBytes)
      fail(what, ": declares ", l.steps, " time steps of ", l.stepBytes, " bytes at byte ",
           l.offset, " but ", baseName(l.dataPath), " holds only ", size, " bytes");
  }
  // Only this step's bytes are read: a raw file seeks to them, a gzip stream inflates past the
  // steps before it without keeping them.
  const std::uint64_t before = l.stepBytes * time;
  Volume volume = l.gzip ? loadPayload(l.dataPath, l.offset, l.inflatedSkip + before, true, l.dims,
                                       l.type, l.swap, what, progress)
                         : loadPayload(l.dataPath, l.offset + before, 0, false, l.dims, l.type,
                                       l.swap, what, progress);
  volume.setSpacing(l.spacing);
  // Axes reversed so that spacing stays positive and the rest is a rotation (model section 1).
  applyOrientation(volume, l.orientation);
  volume.setPatientAxes(l.patient);
  volume.source = path;
  volume.finalize();
  return volume;
}

VolumeHeader probeNrrd(const std::string& path) {
  const NrrdLayout l = parseNrrdHeader(path);
  VolumeHeader h;
  h.format = "NRRD";
  h.dims = l.dims;
  h.fileType = fileTypeName(l.type);
  h.storedAs = storageTypeFor(l.type);
  h.spacing = l.spacing;
  h.origin = l.orientation.origin;
  if (l.orientation.rotated()) h.direction = l.orientation.direction;
  h.patientAxes = l.patient;
  h.compressed = l.gzip;
  h.timeSteps = l.steps;
  return h;
}

namespace {
const char* nrrdTypeName(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8:
      return "uint8";
    case VoxelType::Int16:
      return "int16";
    case VoxelType::UInt16:
      return "uint16";
    case VoxelType::Float32:
      return "float";
  }
  return "uint8";
}
}  // namespace

std::string nrrdHeader(const Dims& dims, VoxelType type, glm::dvec3 spacing, glm::dvec3 origin,
                       const std::string& encoding, const glm::dmat3& direction, PatientAxes axes) {
  std::ostringstream out;
  out.precision(17);
  out << "NRRD0004\n"
      << "# written by Voxplore\n"
      << "type: " << nrrdTypeName(type) << "\n"
      << "dimension: 3\n"
      << "sizes: " << dims[0] << " " << dims[1] << " " << dims[2] << "\n"
      << (axes == PatientAxes::LPS   ? "space: left-posterior-superior\n"
          : axes == PatientAxes::RAS ? "space: right-anterior-superior\n"
                                     : "space dimension: 3\n")
      << "space directions:";
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 v = direction[a] * spacing[a];
    out << " (" << v.x << "," << v.y << "," << v.z << ")";
  }
  out << "\n"
      << "space origin: (" << origin.x << "," << origin.y << "," << origin.z << ")\n"
      << "endian: little\n"
      << "encoding: " << encoding << "\n";
  std::string header = out.str();
  // Raw voxels start on a 64-byte boundary (a comment line pads the header), so that readers
  // can map them in place (core/mapped_file.h) whatever their type.
  if (encoding == "raw") {
    std::size_t pad = (64 - (header.size() + 1) % 64) % 64;
    if (pad == 1) pad += 64;
    if (pad > 0) header += "#" + std::string(pad - 2, ' ') + "\n";
  }
  return header + "\n";
}

namespace {
/// Deflates `bytes` as one gzip stream into the file, a megabyte of output at a time.
void writeGzip(AtomicFile& file, const std::uint8_t* src, std::uint64_t bytes) {
  z_stream zs{};
  if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    fail(baseName(file.path()), ": cannot start gzip compression");
  struct End {
    z_stream* z;
    ~End() { deflateEnd(z); }
  } end{&zs};
  std::vector<unsigned char> buf(1 << 20);
  std::uint64_t left = bytes;
  int rc = Z_OK;
  do {
    const uInt chunk = static_cast<uInt>(std::min<std::uint64_t>(left, 1u << 24));
    zs.next_in = const_cast<Bytef*>(src);
    zs.avail_in = chunk;
    src += chunk;
    left -= chunk;
    const int flush = left == 0 ? Z_FINISH : Z_NO_FLUSH;
    do {
      zs.next_out = buf.data();
      zs.avail_out = static_cast<uInt>(buf.size());
      rc = deflate(&zs, flush);
      if (rc == Z_STREAM_ERROR) fail(baseName(file.path()), ": gzip compression failed");
      file.write(buf.data(), buf.size() - zs.avail_out);
    } while (zs.avail_out == 0);
  } while (left > 0 || rc != Z_STREAM_END);
}
}  // namespace

void writeNrrd(const Volume& volume, const std::string& path, bool gzip) {
  AtomicFile file(path);
  file.write(nrrdHeader(volume.dims(), volume.type(), volume.spacing(), volume.origin(),
                        gzip ? "gzip" : "raw", volume.direction(), volume.patientAxes()));
  if (gzip)
    writeGzip(file, volume.data(), volume.bytes());
  else
    file.write(volume.data(), volume.bytes());
  file.commit();
}

void writeNrrdStreamed(const std::string& path, const Dims& dims, VoxelType type,
                       glm::dvec3 spacing, glm::dvec3 origin,
                       const std::function<void(const VoxelSink&)>& produce) {
  const std::uint64_t bytes = checkedVolumeBytes(dims, voxelSize(type), baseName(path));
  AtomicFile file(path);
  file.write(nrrdHeader(dims, type, spacing, origin, "raw"));
  std::uint64_t written = 0;
  produce([&](const void* data, std::size_t n) {
    if (n > bytes - written)
      fail(baseName(path), ": more voxel bytes than the ", bytes, " of the volume");
    file.write(data, n);
    written += n;
  });
  if (written != bytes)
    fail(baseName(path), ": ", written, " voxel bytes instead of the ", bytes, " of the volume");
  file.commit();
}

}  // namespace voxplore
