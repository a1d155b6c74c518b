#include "io/time_series.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <tuple>

#include "core/error.h"
#include "io/file_util.h"
#include "io/tiff_stack_reader.h"

namespace voxplore {

namespace fs = std::filesystem;

namespace {

/// A file name split around the number that ends it before the extension.
struct NumberedName {
  std::string prefix, digits, suffix;  ///< suffix: the extension as written (".nii.gz")
  std::uint64_t number = 0;
};

/// The extensions of volume files that group into series: every supported one but the image
/// slices of a stack (.tif, .tiff, .png), raw files (which need their layout) and DICOM files
/// (slices that the DICOM reader groups by their series, in time by their temporal positions).
bool groupableExtension(const std::string& lower, std::string* ext) {
  std::string best;
  for (const std::string& e : supportedVolumeExtensions()) {
    if (e == ".tif" || e == ".tiff" || e == ".raw" || e == ".png" || e == ".dcm") continue;
    if (lower.size() > e.size() && lower.ends_with(e) && e.size() > best.size()) best = e;
  }
  if (best.empty()) return false;
  // ".gz" of ".nii.gz" is part of the extension; ".hdr.gz" and the like are not volumes.
  *ext = best;
  return true;
}

std::optional<NumberedName> splitNumbered(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  std::string ext;
  if (!groupableExtension(lower, &ext)) return std::nullopt;
  const std::size_t stemEnd = name.size() - ext.size();
  std::size_t digitsBegin = stemEnd;
  while (digitsBegin > 0 && std::isdigit(static_cast<unsigned char>(name[digitsBegin - 1])))
    --digitsBegin;
  if (digitsBegin == stemEnd || stemEnd - digitsBegin > 18) return std::nullopt;
  NumberedName n;
  n.prefix = name.substr(0, digitsBegin);
  n.digits = name.substr(digitsBegin, stemEnd - digitsBegin);
  n.suffix = name.substr(stemEnd);
  n.number = std::stoull(n.digits);
  return n;
}

using GroupKey = std::pair<std::string, std::string>;  ///< prefix, suffix
using Group = std::vector<NumberedName>;

/// The numbered volume files of a folder, by name before and after the number.
std::map<GroupKey, Group> numberedFiles(const fs::path& folder) {
  std::map<GroupKey, Group> groups;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code fec;
    if (!it->is_regular_file(fec)) continue;
    if (auto n = splitNumbered(it->path().filename().string()))
      groups[{n->prefix, n->suffix}].push_back(*n);
  }
  return groups;
}

NumberedSeries makeSeries(const fs::path& folder, Group group) {
  std::sort(group.begin(), group.end(), [](const NumberedName& a, const NumberedName& b) {
    return std::tie(a.number, a.digits) < std::tie(b.number, b.digits);
  });
  NumberedSeries s;
  const std::string prefix = group.front().prefix, suffix = group.front().suffix;
  bool sameWidth = true;
  for (std::size_t i = 0; i < group.size(); ++i) {
    const NumberedName& n = group[i];
    if (i > 0 && n.number == group[i - 1].number)
      fail(prefix + group[i - 1].digits + suffix, " and ", prefix + n.digits + suffix,
           " both have the number ", n.number, "; a series needs one file per number");
    sameWidth = sameWidth && n.digits.size() == group.front().digits.size();
    s.files.push_back((folder / (prefix + n.digits + suffix)).string());
    s.numbers.push_back(n.number);
  }
  s.pattern = prefix + (sameWidth ? std::string(group.front().digits.size(), '#') : "*") + suffix;
  if (s.numbers.size() > 2) {
    const std::uint64_t stride = s.numbers[1] - s.numbers[0];
    for (std::size_t i = 2; i < s.numbers.size(); ++i)
      if (s.numbers[i] - s.numbers[i - 1] != stride) {
        s.gapNote = format("the numbers of ", s.pattern, " jump from ", s.numbers[i - 1], " to ",
                           s.numbers[i], " (step ", i, "), where the others go up by ", stride,
                           ": is a file missing?");
        break;
      }
  }
  return s;
}

}  // namespace

