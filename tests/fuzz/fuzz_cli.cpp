// Command-line option values: one argument per line, through the global --memory-budget and
// the render command's parser and option handling (exactly what `voxplore render` runs before
// loading), against a small volume. Anything accepted must leave a frame that validates.
#include <sstream>

#include "cli.h"
#include "cli_render.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore;
  using namespace voxplore::fuzz;
  (void)scratch();
  static const Volume volume = [] {
    Volume v({5, 4, 3}, VoxelType::UInt16, {0.5, 1.0, 2.0}, {-1.0, 2.0, 3.0});
    for (std::int64_t i = 0; i < v.voxelCount(); ++i)
      v.as<std::uint16_t>()[i] = static_cast<std::uint16_t>(i * 997);
    v.finalize();
    return v;
  }();
  std::vector<std::string> argv;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(in, line);) argv.push_back(line);
  try {
    argv = cli::takeMemoryBudget(argv);
    setMemoryBudget(kFuzzMemoryBudget);
    const cli::Args args = cli::renderArgs(argv);
    Session session;
    const bool fromSession = !args.positional().empty() && args.positional()[0] == "session";
    const cli::RenderCommandOptions o = cli::applyRenderOptions(args, volume, fromSession, session);
    session.frame.validate("fuzz");
    if (o.repeat < 1 || o.leafSize < 1) die("render options out of range");
  } catch (const Error& e) {
    setMemoryBudget(kFuzzMemoryBudget);
    checkMessage(e);
  }
  return 0;
}
