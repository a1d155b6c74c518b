// VTK image data: the first byte picks the form (even: legacy .vtk, odd: XML .vti), the rest is
// the file.
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore::fuzz;
  if (size == 0) return 0;
  probeAndLoad(writeInput(data[0] % 2 ? "in.vti" : "in.vtk", data + 1, size - 1));
  return 0;
}
