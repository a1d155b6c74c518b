// voxplore: the desktop application and the headless subcommands.
#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "gui.h"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (voxplore::cli::isCommand(args)) return voxplore::cli::run(args, std::cout, std::cerr);
  try {
    return voxplore::app::runGui(argc, argv, voxplore::cli::takeMemoryBudget(args));
  } catch (const std::exception& e) {
    std::cerr << "voxplore: " << e.what() << "\n";
    return 2;
  }
}
