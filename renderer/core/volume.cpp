#include "core/volume.h"

#include <sys/mman.h>
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <iomanip>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace voxplore {

std::size_t voxelSize(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return 1;
    case VoxelType::Int16:
    case VoxelType::UInt16:
      return 2;
    case VoxelType::Float32:
      return 4;
  }
  return 1;
}

const char* voxelTypeName(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return "uint8";
    case VoxelType::Int16:
      return "int16";
    case VoxelType::UInt16:
      return "uint16";
    case VoxelType::Float32:
      return "float32";
  }
  return "?";
}

VoxelType parseVoxelType(const std::string& name, const std::string& what) {
  if (name == "uint8") return VoxelType::UInt8;
  if (name == "int16") return VoxelType::Int16;
  if (name == "uint16") return VoxelType::UInt16;
  if (name == "float32" || name == "float") return VoxelType::Float32;
  fail(what, " = '", name, "', must be uint8, int16, uint16 or float32");
}

std::uint64_t checkedVolumeBytes(const Dims& dims, std::size_t bytesPerVoxel,
                                 const std::string& what) {
  std::uint64_t total = bytesPerVoxel;
  for (int a = 0; a < 3; ++a) {
    if (dims[a] <= 0) fail(what, ": size[", a, "] = ", dims[a], ", must be > 0");
    if (total > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(dims[a]))
      fail(what, ": sizes ", dims[0], " x ", dims[1], " x ", dims[2], " overflow 64 bits");
    total *= static_cast<std::uint64_t>(dims[a]);
  }
  // Keep byte counts representable as signed 64-bit offsets with room for padding.
  if (total > (std::uint64_t{1} << 62))
    fail(what, ": sizes ", dims[0], " x ", dims[1], " x ", dims[2], " are too large");
  return total;
}

namespace {
std::atomic<std::uint64_t> gBudget{0};
std::uint64_t defaultBudget() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || size <= 0) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(double(pages) * double(size) * 0.8);
}
}  // namespace

std::uint64_t memoryBudget() {
  const std::uint64_t b = gBudget.load();
  return b ? b : defaultBudget();
}

void setMemoryBudget(std::uint64_t bytes) {
  gBudget = bytes;
}

std::string formatBytes(double b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024 && u < 4) {
    b /= 1024;
    ++u;
  }
  std::ostringstream out;
  out << std::fixed << std::setprecision(u ? 1 : 0) << b << " " << units[u];
  return out.str();
}

void checkMemoryBudget(std::uint64_t bytes, const std::string& what) {
  const std::uint64_t budget = memoryBudget();
  if (bytes > budget)
    fail(what, ": needs ", formatBytes(double(bytes)), ", more than the memory budget of ",
         formatBytes(double(budget)));
}

void Volume::FreeStorage::operator()(std::uint8_t* p) const {
  if (file.base)
    unmapFileRange(file);
  else if (mapped)
    ::munmap(p, mapped);
  else
    std::free(p);
}

