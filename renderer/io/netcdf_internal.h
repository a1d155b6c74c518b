// Internals of the NetCDF reader (io/netcdf.h), shared by its source files only: the open file,
// the variables (netcdf_vars.cpp), a variable's read plan with its packing and missing values
// (netcdf_plan.cpp), the geometry from coordinate variables (netcdf_coords.cpp) and the voxel
// read (netcdf_data.cpp). Every function here expects its caller to hold hdf5Mutex().
#pragma once

#include <netcdf.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/volume.h"
#include "io/netcdf.h"

namespace voxplore::netcdfdetail {

/// An open NetCDF file (nc_open, or nc_open_mem on a caller's buffer), closed on destruction.
class NcFile {
 public:
  /// `name` names the file in messages; `path` is opened, or `memory` when given.
  NcFile(const std::string& path, const std::string& name, const void* memory = nullptr,
         std::size_t size = 0);
  ~NcFile();
  NcFile(const NcFile&) = delete;
  NcFile& operator=(const NcFile&) = delete;

  int id() const { return id_; }
  const std::string& name() const { return name_; }
  /// The classic formats (classic, 64-bit offset, 64-bit data), whose data is stored unfiltered.
  bool classic() const { return classic_; }
  /// The file's size in bytes (the buffer's for one in memory).
  std::uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }
  /// The buffer of a file opened in memory, else null.
  const void* memory() const { return memory_; }

 private:
  int id_ = -1;
  std::string path_;
  const void* memory_ = nullptr;
  std::string name_;
  bool classic_ = false;
  std::uint64_t size_ = 0;
};

/// The header of a classic-format file, walked before libnetcdf reads it: its counts (dimensions,
/// attributes, variables, a variable's rank) fit the file, since libnetcdf allocates them as
/// declared; throws Error naming the file (netcdf_classic.cpp).
void checkClassicHeader(const NcFile& f);
/// Every variable's data of a classic-format file lies inside the file (libnetcdf reads what a
/// truncated file lacks as zeros); throws Error naming the first that does not
/// (netcdf_classic.cpp).
void checkClassicLayout(const NcFile& f);

/// " (libnetcdf: <nc_strerror>)" for a status, to end a sentence.
std::string ncDetail(int status);

/// A variable of a group: the group's id and the variable's id in it.
struct VarRef {
  int group = 0;
  int var = 0;
  std::string name;  ///< "t" in the root group, "sub/t" in a subgroup
};

/// Every variable of the file (root group first, then subgroups depth first), at most a few
/// thousand: more is refused as not a volume file.
std::vector<VarRef> allVariables(const NcFile& f);
/// The dimensions' ids and lengths of a variable; throws Error naming it.
struct VarShape {
  nc_type type = NC_NAT;
  std::vector<int> dimIds;
  std::vector<std::size_t> lengths;
  std::vector<std::string> dimNames;
};
VarShape varShape(const NcFile& f, const VarRef& v);
/// Whether a variable is a volume: numeric, 3 dimensions or 4 (time first).
bool isVolumeVariable(const VarShape& s);
/// The listing entry of a volume variable.
NetcdfVariableInfo describeVariable(const NcFile& f, const VarRef& v, const VarShape& s);
/// The variable `name` names (empty: the only volume variable); throws Error listing the choices.
VarRef chooseVariable(const NcFile& f, const std::string& name);

// --- The plan (netcdf_plan.cpp) ---

/// The stored scalar type of a variable (with _Unsigned applied).
enum class NcScalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };
std::size_t scalarSize(NcScalar t);
const char* scalarName(NcScalar t);

/// Everything needed to read one time step of a volume variable, validated.
struct ReadPlan {
  VarRef var;
  std::string what;  ///< "f.nc: variable t", for messages
  NcScalar stored = NcScalar::UInt8;
  VoxelType target = VoxelType::UInt8;
  Dims dims{0, 0, 0};    ///< x fastest
  bool hasTime = false;  ///< a 4D variable
  std::size_t timeSteps = 1;
  std::size_t time = 0;  ///< the step read
  double scale = 1.0, offset = 0.0;
  bool packed = false;  ///< scale or offset other than 1 and 0
  /// Missing values in stored units: _FillValue and missing_value listed, and whatever lies
  /// outside valid_range (or valid_min, valid_max).
  MissingValues missingStored;
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  std::array<bool, 3> flip{false, false, false};  ///< descending coordinates, x y z
  bool compressed = false;
  std::vector<std::string> notes;
};

/// Validates the variable (type, shape, time step, attributes, coordinates) and its size
/// against the file and the memory budget; throws Error with one sentence.
ReadPlan makePlan(const NcFile& f, const std::string& variable, std::optional<std::size_t> time);
/// The header a plan describes.
VolumeHeader planHeader(const ReadPlan& p);

// --- Coordinates (netcdf_coords.cpp) ---

/// Origin, spacing and flips from the coordinate variables of the x, y and z dimensions (names
/// in file order z, y, x), with notes for uneven or unusable ones.
void readCoordinates(const NcFile& f, const VarRef& v, const std::array<std::string, 3>& zyx,
                     const std::array<std::size_t, 3>& lengths, ReadPlan& plan);

// --- The voxels (netcdf_data.cpp) ---

/// Bytes of staging the read needs beside the volume (0 when it reads straight into it).
std::uint64_t stagingBytes(const ReadPlan& p);
/// Reads the plan's step into `volume` (allocated for it), unpacking and marking missing float
/// voxels NaN; `report` gets the fraction done after each slab. No flip, no finalize.
void readVoxels(const NcFile& f, const ReadPlan& p, Volume& volume,
                const std::function<void(double)>& report);
/// The missing values in the volume's units, for Volume::finalize of integer volumes.
MissingValues missingValues(const ReadPlan& p);

}  // namespace voxplore::netcdfdetail
