// The headless commands `run` dispatches (cli.cpp), the ones that live in files of their own,
// and what every command shares.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "cli_args.h"
#include "io/volume_io.h"

namespace voxplore::cli {

/// Whether --help or -h is among the arguments.
bool wantsHelp(const std::vector<std::string>& args);

/// --raw, --dataset, --time, --channel and --series as the loaders take them.
LoadOptions loadOptionsFrom(const Args& args);

/// `voxplore info FILE ...` (args exclude "info"): describes a volume, or lists an HDF5 file's
/// datasets, a NetCDF file's variables, a DICOM folder's series; returns the exit code.
int cmdInfo(const std::vector<std::string>& args, std::ostream& out);

}  // namespace voxplore::cli