Volume::Volume(const Dims& dims, VoxelType type, glm::dvec3 spacing, glm::dvec3 origin,
               Storage storage)
    : dims_(dims), type_(type), origin_(origin) {
  setSpacing(spacing);
  const std::uint64_t bytes = checkedVolumeBytes(dims, voxelSize(type), "volume");
  checkMemoryBudget(bytes, format("a ", dims[0], " x ", dims[1], " x ", dims[2], " ",
                                  voxelTypeName(type), " volume"));
  // aligned_alloc needs a size that is a multiple of the alignment.
  const std::size_t total = ((bytes + kPaddingBytes + 63) / 64) * 64;
  if (storage == Storage::Shared) {
    // Anonymous mappings are page-aligned and zero-filled.
    void* p = ::mmap(nullptr, total, PROT_READ | PROT_WRITE,
                     MAP_SHARED | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    if (p == MAP_FAILED) fail("cannot map ", bytes / (1024.0 * 1024.0), " MiB for the volume");
    data_ = std::unique_ptr<std::uint8_t[], FreeStorage>(static_cast<std::uint8_t*>(p),
                                                         FreeStorage{total});
    return;
  }
  // Large volumes ask for transparent huge pages: the gathers of a frame touch pages all over
  // the volume, and 2 MiB pages keep their translations in the TLB.
  constexpr std::size_t kHugePage = std::size_t(2) << 20;
  const bool huge = total >= 4 * kHugePage;
  const std::size_t allocated = huge ? (total + kHugePage - 1) / kHugePage * kHugePage : total;
  auto* p = static_cast<std::uint8_t*>(std::aligned_alloc(huge ? kHugePage : 64, allocated));
  if (!p) fail("cannot allocate ", bytes / (1024.0 * 1024.0), " MiB for the volume");
  if (huge) ::madvise(p, allocated, MADV_HUGEPAGE);  // (advice: no error matters)
  std::memset(p, 0, total);
  data_.reset(p);
}

std::optional<Volume> Volume::mapFile(const std::string& path, std::uint64_t offset,
                                      const Dims& dims, VoxelType type) {
  const std::uint64_t bytes = checkedVolumeBytes(dims, voxelSize(type), "volume");
  if (offset % voxelSize(type) != 0) return std::nullopt;
  const auto m = mapFileRange(path, offset, bytes, kPaddingBytes);
  if (!m) return std::nullopt;
  Volume v;
  v.dims_ = dims;
  v.type_ = type;
  v.data_ = std::unique_ptr<std::uint8_t[], FreeStorage>(m->data, FreeStorage{*m});
  return v;
}

std::string Volume::fileProblem() const {
  return mapped() ? fileMappingProblem(data_.get_deleter().file) : std::string();
}

void Volume::setSpacing(glm::dvec3 s) {
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(s[a]) || s[a] <= 0)
      fail("spacing[", a, "] = ", s[a], ", must be finite and > 0");
  spacing_ = s;
}

const char* patientAxesName(PatientAxes axes) {
  switch (axes) {
    case PatientAxes::LPS:
      return "LPS";
    case PatientAxes::RAS:
      return "RAS";
    case PatientAxes::None:
      break;
  }
  return "";
}

void Volume::setDirection(const glm::dmat3& r) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double d = glm::dot(r[a], r[b]);
      if (!(std::abs(d - (a == b ? 1.0 : 0.0)) <= 1e-6))
        fail("direction matrix: axes ", a, " and ", b, " have dot product ", d, ", not a rotation");
    }
  if (!(glm::determinant(r) > 0)) fail("direction matrix: determinant is not +1 (a reflection)");
  direction_ = r;
  oriented_ = r != glm::dmat3(1.0);
}

glm::dvec3 Volume::frameDirection(glm::dvec3 v) const {
  return glm::transpose(direction_) * v;
}

glm::dvec3 Volume::boxMax() const {
  return origin_ + glm::dvec3(double(dims_[0] - 1) * spacing_.x, double(dims_[1] - 1) * spacing_.y,
                              double(dims_[2] - 1) * spacing_.z);
}

double Volume::at(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const std::int64_t idx = i + dims_[0] * (j + dims_[1] * k);
  switch (type_) {
    case VoxelType::UInt8:
      return as<std::uint8_t>()[idx];
    case VoxelType::Int16:
      return as<std::int16_t>()[idx];
    case VoxelType::UInt16:
      return as<std::uint16_t>()[idx];
    case VoxelType::Float32:
      return as<float>()[idx];
  }
  return 0.0;
}

namespace {
struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  std::int64_t nonFinite = 0;
  std::int64_t clamped = 0;
};
Range join(const Range& a, const Range& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi), a.nonFinite + b.nonFinite,
          a.clamped + b.clamped};
}
constexpr std::int64_t kGrain = 1 << 16;
}  // namespace