std::optional<NumberedSeries> findNumberedSeries(const std::string& path) {
  if (path.empty() || path == kBuiltinSamplePath) return std::nullopt;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (isImageStackFolder(path)) return std::nullopt;  // 2D slices: one volume
    auto groups = numberedFiles(path);
    if (groups.empty()) return std::nullopt;
    if (groups.size() > 1) {
      std::string names;
      for (const auto& [key, group] : groups)
        names += (names.empty() ? "" : ", ") + key.first + "*" + key.second;
      fail(baseName(path), ": folder holds several numbered series (", names,
           "); open a file of the one you want");
    }
    return makeSeries(path, std::move(groups.begin()->second));
  }
  const fs::path p(path);
  const auto own = splitNumbered(p.filename().string());
  if (!own) return std::nullopt;
  const fs::path folder = p.parent_path();
  auto groups = numberedFiles(folder.empty() ? fs::path(".") : folder);
  auto it = groups.find({own->prefix, own->suffix});
  if (it == groups.end() || it->second.size() < 2) return std::nullopt;
  return makeSeries(folder, std::move(it->second));
}

std::size_t stepOfFile(const NumberedSeries& s, const std::string& path) {
  const std::string name = fs::path(path).filename().string();
  for (std::size_t i = 0; i < s.files.size(); ++i)
    if (fs::path(s.files[i]).filename().string() == name) return i;
  return 0;
}

TimeSeriesInfo describeTimeSeries(const std::string& path, const LoadOptions& options) {
  TimeSeriesInfo info;
  if (!options.raw)
    if (const auto s = findNumberedSeries(path)) {
      info.steps = s->files.size();
      info.kind = "numbered files";
      info.pattern = s->pattern;
      info.firstFile = baseName(s->files.front());
      info.lastFile = baseName(s->files.back());
      std::error_code ec;
      info.initialStep = fs::is_directory(path, ec) ? 0 : stepOfFile(*s, path);
      if (!s->gapNote.empty()) info.notes.push_back(s->gapNote);
      return info;
    }
  LoadOptions probe = options;
  probe.time.reset();
  info.steps = probeVolume(path, probe).timeSteps;
  if (info.steps > 1)
    info.kind = !options.raw && detectVolumeFormat(path, false) == VolumeFormat::Dicom
                    ? "DICOM temporal positions"
                    : "4D file";
  return info;
}

void checkSameLayout(const VolumeHeader& first, const std::string& firstFile,
                     const VolumeHeader& step, const std::string& file) {
  const auto dims = [](const Dims& d) { return format(d[0], " x ", d[1], " x ", d[2]); };
  const auto spacing = [](glm::dvec3 s) { return format(s.x, ", ", s.y, ", ", s.z); };
  const std::string tail = format(" (", baseName(firstFile),
                                  "); every step of a series needs the same dims, type and "
                                  "spacing");
  if (step.dims != first.dims)
    fail(baseName(file), ": dims ", dims(step.dims), " differ from step 0's ", dims(first.dims),
         tail);
  if (step.fileType != first.fileType || step.storedAs != first.storedAs)
    fail(baseName(file), ": type ", step.fileType, " differs from step 0's ", first.fileType, tail);
  if (step.spacing != first.spacing)
    fail(baseName(file), ": spacing ", spacing(step.spacing), " differs from step 0's ",
         spacing(first.spacing), tail);
}

void checkTimeSeriesSteps(const std::string& path, const LoadOptions& options) {
  if (options.raw) return;
  const auto s = findNumberedSeries(path);
  if (!s) return;
  LoadOptions one = options;
  one.time.reset();
  const VolumeHeader first = probeVolumeFile(s->files.front(), one);
  for (std::size_t t = 1; t < s->files.size(); ++t)
    checkSameLayout(first, s->files.front(), probeVolumeFile(s->files[t], one), s->files[t]);
}

}  // namespace voxplore
