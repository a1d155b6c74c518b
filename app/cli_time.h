// Time series on the command line: `--time T` (info, render, bench) and how `info` describes a
// series (io/time_series.h).
#pragma once

#include <cstddef>
#include <iosfwd>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "cli_args.h"
#include "io/time_series.h"

namespace voxplore::cli {

/// --time T: a whole number >= 0, or none when not given. Throws Error for anything else.
std::optional<std::size_t> timeOption(const Args& args);

/// The step `info` shows: --time, else the step the path itself is.
std::size_t shownStep(const TimeSeriesInfo& info, const std::optional<std::size_t>& time);

/// info's "time" line (nothing for a single volume without --time).
void printTimeSeries(const TimeSeriesInfo& info, std::size_t step, std::ostream& out);
/// info --json's "time" object: steps, the step shown, and for numbered files their pattern.
nlohmann::json timeSeriesJson(const TimeSeriesInfo& info, std::size_t step);

}  // namespace voxplore::cli
