// NetCDF files (classic, 64-bit offset, CDF5, NetCDF-4) opened from memory with nc_open_mem: the
// variable list, every listed variable (at most four) read at step 0 and, for a 4D one, at its
// last step, as `voxplore info` and the dataset browser do; then the file without a variable
// name. What loads must agree with its listing.
#include <hdf5.h>

#include <vector>

#include "fuzz_util.h"
#include "io/hdf5_reader.h"
#include "io/netcdf.h"

namespace {

void readChecked(const std::vector<std::uint8_t>& bytes, const voxplore::NetcdfVariableInfo* info,
                 std::optional<std::size_t> time) {
  using namespace voxplore;
  try {
    const Volume v = readNetcdfInMemory("in.nc", bytes.data(), bytes.size(),
                                        info ? info->name : std::string(), time);
    if (info && info->dims != v.dims()) fuzz::die("listing and load disagree on dims");
    if (!(v.minValue() <= v.maxValue())) fuzz::die("value range not ordered");
    if (!std::isfinite(v.minValue()) || !std::isfinite(v.maxValue()))
      fuzz::die("value range not finite");
  } catch (const Error& e) {
    fuzz::checkMessage(e);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore;
  fuzz::scratch();  // sets the memory budget
  // A copy (libnetcdf takes a non-const buffer), never empty so that its pointer is not null.
  std::vector<std::uint8_t> bytes(data, data + size);
  bytes.reserve(size + 1);
  try {
    const auto variables = listNetcdfVariablesInMemory("in.nc", bytes.data(), bytes.size());
    for (std::size_t i = 0; i < variables.size() && i < 4; ++i) {
      readChecked(bytes, &variables[i], std::nullopt);
      if (variables[i].timeSteps > 1) readChecked(bytes, &variables[i], variables[i].timeSteps - 1);
    }
  } catch (const Error& e) {
    fuzz::checkMessage(e);
  }
  readChecked(bytes, nullptr, std::nullopt);
  // Nothing may stay open inside libhdf5 (NetCDF-4 files).
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open != 0) fuzz::die("HDF5 objects left open: " + std::to_string(open));
  return 0;
}
