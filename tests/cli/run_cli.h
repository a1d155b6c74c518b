// The subcommands run in-process, for the command-line tests: exit code and what they print.
#pragma once

#include <sstream>
#include <string>
#include <vector>

#include "cli.h"

namespace voxplore::test {

struct Result {
  int code;
  std::string out, err;
};

inline Result run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = cli::run(args, out, err);
  return {code, out.str(), err.str()};
}

}  // namespace voxplore::test
