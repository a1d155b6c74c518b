// A series' slices put in order along the slice normal (never by file name or InstanceNumber),
// and the checks that they make one regular grid: one size, one orientation, positions along the
// normal (no gantry tilt), no missing slice, even spacing.
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "io/dicom_internal.h"

namespace voxplore::dicom {

namespace {

/// Direction cosines that differ by more than this are different orientations.
constexpr double kOrientationTolerance = 1e-4;
/// Slice gaps within this fraction of the mean make an even spacing; up to kIrregularTolerance a
/// note; beyond it the series is refused.
constexpr double kSpacingTolerance = 1e-3;
constexpr double kIrregularTolerance = 0.05;

glm::dvec3 rowOf(const std::array<double, 6>& o) {
  return {o[0], o[1], o[2]};
}
glm::dvec3 columnOf(const std::array<double, 6>& o) {
  return {o[3], o[4], o[5]};
}

bool sameOrientation(const std::array<double, 6>& a, const std::array<double, 6>& b) {
  for (std::size_t i = 0; i < 6; ++i)
    if (std::abs(a[i] - b[i]) > kOrientationTolerance) return false;
  return true;
}

void checkOrientation(const std::array<double, 6>& o, const std::string& what) {
  const glm::dvec3 r = rowOf(o), c = columnOf(o);
  if (std::abs(glm::length(r) - 1.0) > 1e-3 || std::abs(glm::length(c) - 1.0) > 1e-3 ||
      std::abs(glm::dot(r, c)) > 1e-3)
    fail(what, ": ImageOrientationPatient (0020,0037) is not two orthogonal unit vectors");
}

void checkPixelSpacing(const std::array<double, 2>& s, const std::string& what,
                       const char* field = "PixelSpacing (0028,0030)") {
  for (double v : s)
    if (!(v > 0.0 && v < 1e6))
      fail(what, ": ", field, " = ", s[0], "\\", s[1],
           ", both must be positive (and below 1e6 mm)");
}

/// A frame's in-plane spacing (row spacing, column spacing): PixelSpacing, else the detector's
/// ImagerPixelSpacing, else 1 mm as other viewers take it; what was taken instead is noted once.
std::array<double, 2> inPlaneSpacing(const FramePlane& p, const FileHeader& f,
                                     std::vector<std::string>& notes) {
  if (p.pixelSpacing) {
    checkPixelSpacing(*p.pixelSpacing, f.what);
    return *p.pixelSpacing;
  }
  std::string note;
  std::array<double, 2> s{1.0, 1.0};
  if (p.imagerPixelSpacing) {
    checkPixelSpacing(*p.imagerPixelSpacing, f.what, "ImagerPixelSpacing (0018,1164)");
    s = *p.imagerPixelSpacing;
    note = format("PixelSpacing (0028,0030) is missing (", f.what,
                  "); ImagerPixelSpacing (0018,1164), the spacing at the detector, is taken");
  } else {
    note = format("PixelSpacing (0028,0030) is missing (", f.what,
                  "); 1 mm is taken: lengths are in pixels, not millimetres");
  }
  if (std::none_of(notes.begin(), notes.end(), [&](const std::string& n) {
        return n.starts_with("PixelSpacing (0028,0030) is missing");
      }))
    notes.push_back(note);
  return s;
}

struct Placed {
  Slice slice;
  const FramePlane* plane = nullptr;
  std::array<double, 2> pixelSpacing{1.0, 1.0};  ///< as inPlaneSpacing resolved it
  double along = 0.0;                            ///< position along the normal
};

/// Every frame of every file, with the checks that need no order: same size, pixel layout and
/// orientation, a PixelSpacing.
std::vector<Placed> collectFrames(const SeriesFiles& series, const std::string& what,
                                  std::vector<std::string>& notes) {
  const FileHeader& first = series.files.front();
  std::vector<Placed> frames;
  for (const FileHeader& f : series.files) {
    if (f.rows != first.rows || f.columns != first.columns)
      fail(what, ": mixed image sizes in the series (", first.what, " is ", first.columns, " x ",
           first.rows, ", ", f.what, " is ", f.columns, " x ", f.rows, ")");
    if (f.bitsAllocated != first.bitsAllocated || f.bitsStored != first.bitsStored ||
        f.pixelRepresentation != first.pixelRepresentation)
      fail(what, ": mixed pixel types in the series (", first.what, " and ", f.what,
           " differ in BitsAllocated, BitsStored or PixelRepresentation)");
    for (std::int64_t k = 0; k < f.frames; ++k) {
      const FramePlane& p = f.planes[static_cast<std::size_t>(k)];
      const std::array<double, 2> spacing = inPlaneSpacing(p, f, notes);
      if (p.orientation) checkOrientation(*p.orientation, f.what);
      if (!(std::abs(p.slope) > 0.0 && std::abs(p.slope) < 1e30))
        fail(f.what, ": RescaleSlope (0028,1053) = ", p.slope, ", must be non-zero");
      if (!(std::abs(p.intercept) < 1e30))
        fail(f.what, ": RescaleIntercept (0028,1052) = ", p.intercept, ", is out of range");
      frames.push_back({Slice{&f, k, p.slope, p.intercept}, &p, spacing, 0.0});
    }
  }
  const FramePlane& p0 = *frames.front().plane;
  for (const Placed& q : frames) {
    if (q.plane->orientation.has_value() != p0.orientation.has_value() ||
        (p0.orientation && !sameOrientation(*q.plane->orientation, *p0.orientation)))
      fail(what, ": mixed orientations in the series (", frames.front().slice.file->what, " and ",
           q.slice.file->what, " differ in ImageOrientationPatient)");
    const std::array<double, 2>& s0 = frames.front().pixelSpacing;
    if (std::abs(q.pixelSpacing[0] - s0[0]) > 1e-4 * s0[0] ||
        std::abs(q.pixelSpacing[1] - s0[1]) > 1e-4 * s0[1])
      fail(what, ": mixed PixelSpacing in the series (", frames.front().slice.file->what, " and ",
           q.slice.file->what, ")");
  }
  return frames;
}

std::string frameName(const Placed& p) {
  return p.slice.file->frames > 1 ? format(p.slice.file->what, " frame ", p.slice.frame + 1)
                                  : p.slice.file->what;
}

/// Sorts the frames along the normal and returns the spacing between them, refusing duplicates,
/// gantry tilt, missing slices and uneven gaps.
double orderAlongNormal(std::vector<Placed>& frames, glm::dvec3 normal, const std::string& what,
                        std::vector<std::string>& notes) {
  for (Placed& p : frames) {
    if (!p.plane->position) fail(frameName(p), ": ImagePositionPatient (0020,0032) is missing");
    p.along = glm::dot(*p.plane->position, normal);
  }
  std::stable_sort(frames.begin(), frames.end(),
                   [](const Placed& a, const Placed& b) { return a.along < b.along; });
  const std::size_t n = frames.size();
  const double span = frames.back().along - frames.front().along;
  const glm::dvec3 p0 = *frames.front().plane->position;
  for (std::size_t i = 1; i < n; ++i) {
    if (frames[i].along - frames[i - 1].along <= 1e-6 * std::max(1.0, std::abs(span)))
      fail(what, ": two slices at the same position (", frameName(frames[i - 1]), " and ",
           frameName(frames[i]), ")");
    const glm::dvec3 offset = *frames[i].plane->position - p0;
    const glm::dvec3 across = offset - glm::dot(offset, normal) * normal;
    if (glm::length(across) > 1e-3 * std::max(1.0, glm::length(offset)) + 1e-4)
      fail(what,
           ": the slice positions do not lie along the slice normal (gantry tilt or a sheared "
           "series), which Voxplore does not resample");
  }
  std::vector<double> gaps;
  for (std::size_t i = 1; i < n; ++i) gaps.push_back(frames[i].along - frames[i - 1].along);
  std::vector<double> sorted = gaps;
  std::sort(sorted.begin(), sorted.end());
  const double smallest = sorted.front(), largest = sorted.back();
  const double median = sorted[sorted.size() / 2];
  const double mean = span / double(n - 1);
  if (largest - smallest <= kSpacingTolerance * mean) return mean;
  // A gap close to twice (or more) the usual one is a missing slice.
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    const double k = gaps[i] / median;
    if (k > 1.5 && std::abs(k - std::round(k)) < 0.1)
      fail(what, ": ", static_cast<long long>(std::round(k)) - 1, " slice(s) missing between ",
           frameName(frames[i]), " and ", frameName(frames[i + 1]), " (a gap of ", gaps[i],
           " mm where the others are ", median, " mm)");
  }
  if (largest - smallest <= kIrregularTolerance * mean) {
    notes.push_back(format("the slice spacing varies from ", smallest, " to ", largest,
                           " mm; the volume uses the mean, ", mean, " mm"));
    return mean;
  }
  fail(what, ": irregular slice spacing (gaps from ", smallest, " to ", largest,
       " mm along the normal), which a regular grid cannot hold");
}

}  // namespace

