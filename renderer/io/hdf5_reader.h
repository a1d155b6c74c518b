// HDF5 volumes (`.h5`, `.hdf5`, ilastik/ImageJ/Fiji exports) read through the HDF5 C API.
//
// Shape: HDF5 dataspace dims are C order (slowest first), so a dataset of shape (nz, ny, nx)
// becomes a Volume of dims {nx, ny, nz}.
//
// Voxel types: uint8, int16, uint16 and float32 are read as is; int8 becomes int16 and int32,
// uint32, int64, uint64, float64 (and other float sizes) become float32, each with a note in
// Volume::notes(). Strings, compounds, enums and other non-numeric types are refused.
//
// Time: a 4D dataset is read as (time, z, y, x), the order NetCDF gives a 4D variable: a series
// of the last three dimensions' volumes, of which one step (LoadOptions::time, default 0) is read
// by hyperslabs of that step alone.
//
// Spacing: taken from the first of the attributes `element_size_um`, `spacing`, `voxel_size`
// found on the dataset, or, when the dataset has none of them, on its parent group. The
// attribute must hold 3 numbers in C order (z, y, x), like the dataset shape; this is the
// ImageJ/ilastik convention for `element_size_um` and is assumed for `spacing` and
// `voxel_size` too. Every value must be finite and > 0. Without an attribute spacing is 1.
//
// Errors are voxplore::Error with one sentence naming the file and the dataset; the HDF5 error
// stack is never printed. The Debian HDF5 build is not thread-safe, so every HDF5 call in the
// process must hold hdf5Mutex(); the functions here do.
#pragma once

#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// One 3D or 4D numeric dataset of an HDF5 file, for `info` and the dataset browser.
struct Hdf5DatasetInfo {
  std::string path;           ///< absolute path inside the file, e.g. "/exported/data"
  Dims dims{0, 0, 0};         ///< x fastest, i.e. the HDF5 dims (the last three) reversed
  int rank = 3;               ///< 3 (z, y, x) or 4 (time, z, y, x)
  std::size_t timeSteps = 1;  ///< the first dimension's length for a 4D dataset
  std::string type;           ///< "uint8", "int8", "int16", "uint16", "int32", "float32", ...
  bool chunked = false;       ///< chunked layout (otherwise contiguous or compact)
  std::string compression;    ///< filters joined by '+' ("deflate", "shuffle+deflate"), or ""
};

/// Lists the file's 3D and 4D numeric datasets in all groups (recursively, hard links only), sorted
/// by path. Throws Error when the file is not HDF5 or cannot be read.
std::vector<Hdf5DatasetInfo> listHdf5Datasets(const std::string& path);

/// Reads a 3D numeric dataset, or step `time` of a 4D one (a step past the last is refused with
/// timeStepRange's sentence), (absolute path, the leading '/' optional) by hyperslabs of
/// z-slices, calling progress(fraction) after each (and every ~50 ms while libhdf5 works in its
/// child process); cancelling throws Error("loading cancelled") and kills that child. A child
/// that reports nothing for 60 s (longer for a slab over 240 MB: 4 MB a second) is killed:
/// Error("f.h5: the HDF5 library stopped responding reading this file's data (no progress for
/// 60 s); the load was stopped"). If `dataset` is empty and the file has exactly one 3D numeric
/// dataset, reads it, otherwise throws an Error listing the choices. Validates rank, shape, type,
/// spacing and (for contiguous datasets) the stored size before allocating.
Volume readHdf5(const std::string& path, const std::string& dataset, const Progress& progress = {},
                std::size_t time = 0);

/// True when the file carries the HDF5 signature at its start (or after a user block of
/// 512, 1024, 2048, ... bytes, where HDF5 also looks for it). Never throws.
bool isHdf5File(const std::string& path);

/// The dataset's shape, type, spacing and time steps (the one named, else the file's only 3D or
/// 4D dataset), without reading voxels.
VolumeHeader probeHdf5(const std::string& path, const std::string& dataset = {});

/// The process-wide lock every HDF5 C API call must hold (the library is not thread-safe).
/// Do not hold it while calling the functions above (they take it themselves).
std::mutex& hdf5Mutex();

/// The caller's progress for a reader that holds `lock` (on hdf5Mutex): each report runs the
/// progress with the lock released (it may take long, or take locks of its own) and takes it
/// again, also when unwinding; throws Error "loading cancelled" when the progress returns false.
std::function<void(double)> progressOutsideLock(std::unique_lock<std::mutex>& lock,
                                                const Progress& progress);

}  // namespace voxplore
