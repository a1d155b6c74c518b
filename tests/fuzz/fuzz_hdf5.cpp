// HDF5 files: the dataset list, and every listed dataset (at most four) probed and loaded, as
// the dataset browser and `voxplore info` do; then the file without a dataset name.
#include "io/hdf5_reader.h"

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore;
  using namespace voxplore::fuzz;
  const std::string path = writeInput("in.h5", data, size);
  try {
    const auto datasets = listHdf5Datasets(path);
    for (std::size_t i = 0; i < datasets.size() && i < 4; ++i) {
      LoadOptions o;
      o.dataset = datasets[i].path;
      probeAndLoad(path, o);
    }
  } catch (const Error& e) {
    checkMessage(e);
  }
  probeAndLoad(path);
  return 0;
}
