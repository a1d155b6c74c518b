// MetaImage: where the voxels are (after the header, one data file, a LIST of files or a printf
// pattern of slice files), and the volume read from them.
#include "io/metaimage.h"

#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "core/parse.h"
#include "io/file_util.h"
#include "io/metaimage_internal.h"
#include "io/volume_ops.h"

namespace voxplore {

namespace fs = std::filesystem;
using metaimage::Layout;

namespace {

/// The header with its voxels located: one part per data file, in order.
struct Located {
  Layout layout;
  std::vector<PayloadPart> parts;
  std::string data;  ///< where the voxels are, for `info`: "scan.raw", "LIST of 4 files ..."
};

/// A data file named in the header, relative to the header's folder; it must exist.
std::string resolveDataFile(const std::string& header, const std::string& name,
                            const std::string& what) {
  fs::path p(name);
  if (p.is_relative()) p = fs::path(header).parent_path() / p;
  std::error_code ec;
  if (name.find('\0') != std::string::npos || !fs::exists(p, ec))
    fail(what, ": data file ", name, ": no such file");
  if (!fs::is_regular_file(p, ec)) fail(what, ": data file ", name, " is not a regular file");
  return p.string();
}

/// The part of `bytes` voxel bytes in `path`, placed by HeaderSize (an absolute offset, or -1
/// for the end of the file) or, without it, at `defaultOffset`.
PayloadPart placePart(const Layout& l, const std::string& path, std::uint64_t bytes,
                      std::uint64_t defaultOffset) {
  PayloadPart p{path, defaultOffset, 0, bytes, l.compressed};
  if (l.headerSize > 0) p.offset = static_cast<std::uint64_t>(l.headerSize);
  if (l.headerSize == -1) {
    const std::uint64_t size = fileSize(path);
    if (size < bytes)
      fail(l.what, ": HeaderSize = -1 but ", baseName(path), " holds only ", size, " of the ",
           bytes, " voxel bytes");
    p.offset = size - bytes;
  }
  return p;
}

/// CompressedDataSize bounds the one compressed stream: it must fit in the file and be able to
/// hold the voxels.
void checkCompressedSize(const Layout& l, const PayloadPart& p) {
  if (!l.compressed || l.compressedSize == 0) return;
  const std::uint64_t size = fileSize(p.path);
  if (p.offset > size || size - p.offset < l.compressedSize)
    fail(l.what, ": CompressedDataSize = ", l.compressedSize, " but ", baseName(p.path),
         " holds only ", p.offset > size ? 0 : size - p.offset, " bytes from byte ", p.offset);
  if (p.bytes > maxInflatedBytes(l.compressedSize))
    fail(l.what, ": declares ", p.bytes,
         " bytes of voxels, more than CompressedDataSize = ", l.compressedSize, " can hold");
}

/// The LIST's file names: the lines after ElementDataFile, one per file.
std::vector<std::string> listedNames(const std::string& path, std::uint64_t offset,
                                     std::uint64_t count, const std::string& what) {
  File f(path, "rb");
  f.seek(offset);
  std::vector<std::string> names;
  std::string line;
  int c;
  do {
    c = std::fgetc(f.get());
    if (c != EOF && c != '\n') {
      if (line.size() > 4096) fail(what, ": a file name of the LIST is longer than 4096 bytes");
      line += static_cast<char>(c);
      continue;
    }
    if (const std::string name = trimSpace(line); !name.empty()) names.push_back(name);
    line.clear();
  } while (c != EOF && names.size() < count);
  if (names.size() < count)
    fail(what, ": ElementDataFile = LIST names ", names.size(), " file",
         names.size() == 1 ? "" : "s", ", DimSize needs ", count);
  return names;
}

/// The number of voxels in each file when each holds `fileDims` of the NDims axes.
std::uint64_t voxelsPerFile(const Layout& l, int fileDims) {
  std::uint64_t n = 1;
  for (int a = 0; a < fileDims; ++a) n *= static_cast<std::uint64_t>(l.sizes[std::size_t(a)]);
  return n;
}

void locateList(const std::string& path, const metaimage::HeaderText& h, Located& out) {
  const Layout& l = out.layout;
  const auto words = splitWords(l.dataFile);
  int fileDims = l.ndims - 1;
  if (words.size() > 2) fail(l.what, ": ElementDataFile = '", l.dataFile, "' is not LIST [ND]");
  if (words.size() == 2) {
    std::string d = words[1];
    if (!d.empty() && (d.back() == 'D' || d.back() == 'd')) d.pop_back();
    const auto n = parseInt64(d);
    if (!n || *n < 0)
      fail(l.what, ": ElementDataFile = '", l.dataFile, "': '", words[1],
           "' is not a number of dimensions");
    // MetaIO takes 0 or more than NDims for NDims - 1.
    if (*n > 0 && *n <= l.ndims) fileDims = static_cast<int>(*n);
  }
  const std::uint64_t perFile = voxelsPerFile(l, fileDims);
  const std::uint64_t files =
      static_cast<std::uint64_t>(l.dims[0] * l.dims[1] * l.dims[2]) / perFile;
  const std::vector<std::string> names = listedNames(path, h.dataOffset, files, l.what);
  for (const std::string& name : names)
    out.parts.push_back(
        placePart(l, resolveDataFile(path, name, l.what), perFile * fileTypeSize(l.type), 0));
  out.data = format("LIST of ", names.size(), " file", names.size() == 1 ? "" : "s", ": ",
                    names.front(), names.size() > 1 ? " ... " + names.back() : "");
}

/// A printf pattern with one %d (flags 0, width up to 32; %% is a '%').
struct Pattern {
  std::string before, after;
  bool zeros = false;
  int width = 0;

