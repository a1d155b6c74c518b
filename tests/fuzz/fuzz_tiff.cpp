// TIFF stacks: a (multi-page) TIFF file read through OpenImageIO as slices.
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  voxplore::fuzz::probeAndLoad(voxplore::fuzz::writeInput("in.tif", data, size));
  return 0;
}
