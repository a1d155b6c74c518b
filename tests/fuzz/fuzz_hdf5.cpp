// HDF5 files: the dataset list, and every listed dataset (at most four) probed and loaded, as
// the dataset browser and `voxplore info` do; then the file without a dataset name.
#include <hdf5.h>

#include "fuzz_util.h"
#include "io/hdf5_reader.h"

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
  // Nothing may stay open: HDF5 would hand a file left open to the next open of the same path,
  // with its old contents.
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open != 0) die("HDF5 objects left open: " + std::to_string(open));
  return 0;
}