  std::string name(std::int64_t v) const {
    std::string digits = std::to_string(v < 0 ? -v : v);
    const std::string sign = v < 0 ? "-" : "";
    std::string number = sign + digits;
    if (static_cast<int>(number.size()) < width) {
      const std::size_t pad = static_cast<std::size_t>(width) - number.size();
      number = zeros ? sign + std::string(pad, '0') + digits : std::string(pad, ' ') + number;
    }
    return before + number + after;
  }
};

Pattern parsePattern(const std::string& text, const std::string& what) {
  Pattern p;
  bool seen = false;
  const auto bad = [&] {
    fail(what, ": ElementDataFile pattern '", text,
         "' must hold one %d conversion (e.g. slice%03d.raw)");
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    std::string& out = seen ? p.after : p.before;
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 1 < text.size() && text[i + 1] == '%') {
      out += '%';
      ++i;
      continue;
    }
    if (seen) bad();
    std::size_t j = i + 1;
    if (j < text.size() && text[j] == '0') {
      p.zeros = true;
      ++j;
    }
    while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j])) && p.width <= 32)
      p.width = p.width * 10 + (text[j++] - '0');
    if (p.width > 32 || j >= text.size() || (text[j] != 'd' && text[j] != 'i')) bad();
    seen = true;
    i = j;
  }
  if (!seen) bad();
  return p;
}

void locatePattern(const std::string& path, Located& out) {
  const Layout& l = out.layout;
  const std::string& what = l.what;
  // The name, then up to three integers: first, last and step (MetaIO's form); the name may
  // hold spaces.
  auto words = splitWords(l.dataFile);
  std::vector<std::int64_t> numbers;
  while (words.size() > 1 && numbers.size() < 3) {
    const auto v = parseInt64(words.back());
    if (!v) break;
    if (*v < -(std::int64_t(1) << 31) || *v >= (std::int64_t(1) << 31))
      fail(what, ": ElementDataFile pattern number ", *v, " is out of range");
    numbers.insert(numbers.begin(), *v);
    words.pop_back();
  }
  std::string text = words[0];
  for (std::size_t i = 1; i < words.size(); ++i) text += " " + words[i];
  if (text.find('%') == std::string::npos)
    fail(what, ": ElementDataFile = '", l.dataFile,
         "': the words after the pattern must be "
         "numbers (first, last, step)");
  const Pattern pattern = parsePattern(text, what);
  const std::int64_t files = l.sizes.back();
  const std::int64_t first = numbers.empty() ? 1 : numbers[0];
  const std::int64_t last = numbers.size() >= 2 ? numbers[1] : first + files - 1;
  std::int64_t step = 1;
  if (numbers.size() == 2) step = std::max<std::int64_t>(1, (last - first) / files);  // MetaIO
  if (numbers.size() == 3) step = numbers[2];
  if (step <= 0) fail(what, ": ElementDataFile pattern step = ", step, ", must be > 0");
  if (last < first) fail(what, ": ElementDataFile pattern runs from ", first, " down to ", last);
  const std::int64_t named = 1 + (last - first) / step;
  if (named < files)
    fail(what, ": ElementDataFile pattern names ", named, " file", named == 1 ? "" : "s", " (",
         first, " to ", last, " step ", step, "), DimSize says ", files);
  const std::uint64_t perFile = voxelsPerFile(l, l.ndims - 1) * fileTypeSize(l.type);
  for (std::int64_t i = 0; i < files; ++i) {
    const std::string name = pattern.name(first + i * step);
    out.parts.push_back(placePart(l, resolveDataFile(path, name, what), perFile, 0));
  }
  out.data = format(files, " file", files == 1 ? "" : "s", " ", text, ", ", first, " to ",
                    first + (files - 1) * step, " step ", step);
}