std::string orientationName(const std::array<double, 9>& d) {
  // The normal is the third column; the axis it is closest to names the plane.
  const glm::dvec3 n(d[2], d[5], d[8]);
  const glm::dvec3 a = glm::abs(n);
  const double m = std::max({a.x, a.y, a.z});
  const char* plane = m == a.z ? "axial" : m == a.y ? "coronal" : "sagittal";
  bool aligned = true;
  for (double v : d)
    if (std::abs(v) > 1e-6 && std::abs(std::abs(v) - 1.0) > 1e-6) aligned = false;
  return aligned ? plane : format("oblique (closest to ", plane, ")");
}

Geometry seriesGeometry(const SeriesFiles& series, const std::string& what) {
  Geometry g;
  if (series.files.empty()) fail(what, ": the series holds no image");
  g.notes = series.notes;
  std::vector<Placed> frames = collectFrames(series, what, g.notes);
  const FramePlane& p0 = *frames.front().plane;
  const std::array<double, 6> o = p0.orientation.value_or(std::array<double, 6>{1, 0, 0, 0, 1, 0});
  const glm::dvec3 r = glm::normalize(rowOf(o)), c = glm::normalize(columnOf(o));
  const glm::dvec3 normal = glm::normalize(glm::cross(r, c));
  double dz = 1.0;
  if (frames.size() > 1) {
    if (!p0.orientation)
      fail(frames.front().slice.file->what,
           ": ImageOrientationPatient (0020,0037) is missing, so the slices cannot be ordered");
    dz = orderAlongNormal(frames, normal, what, g.notes);
  } else {
    const FileHeader& f = *frames.front().slice.file;
    g.notes.push_back(format("a single slice (", f.what, "); its thickness is taken as 1 mm"));
  }
  for (const Placed& p : frames) g.slices.push_back(p.slice);
  const FileHeader& f0 = *g.slices.front().file;
  g.dims = {f0.columns, f0.rows, static_cast<std::int64_t>(g.slices.size())};
  // PixelSpacing is the row spacing (between rows, along the column direction), then the column
  // spacing (along the row direction, x).
  g.spacing = {frames.front().pixelSpacing[1], frames.front().pixelSpacing[0], dz};
  g.origin = frames.front().plane->position.value_or(glm::dvec3(0.0));
  g.direction = {r.x, c.x, normal.x, r.y, c.y, normal.y, r.z, c.z, normal.z};
  return g;
}

}  // namespace voxplore::dicom
