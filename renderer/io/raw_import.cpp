#include "io/raw_import.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <vector>

#include "core/error.h"
#include "core/parse.h"
#include "io/file_util.h"
#include "io/volume_io.h"

namespace voxplore {

namespace {

bool isAlnum(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0;
}

std::optional<FileType> typeWord(const std::string& w) {
  static const std::pair<const char*, FileType> kWords[] = {
      {"uint8", FileType::UInt8},   {"int8", FileType::Int8},       {"int16", FileType::Int16},
      {"uint16", FileType::UInt16}, {"int32", FileType::Int32},     {"uint32", FileType::UInt32},
      {"float", FileType::Float32}, {"float32", FileType::Float32}, {"float64", FileType::Float64},
      {"double", FileType::Float64}};
  for (const auto& [name, type] : kWords)
    if (w == name) return type;
  return std::nullopt;
}

/// "256x256x108" as dims, when the word is exactly three positive whole numbers joined by x.
std::optional<Dims> dimsWord(const std::string& w) {
  Dims d{0, 0, 0};
  std::size_t at = 0;
  for (int a = 0; a < 3; ++a) {
    const std::size_t end = w.find('x', at);
    const std::string part = w.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos)
      return std::nullopt;
    const auto v = parseInt64(part);
    if (!v || *v <= 0) return std::nullopt;
    d[static_cast<std::size_t>(a)] = *v;
    if ((a < 2) != (end != std::string::npos)) return std::nullopt;  // two x, no more
    at = end + 1;
  }
  return d;
}

/// The first run of digits and x inside a word that reads as dims ("vol256x256x108" too).
std::optional<Dims> dimsIn(const std::string& w) {
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(w[i]))) continue;
    std::size_t end = i;
    while (end < w.size() && (std::isdigit(static_cast<unsigned char>(w[end])) || w[end] == 'x'))
      ++end;
    while (end > i && w[end - 1] == 'x') --end;
    if (const auto d = dimsWord(w.substr(i, end - i))) return d;
    i = end;
  }
  return std::nullopt;
}

/// Digits in groups of three: 14155776 -> "14,155,776".
std::string grouped(std::uint64_t n) {
  const std::string digits = std::to_string(n);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

std::string voxelsText(const Dims& d, FileType t) {
  return format(d[0], " x ", d[1], " x ", d[2], " ", fileTypeName(t), " voxels");
}

}  // namespace

RawNameHints rawHintsFromName(const std::string& fileName) {
  std::string name = std::filesystem::path(fileName).filename().string();
  for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
  std::vector<std::string> words;
  std::string word;
  for (const char c : name + ".") {
    if (isAlnum(c)) {
      word += c;
    } else if (!word.empty()) {
      words.push_back(word);
      word.clear();
    }
  }
  RawNameHints h;
  for (const std::string& w : words) {
    if (!h.dims)
      if (const auto d = dimsIn(w)) {
        h.dims = d;
        if (*d == dimsWord(w)) continue;  // the whole word
      }
    if (w == "le" || w == "be") {
      h.bigEndian = w == "be";
      continue;
    }
    if (!h.type) {
      if (const auto t = typeWord(w)) {
        h.type = t;
      } else if (w.size() > 2 && (w.ends_with("le") || w.ends_with("be"))) {
        if (const auto t2 = typeWord(w.substr(0, w.size() - 2))) {
          h.type = t2;
          h.bigEndian = w.ends_with("be");
        }
      }
    }
  }
  // A byte has no order (as parseRawType says).
  if (h.type && fileTypeSize(*h.type) == 1) h.bigEndian.reset();
  return h;
}

RawSizeCheck checkRawSize(const RawDescriptor& d, std::uint64_t fileBytes) {
  RawSizeCheck c;
  c.fileBytes = fileBytes;
  try {
    c.dataBytes = checkedVolumeBytes(d.dims, fileTypeSize(d.type), "raw layout");
  } catch (const Error&) {
    c.message = format("The size of ", voxelsText(d.dims, d.type), " overflows 64 bits.");
    return c;
  }
  if (d.headerBytes > UINT64_MAX - c.dataBytes) {
    c.message = format("The header and the voxels together overflow 64 bits.");
    return c;
  }
  c.neededBytes = d.headerBytes + c.dataBytes;
  c.fits = c.neededBytes <= fileBytes;
  if (!c.fits) {
    c.message = format("The file has ", grouped(fileBytes), " bytes, fewer than the ",
                       grouped(c.neededBytes), " that a ", grouped(d.headerBytes),
                       "-byte header and ", voxelsText(d.dims, d.type), " need.");
  } else if (c.neededBytes < fileBytes) {
    const std::uint64_t extra = fileBytes - c.neededBytes;
    c.message = format("The file has ", grouped(extra),
                       " bytes more than the header and the voxels need; they are ignored at its"
                       " end (if they come first, set the header to ",
                       grouped(d.headerBytes + extra), " bytes).");
  }
  return c;
}