Located locate(const std::string& path) {
  const std::string what = baseName(path);
  fileSize(path);  // a clear sentence when the file is missing
  metaimage::HeaderText header;
  {
    File file(path, "rb");
    header = metaimage::readHeaderText(file, what);
  }
  Located out;
  out.layout = metaimage::parseLayout(header, what);
  Layout& l = out.layout;
  const std::uint64_t bytes = checkedVolumeBytes(l.dims, fileTypeSize(l.type), what);
  const std::string& df = l.dataFile;
  if (df == "LOCAL" || df == "Local" || df == "local") {
    out.parts.push_back(placePart(l, path, bytes, header.dataOffset));
    out.data = "LOCAL (after the header)";
  } else if (df == "LIST" || df.rfind("LIST ", 0) == 0 || df.rfind("LIST\t", 0) == 0) {
    locateList(path, header, out);
  } else if (df.find('%') != std::string::npos) {
    locatePattern(path, out);
  } else {
    std::string name = df;
    // MetaIO also finds a data file gzipped beside the name.
    std::error_code ec;
    fs::path p(df);
    if (p.is_relative()) p = fs::path(path).parent_path() / p;
    if (df.find('\0') == std::string::npos && !fs::exists(p, ec) &&
        fs::is_regular_file(p.string() + ".gz", ec)) {
      name += ".gz";
      l.compressed = true;
    }
    out.parts.push_back(placePart(l, resolveDataFile(path, name, what), bytes, 0));
    out.data = name;
  }
  if (out.parts.size() == 1) checkCompressedSize(l, out.parts[0]);
  return out;
}

}  // namespace

Volume readMetaImage(const std::string& path, const Progress& progress) {
  const Located m = locate(path);
  const Layout& l = m.layout;
  Volume volume = loadPayloadParts(m.parts, l.dims, l.type, l.swap, l.what, progress);
  volume.setSpacing(l.spacing);
  // Axes reversed so that spacing stays positive and the rest is a rotation (model section 1).
  applyOrientation(volume, orientationOf(l.axes, l.origin, l.dims, l.spacing, l.what));
  if (l.anatomical) volume.setPatientAxes(PatientAxes::LPS);
  volume.source = path;
  volume.finalize();
  return volume;
}

VolumeHeader probeMetaImage(const std::string& path) {
  const Located m = locate(path);
  const Layout& l = m.layout;
  VolumeHeader h;
  h.format = "MetaImage";
  h.dims = l.dims;
  h.fileType = fileTypeName(l.type);
  h.storedAs = storageTypeFor(l.type);
  h.spacing = l.spacing;
  const Orientation o = orientationOf(l.axes, l.origin, l.dims, l.spacing, l.what);
  h.origin = o.origin;
  if (o.rotated()) h.direction = o.direction;
  if (l.anatomical) h.patientAxes = PatientAxes::LPS;
  h.compressed = l.compressed;
  h.dataFiles = m.data;
  return h;
}

bool looksLikeMetaImage(const std::string& head) {
  const auto start = head.find_first_not_of(" \t\r\n");
  if (start == std::string::npos) return false;
  for (const char* key : {"ObjectType", "NDims"}) {
    const std::size_t n = std::char_traits<char>::length(key);
    if (head.compare(start, n, key) != 0) continue;
    const auto eq = head.find_first_not_of(" \t", start + n);
    if (eq != std::string::npos && head[eq] == '=') return true;
  }
  return false;
}

}  // namespace voxplore
