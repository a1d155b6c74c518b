// NRRD headers and payloads (.nrrd); the same bytes are also in.raw beside it, so a detached
// header naming "data file: in.raw" reaches the detached path.
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore::fuzz;
  writeInput("in.raw", data, size);
  probeAndLoad(writeInput("in.nrrd", data, size));
  return 0;
}
