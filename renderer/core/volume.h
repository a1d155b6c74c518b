// Volume: a regular grid of scalar samples with spacing and origin (docs/rendering-model.md,
// section 1).
//
// Voxel (i, j, k) is a point sample at origin + (i sx, j sy, k sz) of the volume's frame, x
// fastest in memory; a direction matrix places that frame in the world (model section 1).
// Storage is one of four voxel types; the allocation is padded so SIMD gathers may read up to
// `kPaddingBytes` past the last voxel. Values are data units after the file's own scaling.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/mapped_file.h"

namespace voxplore {

enum class VoxelType { UInt8, Int16, UInt16, Float32 };

/// Bytes per voxel of a type.
std::size_t voxelSize(VoxelType type);
/// Lower-case name of a type: "uint8", "int16", "uint16", "float32".
const char* voxelTypeName(VoxelType type);
/// Parses a type name; throws Error naming `what` when unknown.
VoxelType parseVoxelType(const std::string& name, const std::string& what);

/// A progress callback: fraction done in [0, 1]; return false to cancel. Called after each
/// step of the work, and while a reader waits on work that reports nothing (an isolated HDF5
/// read) again with the last fraction every ~50 ms, so that a cancel is seen at once.
using Progress = std::function<bool(double)>;

/// Histogram of voxel values over [lo, hi] in equal bins.
struct Histogram {
  double lo = 0.0;
  double hi = 1.0;
  std::vector<std::uint64_t> counts;
};

/// Float voxels beyond this magnitude are clamped to it at load, so that the difference of any
/// two voxels is finite in single precision.
inline constexpr double kMaxFloatVoxel = 0x1p125;

/// A value converted to a float voxel: finite values clamped to +-kMaxFloatVoxel first (a double
/// beyond the float range must not be cast), NaN and infinities kept for finalize().
inline float toFloatVoxel(double v) {
  if (!(std::abs(v) <= kMaxFloatVoxel))
    return std::isnan(v) || std::isinf(v) ? static_cast<float>(v)
                                          : static_cast<float>(std::copysign(kMaxFloatVoxel, v));
  return static_cast<float>(v);
}

/// Voxel values a file marks as missing data: the values listed (a NetCDF _FillValue,
/// missing_value) and every value outside [validMin, validMax] (valid_range, valid_min,
/// valid_max). The default marks nothing.
struct MissingValues {
  std::vector<double> values;
  double validMin = -HUGE_VAL;
  double validMax = HUGE_VAL;
  /// Whether nothing is marked.
  bool empty() const { return values.empty() && !hasValidRange(); }
  /// Whether a valid range narrower than all values is set.
  bool hasValidRange() const { return validMin != -HUGE_VAL || validMax != HUGE_VAL; }
  /// Whether `x` is marked missing (NaN is not: it is never in range nor listed).
  bool contains(double x) const {
    return x < validMin || x > validMax ||
           std::find(values.begin(), values.end(), x) != values.end();
  }
};

/// The patient coordinate system a file's world coordinates are given in, where it says so:
/// DICOM's LPS (+x left, +y posterior, +z superior) or NIfTI's RAS (+x right, +y anterior,
/// +z superior).
enum class PatientAxes { None, LPS, RAS };
/// "LPS", "RAS", or "" for None.
const char* patientAxesName(PatientAxes axes);

/// Dims as 64-bit integers, x fastest.
using Dims = std::array<std::int64_t, 3>;

/// The memory budget for volume data, in bytes: a volume (with any staging buffer) that would
/// exceed it is refused before allocation. Default: 80% of the machine's physical memory.
std::uint64_t memoryBudget();
/// Sets the budget (0 restores the default).
void setMemoryBudget(std::uint64_t bytes);
/// Throws Error "`what`: needs N GiB, more than the memory budget of M GiB" when bytes exceed it.
void checkMemoryBudget(std::uint64_t bytes, const std::string& what);
/// "1.5 GiB", "300.0 MiB": for messages.
std::string formatBytes(double bytes);

/// Returns nx*ny*nz*bytesPerVoxel, or throws Error (prefix `what`) when it overflows.
std::uint64_t checkedVolumeBytes(const Dims& dims, std::size_t bytesPerVoxel,
                                 const std::string& what);

class Volume {
 public:
  /// SIMD gathers may read this many bytes past the last voxel.
  static constexpr std::size_t kPaddingBytes = 64;

  /// Private: ordinary memory. Shared: pages mapped MAP_SHARED, so that a child process the
  /// reader forks (io/isolate.h) fills them for the parent. (A file's own bytes: mapFile.)
  enum class Storage { Private, Shared };

  Volume() = default;
  /// Allocates a zeroed volume; dims must be > 0 (checked).
  Volume(const Dims& dims, VoxelType type, glm::dvec3 spacing = {1, 1, 1},
         glm::dvec3 origin = {0, 0, 0}, Storage storage = Storage::Private);

  /// A volume whose voxels are `path`'s bytes from `offset` (the file's layout is the
  /// volume's: its type, native byte order, x fastest, no gaps), mapped copy-on-write: no copy,
  /// no allocation (core/mapped_file.h). Nullopt when the file cannot be mapped, or mapping is
  /// off: the caller reads it instead, as when `offset` is no multiple of the voxel size. The
  /// caller checks the memory budget.
  static std::optional<Volume> mapFile(const std::string& path, std::uint64_t offset,
                                       const Dims& dims, VoxelType type);
  /// The voxels are a mapped file's (mapFile).
  bool mapped() const { return data_.get_deleter().file.base != nullptr; }
  /// Empty unless the mapped file was cut short or changed since (fileMappingProblem): one
  /// sentence naming it.
  std::string fileProblem() const;

