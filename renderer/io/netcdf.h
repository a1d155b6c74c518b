// NetCDF volumes (`.nc`, `.nc4`, `.cdf`: climate and simulation output) read through libnetcdf:
// the classic, 64-bit offset and 64-bit data (CDF5) formats and NetCDF-4 (HDF5 underneath, with
// its chunking and compression).
//
// Variables: every numeric variable of 3 dimensions, or 4 with the first one taken as time, is a
// volume (in the root group and in subgroups, named "group/variable"). Dimension order: NetCDF
// is C order, the last dimension varying fastest, so a variable (z, y, x) is laid out exactly as
// Voxplore's x-fastest volume: its dims are {nx, ny, nz}, the NetCDF dimensions reversed, and
// the voxels are copied as they come. A 4D variable (time, z, y, x) gives step 0, or the step
// LoadOptions::time names.
//
// Values: `scale_factor` and `add_offset` unpack the stored values (value = stored * scale +
// offset); `_FillValue` and `missing_value` (in stored units) mark missing voxels, which are
// replaced and counted as NaN voxels are (docs/rendering-model.md, section 1). Integer storage
// is kept when the unpacked values are integers that fit uint8, int16 or uint16; otherwise the
// voxels become float32 with a note. `_Unsigned = "true"` on a byte, short or int variable (the
// classic formats' way to store unsigned integers) reads it as unsigned.
//
// Geometry: a coordinate variable (1D, named as its dimension) of the x, y or z dimension gives
// the origin (its first value) and the spacing (its step) when its values are evenly spaced; a
// descending one is flipped into place; an uneven one gives its mean step with a note.
//
// Errors are voxplore::Error with one sentence naming the file and the variable or attribute.
// Sizes are checked before allocating: against the file's size for the classic formats (which
// libnetcdf would pad with zeros when short) and against the memory budget. libnetcdf is not
// thread-safe and NetCDF-4 files go through libhdf5, so every call holds hdf5Mutex(); NetCDF-4
// files are walked and read in forked children as HDF5 files are (io/isolate.h).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// One volume-shaped variable of a NetCDF file, for `info` and the dataset browser.
struct NetcdfVariableInfo {
  std::string name;           ///< "temperature", or "group/temperature" in a subgroup
  Dims dims{0, 0, 0};         ///< x fastest: the variable's last three dimensions reversed
  std::size_t timeSteps = 1;  ///< the first dimension's length for a 4D variable
  std::string dimensions;     ///< the dimensions' names as the file orders them, "time, z, y, x"
  std::string type;           ///< "int16", "float32", ..., as stored
  bool packed = false;        ///< scale_factor or add_offset given
  bool compressed = false;    ///< deflate (NetCDF-4)
};

/// The file's 3D and 4D numeric variables, in file order (root group first). Throws Error when
/// the file is not NetCDF or cannot be read.
std::vector<NetcdfVariableInfo> listNetcdfVariables(const std::string& path);

/// The variable's shape, types, spacing, origin and time steps without reading voxels; `variable`
/// empty picks the file's only volume variable (an Error lists them when there are several).
VolumeHeader probeNetcdf(const std::string& path, const std::string& variable = {},
                         std::optional<std::size_t> time = std::nullopt);

/// Reads one time step (default 0) of a variable, by slabs of z-slices, calling progress after
/// each; returning false cancels with Error("loading cancelled").
Volume readNetcdf(const std::string& path, const std::string& variable = {},
                  std::optional<std::size_t> time = std::nullopt, const Progress& progress = {});

/// The same from a file held in memory (nc_open_mem), in this process: for the fuzz target.
/// `name` stands for the file in messages.
std::vector<NetcdfVariableInfo> listNetcdfVariablesInMemory(const std::string& name,
                                                            const void* data, std::size_t size);
Volume readNetcdfInMemory(const std::string& name, const void* data, std::size_t size,
                          const std::string& variable,
                          std::optional<std::size_t> time = std::nullopt);

/// True when the file starts with a classic NetCDF signature ("CDF" and 1, 2 or 5). NetCDF-4
/// files carry the HDF5 signature instead. Never throws.
bool isClassicNetcdfFile(const std::string& path);

}  // namespace voxplore
