// The DICOM reader's entry points: listing a path's series, choosing one (--series UID or index),
// and its volume or header in Voxplore's frame (axis-aligned orientations flipped so spacing
// stays positive).
#include "io/dicom.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/file_info.h"
#include "core/parse.h"
#include "io/dicom_internal.h"
#include "io/file_util.h"
#include "io/volume_ops.h"

namespace voxplore {

namespace fs = std::filesystem;

namespace {

/// The series' name in messages: its number and description, never the patient's.
std::string seriesWhat(const std::string& path, const dicom::SeriesFiles& s, std::size_t count) {
  if (count <= 1) return baseName(path);
  const dicom::FileHeader& f = s.files.front();
  return format(baseName(path), " series ", f.seriesNumber,
                f.seriesDescription.empty() ? "" : " (" + f.seriesDescription.substr(0, 64) + ")");
}

const dicom::SeriesFiles& chooseSeries(const std::vector<dicom::SeriesFiles>& all,
                                       const std::string& path, const std::string& series) {
  if (series.empty()) {
    if (all.size() == 1) return all.front();
    fail(baseName(path), " holds ", all.size(),
         " DICOM series; choose one with --series UID or its index (voxplore info lists them)");
  }
  for (const auto& s : all)
    if (s.uid == series) return s;
  const bool digits = std::all_of(series.begin(), series.end(),
                                  [](unsigned char c) { return std::isdigit(c) != 0; });
  if (digits && series.size() < 6) {
    const std::size_t i = std::stoul(series);
    if (i >= 1 && i <= all.size()) return all[i - 1];
    fail(baseName(path), ": --series ", series, " is not an index in [1, ", all.size(), "]");
  }
  fail(baseName(path), ": no series with SeriesInstanceUID '", series.substr(0, 80), "' (it holds ",
       all.size(), " series; voxplore info lists them)");
}

/// The series' placement in the model's terms (model section 1): its direction matrix (row-major,
/// columns: row direction, column direction, slice normal; LPS) turned into flips and a rotation.
Orientation orientationOfSeries(const dicom::Geometry& g, const std::string& what) {
  glm::dmat3 axes;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) axes[c][r] = g.direction[static_cast<std::size_t>(r * 3 + c)];
  return orientationOf(axes, g.origin, g.dims, g.spacing, what);
}

/// A series' time steps with the grid of the one asked for; refuses steps whose grids differ.
struct TimeSteps {
  std::vector<dicom::SeriesFiles> steps;  ///< one, for a series without temporal positions
  dicom::Geometry geometry;               ///< of the step asked for
};

TimeSteps timeSteps(const dicom::SeriesFiles& series, const std::string& what, std::size_t time) {
  TimeSteps t;
  t.steps = dicom::temporalSteps(series, what);
  if (time >= t.steps.size()) fail(what, ": ", timeStepRange(t.steps.size(), time, "the series"));
  const dicom::Geometry first = dicom::seriesGeometry(t.steps.front(), what);
  for (std::size_t k = 1; k < t.steps.size(); ++k) {
    const dicom::Geometry g = dicom::seriesGeometry(t.steps[k], format(what, " time step ", k));
    const auto near = [](glm::dvec3 a, glm::dvec3 b) {
      return glm::length(a - b) <= 1e-4 * std::max(1.0, glm::length(a));
    };
    bool same =
        g.dims == first.dims && near(g.spacing, first.spacing) && near(g.origin, first.origin);
    for (std::size_t i = 0; i < 9; ++i)
      same = same && std::abs(g.direction[i] - first.direction[i]) <= 1e-4;
    if (!same)
      fail(what, ": time step ", k, " (", t.steps[k].files.front().what, ", ", g.dims[0], " x ",
           g.dims[1], " x ", g.dims[2], ") differs in geometry from step 0 (",
           t.steps.front().files.front().what, ", ", first.dims[0], " x ", first.dims[1], " x ",
           first.dims[2], "); every temporal position needs the same slices");
    if (k == time) t.geometry = g;
  }
  if (time == 0) t.geometry = first;
  return t;
}

struct Chosen {
  std::vector<dicom::SeriesFiles> all;
  const dicom::SeriesFiles* series = nullptr;
  std::string what;
  TimeSteps time;
};

Chosen choose(const std::string& path, const std::string& series, std::size_t time) {
  Chosen c;
  c.all = dicom::scanSeries(path);
  c.series = &chooseSeries(c.all, path, series);
  c.what = seriesWhat(path, *c.series, c.all.size());
  c.time = timeSteps(*c.series, c.what, time);
  return c;
}

bool anyCompressed(const dicom::SeriesFiles& s) {
  return std::any_of(s.files.begin(), s.files.end(), [](const dicom::FileHeader& f) {
    return dicom::isCompressedSyntax(f.transferSyntax);
  });
}

}  // namespace

