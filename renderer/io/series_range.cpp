#include "io/series_range.h"

#include <algorithm>
#include <limits>

#include "core/error.h"
#include "core/file_info.h"

namespace voxplore {

int histogramBins(VoxelType type, double lo, double hi) {
  const double levels = hi - lo + 1;
  if (type != VoxelType::Float32 && levels < 256) return std::max(1, int(levels));
  return 256;
}

SeriesRange seriesRange(const std::string& path, const LoadOptions& options, std::size_t steps,
                        const Progress& progress) {
  if (steps == 0) fail(baseName(path), ": a series needs at least one step");
  SeriesRange out;
  out.steps = steps;
  // Two passes of `steps` reads each; a read's progress is its share of them.
  const double reads = 2.0 * double(steps);
  std::size_t done = 0;
  const auto readStep = [&](std::size_t t) {
    LoadOptions o = options;
    o.time = t;
    o.progress = [&](double f) {
      return !progress || progress((double(done) + std::clamp(f, 0.0, 1.0)) / reads);
    };
    Volume v = loadVolume(path, o);
    ++done;
    if (progress && !progress(double(done) / reads)) fail("loading cancelled");
    return v;
  };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  VoxelType type = VoxelType::Float32;
  for (std::size_t t = 0; t < steps; ++t) {
    const Volume v = readStep(t);
    lo = std::min(lo, v.minValue());
    hi = std::max(hi, v.maxValue());
    type = v.type();
  }
  out.lo = lo;
  out.hi = hi;
  const int bins = histogramBins(type, lo, hi);
  out.histogram.lo = lo;
  out.histogram.hi = hi;
  out.histogram.counts.assign(std::size_t(bins), 0);
  for (std::size_t t = 0; t < steps; ++t) {
    const Histogram h = readStep(t).histogram(bins, lo, hi);
    for (std::size_t b = 0; b < h.counts.size(); ++b) out.histogram.counts[b] += h.counts[b];
  }
  return out;
}

}  // namespace voxplore
