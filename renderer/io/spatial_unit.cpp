#include "io/spatial_unit.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "core/parse.h"
#include "io/file_util.h"
#include "io/tiff_stack_reader.h"
#include "io/volume_io.h"

namespace voxplore {

namespace {

/// NIfTI-1 xyzt_units (byte 123, its low three bits the spatial unit: 1 metre, 2 millimetre,
/// 3 micron); 0 "unknown" is millimetres by the format's convention (and ANALYZE's).
std::string niftiUnit(const std::string& path) {
  const auto head = readHead(path, 348);
  if (head.size() < 348) return {};
  switch (head[123] & 7) {
    case 1:
      return "m";
    case 3:
      return "\u00b5m";
    default:
      return "mm";
  }
}

/// The unit named by a NRRD `space units` value: the first quoted word ("mm" "mm" "mm").
std::string firstQuoted(const std::string& value) {
  const auto a = value.find('"');
  const auto b = a == std::string::npos ? a : value.find('"', a + 1);
  if (b == std::string::npos) return trimSpace(value);
  return value.substr(a + 1, b - a - 1);
}

std::string nrrdUnit(const std::string& path) {
  const auto head = readHead(path, 65536);
  std::istringstream lines(std::string(head.begin(), head.end()));
  std::string line, space;
  std::getline(lines, line);  // magic
  while (std::getline(lines, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) break;  // the end of the header
    const auto colon = line.find(": ");
    if (colon == std::string::npos || line[0] == '#') continue;
    const std::string key = asciiLower(trimSpace(line.substr(0, colon)));
    const std::string value = trimSpace(line.substr(colon + 2));
    if (key == "space units") {
      const std::string u = firstQuoted(value);
      if (u == "um" || u == "micron" || u == "microns") return "\u00b5m";
      return u;
    }
    if (key == "space") space = asciiLower(value);
  }
  // Anatomical spaces are in millimetres (the convention of the tools that write them).
  static const char* kAnatomical[] = {"right-anterior-superior",
                                      "ras",
                                      "left-anterior-superior",
                                      "las",
                                      "left-posterior-superior",
                                      "lps",
                                      "scanner-xyz",
                                      "3d-right-handed",
                                      "3d-left-handed"};
  if (std::find(std::begin(kAnatomical), std::end(kAnatomical), space) != std::end(kAnatomical))
    return "mm";
  return {};
}

/// MetaImage has no unit field; an image with an AnatomicalOrientation (which ITK always
/// writes) is in patient coordinates, millimetres by ITK's and 3D Slicer's convention.
std::string metaImageUnit(const std::string& path) {
  const auto head = readHead(path, 1 << 16);
  std::istringstream lines(std::string(head.begin(), head.end()));
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = trimSpace(line.substr(0, eq));
    if (key == "AnatomicalOrientation") return "mm";
    if (key == "ElementDataFile") break;
  }
  return {};
}

}  // namespace

std::string spatialUnit(const std::string& path) {
  if (path == kBuiltinSamplePath) return {};
  try {
    switch (detectVolumeFormat(path, false)) {
      case VolumeFormat::Nifti:
        return niftiUnit(path);
      case VolumeFormat::Nrrd:
        return nrrdUnit(path);
      case VolumeFormat::MetaImage:
        return metaImageUnit(path);
      case VolumeFormat::TiffStack:
        return probeTiffStack(path).unit;  // an OME-TIFF's physical sizes: micrometres
      case VolumeFormat::Dicom:
        return "mm";  // the standard's unit of every position and spacing
      default:
        return {};
    }
  } catch (const Error&) {
    return {};  // a raw file, or one that cannot be read: no unit to name
  }
}

}  // namespace voxplore
