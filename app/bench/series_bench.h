// `voxplore bench --series PATH|generate`: stepping through a time series as the window does,
// the time from asking for a step to its first full-resolution frame (load, histogram, BVH,
// frame), per step.
#pragma once

#include <iosfwd>

#include "cli_args.h"

namespace voxplore::cli {

/// Runs the series benchmark the arguments ask for (--series, --time, --steps, --size,
/// --json); returns the exit code.
int seriesBench(const Args& args, std::ostream& out, std::ostream& err);

}  // namespace voxplore::cli
