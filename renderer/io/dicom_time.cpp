// A DICOM series over time: its files split into temporal positions, by the identifier the
// files carry or by the repeats of each slice position (4D CT and MR).
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "core/error.h"
#include "io/dicom_internal.h"

namespace voxplore::dicom {

namespace {

/// Steps by TemporalPositionIdentifier, in the identifiers' order.
std::vector<SeriesFiles> byIdentifier(const SeriesFiles& series, const std::string& what) {
  std::map<int, SeriesFiles> steps;
  for (const FileHeader& f : series.files) {
    if (!f.temporalPosition)
      fail(what, ": some files carry TemporalPositionIdentifier (0020,0100) and others (", f.what,
           ") do not, so the time steps cannot be told apart");
    SeriesFiles& s = steps[*f.temporalPosition];
    s.uid = series.uid;
    s.files.push_back(f);
  }
  std::vector<SeriesFiles> out;
  for (auto& [id, s] : steps) out.push_back(std::move(s));
  return out;
}

/// Steps by repeated positions: every position held by the same number of files, N > 1.
std::vector<SeriesFiles> byRepeatedPositions(const SeriesFiles& series) {
  // Positions rounded to a micrometre: the same slice written again at another time.
  using Key = std::tuple<long long, long long, long long>;
  std::map<Key, std::vector<const FileHeader*>> at;
  for (const FileHeader& f : series.files) {
    if (f.frames != 1 || f.planes.empty() || !f.planes.front().position) return {series};
    const glm::dvec3 p = *f.planes.front().position;
    at[{std::llround(p.x * 1000), std::llround(p.y * 1000), std::llround(p.z * 1000)}].push_back(
        &f);
  }
  const std::size_t n = at.begin()->second.size();
  if (n < 2) return {series};
  for (const auto& [key, files] : at)
    if (files.size() != n) return {series};  // the geometry names the duplicate slices
  std::vector<SeriesFiles> out(n);
  for (auto& [key, files] : at) {
    std::stable_sort(files.begin(), files.end(), [](const FileHeader* a, const FileHeader* b) {
      return std::tie(a->instanceNumber, a->path) < std::tie(b->instanceNumber, b->path);
    });
    for (std::size_t t = 0; t < n; ++t) {
      out[t].uid = series.uid;
      out[t].files.push_back(*files[t]);
    }
  }
  return out;
}

}  // namespace

std::vector<SeriesFiles> temporalSteps(const SeriesFiles& series, const std::string& what) {
  const bool identified = std::any_of(series.files.begin(), series.files.end(),
                                      [](const FileHeader& f) { return f.temporalPosition; });
  if (identified) return byIdentifier(series, what);
  return byRepeatedPositions(series);
}

}  // namespace voxplore::dicom
