// voxplore: the desktop application (W1.3) and the headless subcommands.
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return voxplore::cli::run(args, std::cout, std::cerr);
}
