// Internals of the HDF5 reader (io/hdf5_reader.h), shared by its source files and by nothing
// else: owned HDF5 handles, the error stack, opening files and datasets (hdf5_file.cpp,
// hdf5_datasets.cpp), datatypes and filters (hdf5_types.cpp), spacing attributes
// (hdf5_spacing.cpp), the checks made before allocating (hdf5_checks.cpp) and the voxel read
// (hdf5_data.cpp). Every function here expects its caller to hold hdf5Mutex().
#pragma once

#include <hdf5.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/file_info.h"
#include "core/volume.h"
#include "io/hdf5_reader.h"

namespace voxplore::hdf5detail {

/// Owns an HDF5 identifier and closes it with the matching H5*close function.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer close) : id_(id), close_(close) {}
  Hid(Hid&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}
  Hid& operator=(Hid&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      close_ = other.close_;
    }
    return *this;
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() { reset(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// --- The file (hdf5_file.cpp) ---

/// The HDF5 error stack of the failure just reported.
struct Hdf5Failure {
  std::string description;  ///< the most specific non-empty description
  bool truncated = false;   ///< some entry says the file is truncated
};

/// Reads and clears the HDF5 error stack.
Hdf5Failure hdf5Failure();

/// " (most specific HDF5 error description)" for the failure just reported, or "".
std::string hdf5Detail();

/// Turns off HDF5's printing of its error stack; the callers report errors themselves.
void silenceHdf5();

enum class Signature { Unreadable, Absent, Present };

/// Looks for the HDF5 signature at 0, 512, 1024, 2048, ... (the possible superblock offsets);
/// says in `why` (when given) why an unreadable file cannot be read.
Signature findSignature(const std::string& path, std::string* why);

/// Opens the file read-only; `name` is the file's name for error messages.
Hid openFile(const std::string& path, const std::string& name);

// --- Datatypes and filters (hdf5_types.cpp) ---

/// How a file datatype is read.
struct TypeInfo {
  bool numeric = false;
  std::string name;  ///< "int32", "float64", ... or the class name when not numeric
  std::size_t size = 0;
  VoxelType target = VoxelType::UInt8;
  bool converted = false;
  bool unsupportedLayout = false;  ///< a number type whose bit layout is refused
};

/// How a file datatype is read: numeric or not, its name, and the voxel type it becomes.
TypeInfo describeType(hid_t type);

/// The native HDF5 memory type of a voxel type.
hid_t memoryType(VoxelType type);

/// Filters of a dataset creation property list, in pipeline order.
struct Filter {
  H5Z_filter_t id;
  std::string name;
};

/// The filters of a dataset creation property list, in pipeline order.
std::vector<Filter> filtersOf(hid_t dcpl);

/// The filters' names joined by '+' ("shuffle+deflate"), or "".
std::string joinFilters(const std::vector<Filter>& filters);

// --- The datasets (hdf5_datasets.cpp) ---

/// Describes a dataset when it is 3D and numeric.
std::optional<Hdf5DatasetInfo> describeDataset(hid_t dataset, const std::string& path);

/// The file's 3D numeric datasets sorted by path.
std::vector<Hdf5DatasetInfo> collectDatasets(hid_t file, const std::string& name);

/// Opens the dataset at `path` (already normalised to "/a/b").
Hid openDataset(hid_t file, const std::string& path, const std::string& name);

/// The dataset to read, normalised to "/a/b": the one named, else the file's only 3D dataset.
std::string chooseDataset(hid_t file, const std::string& dataset, const std::string& name);

// --- Spacing (hdf5_spacing.cpp) ---

/// Spacing (x, y, z) from the dataset's attributes, else its parent group's, else 1.
glm::dvec3 readSpacing(hid_t file, hid_t dataset, const std::string& path, const std::string& name);

// --- Checks before allocating (hdf5_checks.cpp) ---

/// A rank-3 or rank-4 dataset's chunk dimensions: zeros when it is not chunked.
struct ChunkShape {
  std::array<hsize_t, 3> zyx{0, 0, 0};
  hsize_t time = 0;  ///< a 4D dataset's chunk length along time; 1 for a chunked 3D dataset
};

/// Refuses a shape beyond the maximum shape or chunks that do not fit it (a dataset of rank 3,
/// z, y, x, or 4, time, z, y, x); returns the chunk dimensions.
ChunkShape checkShapeAndChunks(hid_t space, hid_t dcpl, const std::string& what);

/// A dataset's storage as checkStorage found it.
struct DatasetStorage {
  Hid dcpl;  ///< the dataset creation property list
  H5D_layout_t layout = H5D_LAYOUT_ERROR;
  std::array<hsize_t, 3> chunk{0, 0, 0};  ///< z, y, x; zeros unless chunked
  hsize_t timeChunk = 0;                  ///< along time (1 for a 3D dataset); 0 unless chunked
};

/// Checks the storage of the dataset `ds` of the file at `path`, whose voxels (every time step
/// of a 4D dataset) take `fileBytes`:
/// shape and chunks, the filters this HDF5 library has, and for contiguous data the bytes stored.
DatasetStorage checkStorage(hid_t ds, hid_t space, const std::string& path, std::uint64_t fileBytes,
                            const std::string& what);

// --- The voxels (hdf5_data.cpp, hdf5_reader.cpp) ---

/// Whether libhdf5 runs in forked children (isolate.h); not when VOXPLORE_HDF5_IN_PROCESS is set.
bool isolateHdf5();

/// Everything of readHdf5 (step `time` of a 4D dataset) except finalize(); the caller holds the
/// HDF5 lock, which `report` releases while the caller's progress runs.
Volume readLocked(const std::string& path, const std::string& dataset, std::size_t time,
                  const std::function<void(double)>& report);

}  // namespace voxplore::hdf5detail
