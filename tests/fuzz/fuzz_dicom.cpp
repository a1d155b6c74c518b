// One DICOM file (a single slice, an enhanced multi-frame object, any transfer syntax), opened
// alone in its scratch folder: the header through GDCM, the geometry checks, the pixel decoding.
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore::fuzz;
  probeAndLoad(writeInput("in.dcm", data, size));
  return 0;
}