std::optional<std::uint64_t> guessRawHeaderBytes(const Dims& dims, FileType type,
                                                 std::uint64_t fileBytes) {
  RawDescriptor d;
  d.dims = dims;
  d.type = type;
  const RawSizeCheck c = checkRawSize(d, fileBytes);
  if (!c.fits || c.dataBytes == fileBytes) return std::nullopt;
  const std::uint64_t extra = fileBytes - c.dataBytes;
  const auto slice = std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * fileTypeSize(type);
  if (extra >= slice) return std::nullopt;
  return extra;
}

std::optional<Dims> guessCubeDims(FileType type, std::uint64_t fileBytes) {
  const std::uint64_t size = fileTypeSize(type);
  if (fileBytes == 0 || fileBytes % size) return std::nullopt;
  const std::uint64_t voxels = fileBytes / size;
  const auto n = std::uint64_t(std::llround(std::cbrt(double(voxels))));
  for (std::uint64_t m = n > 0 ? n - 1 : 0; m <= n + 1; ++m)
    if (m > 0 && m * m * m == voxels)
      return Dims{std::int64_t(m), std::int64_t(m), std::int64_t(m)};
  return std::nullopt;
}

RawDescriptor suggestRawLayout(const std::string& fileName, std::uint64_t fileBytes) {
  const RawNameHints h = rawHintsFromName(fileName);
  RawDescriptor d;
  d.dims = {1, 1, 1};
  d.bigEndian = h.bigEndian.value_or(false);
  static constexpr FileType kBySize[] = {FileType::UInt8, FileType::UInt16, FileType::Float32,
                                         FileType::Float64};
  if (h.dims) {
    d.dims = *h.dims;
    if (h.type) {
      d.type = *h.type;
    } else {
      for (const FileType t : kBySize) {
        RawDescriptor probe = d;
        probe.type = t;
        if (checkRawSize(probe, fileBytes).neededBytes == fileBytes) {
          d.type = t;
          break;
        }
      }
    }
  } else if (h.type) {
    d.type = *h.type;
    d.dims = guessCubeDims(d.type, fileBytes).value_or(d.dims);
  } else {
    for (const FileType t : kBySize) {
      if (const auto cube = guessCubeDims(t, fileBytes)) {
        d.type = t;
        d.dims = *cube;
        break;
      }
    }
  }
  if (fileTypeSize(d.type) == 1) d.bigEndian = false;
  d.headerBytes = guessRawHeaderBytes(d.dims, d.type, fileBytes).value_or(0);
  return d;
}

std::string rawDescriptorText(const RawDescriptor& d) {
  std::string out =
      format(d.dims[0], 'x', d.dims[1], 'x', d.dims[2], ':', rawTypeName(d.type, d.bigEndian));
  if (d.spacing != glm::dvec3(1.0)) {
    for (int a = 0; a < 3; ++a) {
      // The shortest text that reads back as the same double.
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, d.spacing[a]);
      out += a == 0 ? ':' : ',';
      out.append(buf, r.ptr);
    }
  }
  return out;
}

namespace {

/// Whether the start of a file reads as text (printable ASCII, tabs, line ends, or bytes of
/// UTF-8 sequences, no NUL): a note, a CSV or a log, not voxels, which have bytes of every value
/// (a background of zeros above all).
bool looksLikeText(const std::vector<std::uint8_t>& head) {
  if (head.empty()) return false;
  return std::all_of(head.begin(), head.end(), [](std::uint8_t b) {
    return b == '\t' || b == '\n' || b == '\r' || (b >= 0x20 && b != 0x7f);
  });
}

}  // namespace

bool needsRawLayout(const std::string& path) {
  if (path == kBuiltinSamplePath) return false;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return false;  // a folder of slices, or refused
  if (fileSize(path) < kMinRawVolumeBytes) return false;      // the load names what it is not
  try {
    detectVolumeFormat(path, false);
    return false;
  } catch (const Error&) {
    // Neither a known extension nor known magic bytes: voxels, unless it is text.
    return !looksLikeText(readHead(path, 4096));
  }
}

}  // namespace voxplore
