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

/// True when the arguments name a headless command (info, render, compare, generate, bench,
/// help, --version); anything else (no argument, a file) is for the desktop application.
bool isCommand(const std::vector<std::string>& args);

/// Takes a global `--memory-budget SIZE` out of the arguments and applies it.
std::vector<std::string> takeMemoryBudget(std::vector<std::string> args);

}  // namespace voxplore::cli