namespace {

/// The range of v[begin, end) as finalize counts it, voxel by voxel in double: NaN and
/// infinities (and integers marked missing) left out and counted, floats beyond +-2^125
/// counted and clamped into it.
template <typename T>
Range exactRange(const T* v, std::int64_t begin, std::int64_t end, const MissingValues& missing) {
  Range acc;
  for (std::int64_t i = begin; i < end; ++i) {
    const double x = static_cast<double>(v[i]);
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(x)) {
        ++acc.nonFinite;
        continue;
      }
      if (std::abs(x) > kMaxFloatVoxel) {
        ++acc.clamped;
        acc.lo = std::min(acc.lo, std::clamp(x, -kMaxFloatVoxel, kMaxFloatVoxel));
        acc.hi = std::max(acc.hi, std::clamp(x, -kMaxFloatVoxel, kMaxFloatVoxel));
        continue;
      }
    } else {
      if (!missing.empty() && missing.contains(x)) {
        ++acc.nonFinite;
        continue;
      }
    }
    acc.lo = std::min(acc.lo, x);
    acc.hi = std::max(acc.hi, x);
  }
  return acc;
}

/// The same range, with the voxels' own comparisons (vectorised): exactly exactRange's when
/// nothing is left out or clamped. Integers without missing values always are; a float chunk
/// holding a NaN, an infinity or a magnitude beyond 2^125 is counted again by exactRange.
template <typename T>
Range fastRange(const T* v, std::int64_t begin, std::int64_t end, const MissingValues& missing) {
  if constexpr (std::is_integral_v<T>) {
    if (!missing.empty()) return exactRange(v, begin, end, missing);
    T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
    for (std::int64_t i = begin; i < end; ++i) {
      lo = v[i] < lo ? v[i] : lo;
      hi = v[i] > hi ? v[i] : hi;
    }
    Range r;
    if (end > begin) r.lo = lo, r.hi = hi;
    return r;
  } else {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    int unordered = 0;
#pragma omp simd reduction(min : lo) reduction(max : hi) reduction(| : unordered)
    for (std::int64_t i = begin; i < end; ++i) {
      const float x = v[i];
      lo = x < lo ? x : lo;
      hi = x > hi ? x : hi;
      unordered |= !(x == x);
    }
    const float m = static_cast<float>(kMaxFloatVoxel);
    if (unordered || lo < -m || hi > m) return exactRange(v, begin, end, missing);
    Range r;
    if (end > begin) r.lo = lo, r.hi = hi;
    return r;
  }
}

}  // namespace

void Volume::finalize(const MissingValues& missing) {
  const std::int64_t n = voxelCount();
  const auto isMissing = [&](double x) { return missing.contains(x); };
  Range r = dispatchVoxelType(type_, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    const T* v = as<T>();
    return tbb::parallel_reduce(
        tbb::blocked_range<std::int64_t>(0, n, kGrain), Range{},
        [&](const tbb::blocked_range<std::int64_t>& br, Range acc) {
          return join(acc, fastRange(v, br.begin(), br.end(), missing));
        },
        join);
  });
  if (r.clamped > 0) {
    // Differences of two voxels must stay finite in single precision (interpolation, gradients,
    // table lookups): magnitudes beyond 2^125 are clamped to it.
    float* v = as<float>();
    const float m = static_cast<float>(kMaxFloatVoxel);
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, n, kGrain),
                      [&](const tbb::blocked_range<std::int64_t>& br) {
                        for (std::int64_t i = br.begin(); i < br.end(); ++i)
                          if (std::isfinite(v[i])) v[i] = std::clamp(v[i], -m, m);
                      });
    notes_.push_back(format(r.clamped, " voxels beyond +-2^125 clamped to it"));
  }
  if (r.nonFinite > 0) {
    // docs/rendering-model.md, section 1: NaN/Inf voxels are replaced by the smallest finite value;
    // integer voxels marked missing likewise.
    const double fill = r.nonFinite == n ? 0.0 : r.lo;
    dispatchVoxelType(type_, [&](auto* tag) {
      using T = std::remove_pointer_t<decltype(tag)>;
      T* v = as<T>();
      const T f = static_cast<T>(fill);
      tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, n, kGrain),
                        [&](const tbb::blocked_range<std::int64_t>& br) {
                          for (std::int64_t i = br.begin(); i < br.end(); ++i) {
                            if constexpr (std::is_floating_point_v<T>) {
                              if (!std::isfinite(v[i])) v[i] = f;
                            } else {
                              if (isMissing(static_cast<double>(v[i]))) v[i] = f;
                            }
                          }
                        });
    });
    if (r.nonFinite == n) r.lo = r.hi = 0.0;
    if (type_ == VoxelType::Float32)
      notes_.push_back(
          format(r.nonFinite, " NaN or infinite voxels replaced by ", static_cast<float>(fill)));
    else
      notes_.push_back(format(r.nonFinite,
                              missing.hasValidRange()
                                  ? " missing (fill value or outside the valid range) voxels"
                                  : " missing (fill value) voxels",
                              " replaced by ", fill));
  }
  min_ = r.lo;
  max_ = r.hi;
  nonFinite_ = r.nonFinite;
}

