// The NetCDF reader's voxels: one time step read by slabs of whole z-slices (a multiple of the
// chunk depth for chunked NetCDF-4 variables, so each chunk is decompressed once), straight
// into the volume when its stored type is the volume's, else through a staging slab that is
// unpacked (scale_factor, add_offset) with missing voxels marked NaN in float volumes.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

#include "core/error.h"
#include "io/netcdf_internal.h"

namespace voxplore::netcdfdetail {

namespace {

/// About this many stored bytes are read per slab.
constexpr std::uint64_t kSlabBytes = std::uint64_t{16} << 20;

std::uint64_t sliceVoxels(const ReadPlan& p) {
  return static_cast<std::uint64_t>(p.dims[0]) * static_cast<std::uint64_t>(p.dims[1]);
}

/// Whether the stored values are the volume's voxels bit for bit.
bool direct(const ReadPlan& p) {
  if (p.packed) return false;
  switch (p.stored) {
    case NcScalar::UInt8:
      return p.target == VoxelType::UInt8;
    case NcScalar::Int16:
      return p.target == VoxelType::Int16;
    case NcScalar::UInt16:
      return p.target == VoxelType::UInt16;
    case NcScalar::Float32:
      return p.target == VoxelType::Float32;
    default:
      return false;
  }
}

/// Whole z-slices per slab.
std::uint64_t slabSlices(const ReadPlan& p) {
  const std::uint64_t sliceBytes = sliceVoxels(p) * scalarSize(p.stored);
  std::uint64_t z = std::max<std::uint64_t>(1, kSlabBytes / std::max<std::uint64_t>(1, sliceBytes));
  int storage = NC_CONTIGUOUS;
  std::size_t chunks[NC_MAX_VAR_DIMS] = {};
  int ndims = 0;
  if (nc_inq_varndims(p.var.group, p.var.var, &ndims) == NC_NOERR && ndims >= 3 &&
      ndims <= NC_MAX_VAR_DIMS &&
      nc_inq_var_chunking(p.var.group, p.var.var, &storage, chunks) == NC_NOERR &&
      storage == NC_CHUNKED) {
    const std::uint64_t depth = chunks[ndims - 3];
    if (depth > 1 && depth <= static_cast<std::uint64_t>(p.dims[2]))
      z = (z + depth - 1) / depth * depth;
  }
  return std::min<std::uint64_t>(z, static_cast<std::uint64_t>(p.dims[2]));
}

template <typename S>
bool isMissing(S raw, const MissingValues& missing) {
  return missing.contains(static_cast<double>(raw));
}

/// Unpacks n stored values of type S into voxels of type T.
template <typename S, typename T>
void unpack(const S* in, T* out, std::uint64_t n, const ReadPlan& p) {
  const bool anyMissing = !p.missingStored.empty();
  for (std::uint64_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(in[i]) * p.scale + p.offset;
    if constexpr (std::is_floating_point_v<T>) {
      out[i] = anyMissing && isMissing(in[i], p.missingStored)
                   ? std::numeric_limits<float>::quiet_NaN()
                   : toFloatVoxel(x);
    } else {
      out[i] = static_cast<T>(x);  // exact: targetType chose T for these integers
    }
  }
}

template <typename S>
void unpackAs(const std::uint8_t* in, std::uint8_t* out, std::uint64_t n, const ReadPlan& p) {
  const S* src = reinterpret_cast<const S*>(in);
  dispatchVoxelType(p.target, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    unpack(src, reinterpret_cast<T*>(out), n, p);
  });
}

void convert(const std::uint8_t* in, std::uint8_t* out, std::uint64_t n, const ReadPlan& p) {
  switch (p.stored) {
    case NcScalar::Int8:
      return unpackAs<std::int8_t>(in, out, n, p);
    case NcScalar::UInt8:
      return unpackAs<std::uint8_t>(in, out, n, p);
    case NcScalar::Int16:
      return unpackAs<std::int16_t>(in, out, n, p);
    case NcScalar::UInt16:
      return unpackAs<std::uint16_t>(in, out, n, p);
    case NcScalar::Int32:
      return unpackAs<std::int32_t>(in, out, n, p);
    case NcScalar::UInt32:
      return unpackAs<std::uint32_t>(in, out, n, p);
    case NcScalar::Int64:
      return unpackAs<std::int64_t>(in, out, n, p);
    case NcScalar::UInt64:
      return unpackAs<std::uint64_t>(in, out, n, p);
    case NcScalar::Float32:
      return unpackAs<float>(in, out, n, p);
    case NcScalar::Float64:
      return unpackAs<double>(in, out, n, p);
  }
}

}  // namespace

std::uint64_t stagingBytes(const ReadPlan& p) {
  if (direct(p)) return 0;
  return slabSlices(p) * sliceVoxels(p) * scalarSize(p.stored);
}

void readVoxels(const NcFile& f, const ReadPlan& p, Volume& volume,
                const std::function<void(double)>& report) {
  const std::uint64_t nz = static_cast<std::uint64_t>(p.dims[2]);
  const std::uint64_t slice = sliceVoxels(p);
  const std::uint64_t slabZ = slabSlices(p);
  const std::size_t memSize = voxelSize(p.target);
  const bool straight = direct(p);
  std::vector<std::uint8_t> staging(straight ? 0 : slabZ * slice * scalarSize(p.stored));
  for (std::uint64_t z0 = 0; z0 < nz; z0 += slabZ) {
    const std::uint64_t count = std::min(slabZ, nz - z0);
    std::size_t start[4] = {p.time, 0, 0, 0};
    std::size_t extent[4] = {1, 0, 0, 0};
    std::size_t* s = p.hasTime ? start + 1 : start;
    std::size_t* e = p.hasTime ? extent + 1 : extent;
    s[0] = z0;
    s[1] = s[2] = 0;
    e[0] = count;
    e[1] = static_cast<std::size_t>(p.dims[1]);
    e[2] = static_cast<std::size_t>(p.dims[0]);
    std::uint8_t* target = volume.data() + z0 * slice * memSize;
    std::uint8_t* buffer = straight ? target : staging.data();
    if (const int st = nc_get_vara(p.var.group, p.var.var, start, extent, buffer); st != NC_NOERR)
      fail(p.what, ": cannot read z-slices ", z0, " to ", z0 + count - 1, ncDetail(st));
    const std::uint64_t n = count * slice;
    if (!straight) {
      convert(buffer, target, n, p);
    } else if (p.target == VoxelType::Float32 && !p.missingStored.empty()) {
      float* v = reinterpret_cast<float*>(target);
      for (std::uint64_t i = 0; i < n; ++i)
        if (isMissing(v[i], p.missingStored)) v[i] = std::numeric_limits<float>::quiet_NaN();
    }
    report(static_cast<double>(z0 + count) / static_cast<double>(nz));
  }
  (void)f;
}

}  // namespace voxplore::netcdfdetail
