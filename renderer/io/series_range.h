// The value range and histogram of a whole time series (io/time_series.h), for a transfer
// function that keeps its meaning from step to step: every step read in turn, one in memory at a
// time, its range and then its histogram over the range of all steps merged.
#pragma once

#include <cstddef>
#include <string>

#include "core/volume.h"
#include "io/volume_io.h"

namespace voxplore {

/// The histogram bins for values [lo, hi] of `type`: one bin a level for integer data of fewer
/// than 256 levels (no empty bins between the levels), else 256.
int histogramBins(VoxelType type, double lo, double hi);

/// A series' values over all its steps.
struct SeriesRange {
  double lo = 0.0, hi = 1.0;  ///< the smallest and largest value of any step
  Histogram histogram;        ///< every step's voxels, binned over [lo, hi] (histogramBins)
  std::size_t steps = 0;
};

/// Reads the `steps` steps of the series `path` (options.time replaced by each step) twice:
/// first for their ranges, then for their histograms over the merged range, whose counts add
/// up to the histogram of all steps' voxels together. progress(fraction) after each read and
/// while reading; returning false cancels with Error("loading cancelled").
SeriesRange seriesRange(const std::string& path, const LoadOptions& options, std::size_t steps,
                        const Progress& progress = {});

}  // namespace voxplore