bool isDicomFile(const std::string& path) {
  return asciiLower(fs::path(path).filename().string()) == "dicomdir" || dicom::hasDicomMagic(path);
}

bool isDicomFolder(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(fs::path(path) / "DICOMDIR", ec)) return true;
  // Series often sit a few folders down (patient/study/series); a bounded look.
  std::size_t looked = 0;
  fs::recursive_directory_iterator it(path, fs::directory_options::skip_permission_denied, ec);
  for (const fs::recursive_directory_iterator end; !ec && it != end; it.increment(ec)) {
    if (++looked > 2000) break;
    if (it->is_directory(ec)) {
      if (it.depth() >= 3) it.disable_recursion_pending();
      continue;
    }
    const std::string ext = asciiLower(it->path().extension().string());
    if (it->is_regular_file(ec) &&
        (ext == ".dcm" || ext == ".dicom" || dicom::hasDicomMagic(it->path().string())))
      return true;
  }
  return false;
}

std::vector<DicomSeries> listDicomSeries(const std::string& path) {
  const std::vector<dicom::SeriesFiles> all = dicom::scanSeries(path);
  std::vector<DicomSeries> out;
  for (const auto& s : all) {
    const dicom::FileHeader& f = s.files.front();
    DicomSeries d;
    d.index = static_cast<int>(out.size()) + 1;
    d.uid = s.uid;
    d.patientName = f.patientName;
    d.patientId = f.patientId;
    d.study = f.studyDescription;
    d.description = f.seriesDescription;
    d.modality = f.modality;
    d.number = f.seriesNumber;
    d.files = static_cast<std::int64_t>(s.files.size());
    for (const auto& file : s.files) d.slices += file.frames;
    d.dims = {f.columns, f.rows, d.slices};
    d.transferSyntax = dicom::syntaxName(f.transferSyntax);
    try {
      const TimeSteps t = timeSteps(s, seriesWhat(path, s, all.size()), 0);
      const dicom::Geometry& g = t.geometry;
      d.timeSteps = t.steps.size();
      d.dims = g.dims;
      d.spacing = g.spacing;
      d.origin = g.origin;
      d.direction = g.direction;
      d.orientation = dicom::orientationName(g.direction);
      const dicom::ValueMapping m = dicom::valueMapping(g);
      d.fileType = m.fileType;
      d.storedAs = m.storedAs;
    } catch (const Error& e) {
      d.problem = e.what();
    }
    out.push_back(std::move(d));
  }
  return out;
}

Volume readDicom(const std::string& path, const std::string& series, const Progress& progress,
                 std::size_t time) {
  const Chosen c = choose(path, series, time);
  const dicom::Geometry& g = c.time.geometry;
  Volume volume = dicom::decodeSeries(g, c.what, progress);
  for (const auto& n : g.notes) volume.notes().push_back(n);
  if (c.time.steps.size() > 1)
    volume.notes().push_back(format("time step ", time, " of ", c.time.steps.size(), " read"));
  // Axes reversed so that spacing stays positive and the rest is a rotation (model section 1).
  applyOrientation(volume, orientationOfSeries(g, c.what));
  volume.setPatientAxes(PatientAxes::LPS);
  volume.source = path;
  volume.finalize();
  return volume;
}

std::string dicomSeriesUid(const std::string& path, const std::string& series) {
  const std::vector<dicom::SeriesFiles> all = dicom::scanSeries(path);
  return chooseSeries(all, path, series).uid;
}

VolumeHeader probeDicom(const std::string& path, const std::string& series) {
  const Chosen c = choose(path, series, 0);
  const dicom::Geometry& g = c.time.geometry;
  const dicom::ValueMapping m = dicom::valueMapping(g);
  VolumeHeader h;
  h.format = "DICOM";
  h.dims = g.dims;
  h.fileType = m.fileType;
  h.storedAs = m.storedAs;
  h.spacing = g.spacing;
  h.compressed = anyCompressed(*c.series);
  h.dataFiles = format(c.series->files.size(), c.series->files.size() == 1 ? " file" : " files");
  const Orientation o = orientationOfSeries(g, c.what);
  h.origin = o.origin;
  if (o.rotated()) h.direction = o.direction;
  h.patientAxes = PatientAxes::LPS;
  h.timeSteps = c.time.steps.size();
  return h;
}

}  // namespace voxplore