Histogram Volume::histogram(int bins) const {
  return histogram(bins, min_, max_);
}

Histogram Volume::histogram(int bins, double lo, double hi) const {
  if (bins < 1) fail("histogram bins = ", bins, ", must be >= 1");
  Histogram h;
  h.lo = lo;
  h.hi = hi;
  const std::int64_t n = voxelCount();
  const double scale = hi > lo ? bins / (hi - lo) : 0.0;
  // (In double: a value far outside [lo, hi] must not overflow int.)
  auto binOf = [&](double x) {
    return static_cast<std::size_t>(std::clamp((x - lo) * scale, 0.0, double(bins - 1)));
  };
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  dispatchVoxelType(type_, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    const T* v = as<T>();
    if constexpr (std::is_integral_v<T>) {
      // Integers are counted per value, then each value's count goes to its bin: the same bins
      // as voxel by voxel, without a conversion and a clamp per voxel. Bytes count into four
      // tables in turn, so that runs of one value do not wait on one counter.
      constexpr std::size_t kValues = std::size_t{1} << (8 * sizeof(T));
      constexpr std::size_t kTables = sizeof(T) == 1 ? 4 : 1;
      constexpr std::int64_t kMin = std::numeric_limits<T>::min();
      tbb::combinable<std::vector<std::uint64_t>> local(
          [] { return std::vector<std::uint64_t>(kValues * kTables, 0); });
      tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, n, kGrain),
                        [&](const tbb::blocked_range<std::int64_t>& br) {
                          std::uint64_t* c = local.local().data();
                          std::int64_t i = br.begin();
                          for (; i + std::int64_t(kTables) <= br.end(); i += kTables)
                            for (std::size_t t = 0; t < kTables; ++t)
                              ++c[t * kValues + std::size_t(std::int64_t(v[i + t]) - kMin)];
                          for (; i < br.end(); ++i) ++c[std::size_t(std::int64_t(v[i]) - kMin)];
                        });
      local.combine_each([&](const std::vector<std::uint64_t>& c) {
        for (std::size_t x = 0; x < kValues; ++x) {
          std::uint64_t count = 0;
          for (std::size_t t = 0; t < kTables; ++t) count += c[t * kValues + x];
          if (count) h.counts[binOf(double(std::int64_t(x) + kMin))] += count;
        }
      });
    } else {
      tbb::combinable<std::vector<std::uint64_t>> local(
          [bins] { return std::vector<std::uint64_t>(static_cast<std::size_t>(bins), 0); });
      tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, n, kGrain),
                        [&](const tbb::blocked_range<std::int64_t>& br) {
                          auto& c = local.local();
                          for (std::int64_t i = br.begin(); i < br.end(); ++i)
                            c[binOf(static_cast<double>(v[i]))]++;
                        });
      local.combine_each([&](const std::vector<std::uint64_t>& c) {
        for (std::size_t i = 0; i < c.size(); ++i) h.counts[i] += c[i];
      });
    }
  });
  return h;
}

}  // namespace voxplore
