// HDF5 files written with the HDF5 C API for the command-line and window tests: volumes as one
// dataset, a 4D one (time, z, y, x) when there are several steps. Holds the process-wide HDF5
// lock while libhdf5 runs (hdf5Mutex()).
#pragma once

#include <hdf5.h>

#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/volume.h"
#include "io/hdf5_reader.h"

namespace voxplore::test {

/// How writeHdf5Steps lays out its dataset.
struct Hdf5StepsLayout {
  std::vector<hsize_t> chunk;  ///< chunks (C order, one per dimension) with deflate; empty: none
  bool fourD = true;           ///< (time, z, y, x); false: one step as (z, y, x)
  bool append = false;         ///< adds the dataset to an existing file
};

/// Writes `steps` (of one dims and type) as dataset `dataset` of the file `path`: 4D (time, z, y,
/// x), or 3D (z, y, x) for one step when the layout says so.
inline void writeHdf5Steps(const std::string& path, const std::string& dataset,
                           const std::vector<const Volume*>& steps,
                           const Hdf5StepsLayout& layout = {}) {
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  const auto check = [](hid_t status, const char* what) {
    if (status < 0) throw std::runtime_error(std::string("test HDF5 call failed: ") + what);
    return status;
  };
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const Volume& first = *steps.at(0);
  hid_t memType = H5T_NATIVE_FLOAT;
  switch (first.type()) {
    case VoxelType::UInt8:
      memType = H5T_NATIVE_UINT8;
      break;
    case VoxelType::Int16:
      memType = H5T_NATIVE_INT16;
      break;
    case VoxelType::UInt16:
      memType = H5T_NATIVE_UINT16;
      break;
    case VoxelType::Float32:
      memType = H5T_NATIVE_FLOAT;
      break;
  }
  const Dims& d = first.dims();
  std::vector<hsize_t> shape = {hsize_t(d[2]), hsize_t(d[1]), hsize_t(d[0])};
  if (layout.fourD) shape.insert(shape.begin(), steps.size());
  std::vector<std::uint8_t> data;
  for (const Volume* v : steps) data.insert(data.end(), v->data(), v->data() + v->bytes());
  const hid_t file =
      check(layout.append ? H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                          : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
            "H5Fcreate");
  const hid_t space =
      check(H5Screate_simple(int(shape.size()), shape.data(), nullptr), "H5Screate_simple");
  const hid_t dcpl = check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate");
  if (!layout.chunk.empty()) {
    check(H5Pset_chunk(dcpl, int(layout.chunk.size()), layout.chunk.data()), "H5Pset_chunk");
    check(H5Pset_deflate(dcpl, 4), "H5Pset_deflate");
  }
  const hid_t lcpl = check(H5Pcreate(H5P_LINK_CREATE), "H5Pcreate");
  check(H5Pset_create_intermediate_group(lcpl, 1), "H5Pset_create_intermediate_group");
  const hid_t ds = check(H5Dcreate2(file, dataset.c_str(), memType, space, lcpl, dcpl, H5P_DEFAULT),
                         "H5Dcreate2");
  check(H5Dwrite(ds, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "H5Dwrite");
  H5Dclose(ds);
  H5Pclose(lcpl);
  H5Pclose(dcpl);
  H5Sclose(space);
  H5Fclose(file);
}

inline void writeHdf5Steps(const std::string& path, const std::string& dataset,
                           const std::vector<Volume>& steps, const Hdf5StepsLayout& layout = {}) {
  std::vector<const Volume*> all;
  for (const Volume& v : steps) all.push_back(&v);
  writeHdf5Steps(path, dataset, all, layout);
}

/// One volume as a 3D dataset (z, y, x).
inline void writeHdf5Volume(const std::string& path, const std::string& dataset, const Volume& v,
                            bool append = false) {
  Hdf5StepsLayout layout;
  layout.fourD = false;
  layout.append = append;
  writeHdf5Steps(path, dataset, std::vector<const Volume*>{&v}, layout);
}

}  // namespace voxplore::test
