// The desktop application's entry point.
#pragma once

#include <string>
#include <vector>

namespace voxplore::app {

/// Runs the Qt application: `args` empty opens the built-in sample volume, else the one file
/// given (a volume or a .voxplore session; `--raw DIMS:TYPE[:SPACING]` gives a raw file's
/// layout, else the raw import dialog asks for it). Returns the exit code.
int runGui(int argc, char** argv, const std::vector<std::string>& args);

}  // namespace voxplore::app
