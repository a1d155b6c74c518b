// The headless `voxplore` subcommands: info, render, compare, generate. Each prints --help,
// returns non-zero with one clear sentence on any error, and shows a progress bar on stderr for
// long loads and renders when stderr is a terminal.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace voxplore::cli {

/// Runs `voxplore ARGS...` (args exclude the program name); returns the exit code.
int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// The built-in sample volume's description, rendered by the run command until the GUI exists.
int renderSample(std::ostream& out, std::ostream& err);

}  // namespace voxplore::cli