  const Dims& dims() const { return dims_; }
  VoxelType type() const { return type_; }
  glm::dvec3 spacing() const { return spacing_; }
  double minSpacing() const { return std::min({spacing_.x, spacing_.y, spacing_.z}); }
  glm::dvec3 origin() const { return origin_; }
  void setSpacing(glm::dvec3 s);
  void setOrigin(glm::dvec3 o) { origin_ = o; }
  /// The direction matrix R, a proper rotation (docs/rendering-model.md, section 1): the world
  /// point of a point p of the volume's frame is origin + R (p - origin). The identity for
  /// axis-aligned files; the renderers work in the volume's frame.
  const glm::dmat3& direction() const { return direction_; }
  /// Sets R; throws Error unless it is a rotation (orthonormal, determinant +1) within 1e-6.
  void setDirection(const glm::dmat3& r);
  bool oriented() const { return oriented_; }
  /// The world point of a point of the volume's frame (the point itself when not oriented).
  glm::dvec3 worldPoint(glm::dvec3 p) const {
    return oriented_ ? origin_ + direction_ * (p - origin_) : p;
  }
  /// A world direction in the volume's frame (R^T v).
  glm::dvec3 frameDirection(glm::dvec3 v) const;
  PatientAxes patientAxes() const { return patientAxes_; }
  void setPatientAxes(PatientAxes a) { patientAxes_ = a; }
  std::int64_t voxelCount() const { return dims_[0] * dims_[1] * dims_[2]; }
  std::size_t bytes() const { return static_cast<std::size_t>(voxelCount()) * voxelSize(type_); }

  /// World box spanned by the voxel centres (docs/rendering-model.md, section 1).
  glm::dvec3 boxMin() const { return origin_; }
  glm::dvec3 boxMax() const;

  /// Raw storage (bytes() valid bytes followed by kPaddingBytes zero bytes), 64-byte aligned
  /// (a mapped file's: aligned to its voxel size).
  std::uint8_t* data() { return data_.get(); }
  const std::uint8_t* data() const { return data_.get(); }
  template <typename T>
  T* as() {
    return reinterpret_cast<T*>(data_.get());
  }
  template <typename T>
  const T* as() const {
    return reinterpret_cast<const T*>(data_.get());
  }

  /// Value of voxel (i, j, k) in data units; indices must be in range.
  double at(std::int64_t i, std::int64_t j, std::int64_t k) const;

  /// Scans the voxels in parallel: replaces NaN/Inf float voxels by the smallest finite value
  /// (docs/rendering-model.md, section 1), counts them, and sets the value range. Readers call this
  /// once.
  void finalize() { finalize({}); }
  /// As finalize(), and integer voxels `missing` marks (values a file marks as missing data, such
  /// as a NetCDF _FillValue, or outside its valid_range) are replaced and counted as NaN voxels
  /// are. Float volumes mark missing voxels as NaN themselves.
  void finalize(const MissingValues& missing);
  double minValue() const { return min_; }
  double maxValue() const { return max_; }
  /// NaN or infinite voxels (and integer voxels marked missing) replaced at load.
  std::int64_t nonFiniteCount() const { return nonFinite_; }

  /// Histogram of the values over [minValue, maxValue] with `bins` bins, in parallel.
  Histogram histogram(int bins = 256) const;
  /// Histogram over [lo, hi] (values outside land in the end bins): the steps of a series binned
  /// alike, so that their counts add up (io/series_range.h).
  Histogram histogram(int bins, double lo, double hi) const;

  /// Notes from loading (conversions done, replaced voxels, ignored fields).
  std::vector<std::string>& notes() { return notes_; }
  const std::vector<std::string>& notes() const { return notes_; }
  /// Where the volume came from (file path, or a generator's description).
  std::string source;

 private:
  struct FreeStorage {
    FreeStorage() noexcept : mapped(0) {}
    explicit FreeStorage(std::size_t bytes) noexcept : mapped(bytes) {}
    explicit FreeStorage(const FileMapping& m) noexcept : mapped(0), file(m) {}
    std::size_t mapped;  ///< bytes of a shared mapping (munmap), 0 for aligned_alloc (free)
    FileMapping file;    ///< a mapped file (unmapFileRange), when its base is set
    void operator()(std::uint8_t* p) const;
  };
  Dims dims_{0, 0, 0};
  VoxelType type_ = VoxelType::UInt8;
  glm::dvec3 spacing_{1, 1, 1};
  glm::dvec3 origin_{0, 0, 0};
  glm::dmat3 direction_{1.0};
  bool oriented_ = false;
  PatientAxes patientAxes_ = PatientAxes::None;
  std::unique_ptr<std::uint8_t[], FreeStorage> data_;
  double min_ = 0.0;
  double max_ = 0.0;
  std::int64_t nonFinite_ = 0;
  std::vector<std::string> notes_;
};

/// Calls f with a typed null pointer for the volume's voxel type: f(static_cast<T*>(nullptr)).
template <typename F>
decltype(auto) dispatchVoxelType(VoxelType type, F&& f) {
  switch (type) {
    case VoxelType::UInt8:
      return f(static_cast<std::uint8_t*>(nullptr));
    case VoxelType::Int16:
      return f(static_cast<std::int16_t*>(nullptr));
    case VoxelType::UInt16:
      return f(static_cast<std::uint16_t*>(nullptr));
    case VoxelType::Float32:
      break;
  }
  return f(static_cast<float*>(nullptr));
}

}  // namespace voxplore
