// MetaImage headers and payloads (.mha); the same bytes are also in.raw and in0.raw to in2.raw
// beside it, so a header naming a data file, a LIST of them or the pattern in%d.raw reaches the
// detached paths (with HeaderSize = -1, the data are the input's last bytes).
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore::fuzz;
  for (const char* name : {"in.raw", "in0.raw", "in1.raw", "in2.raw"}) writeInput(name, data, size);
  probeAndLoad(writeInput("in.mha", data, size));
  return 0;
}
