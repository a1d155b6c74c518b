// NIfTI-1 in its three forms; the first byte picks one: .nii, .nii.gz (the rest gzipped here,
// so header mutations reach the gzip path), or a .hdr/.img pair split at 348 bytes.
#include <zlib.h>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore::fuzz;
  if (size == 0) return 0;
  const int form = data[0] % 3;
  const std::uint8_t* rest = data + 1;
  const std::size_t n = size - 1;
  if (form == 0) {
    probeAndLoad(writeInput("in.nii", rest, n));
  } else if (form == 1) {
    const std::string path = (scratch() / "in.nii.gz").string();
    gzFile gz = gzopen(path.c_str(), "wb");
    if (!gz) die("gzopen failed");
    if (n > 0 && gzwrite(gz, rest, static_cast<unsigned>(n)) != static_cast<int>(n))
      die("gzwrite failed");
    gzclose(gz);
    probeAndLoad(path);
  } else {
    const std::size_t head = n < 348 ? n : 348;
    writeInput("in.img", rest + head, n - head);
    probeAndLoad(writeInput("in.hdr", rest, head));
  }
  return 0;
}
