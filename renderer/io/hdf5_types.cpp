// The HDF5 reader's vocabulary of what a dataset stores: its datatype (and the voxel type it is
// read as) and its filter pipeline, by name.
#include <string>

#include "core/error.h"
#include "io/hdf5_internal.h"

namespace voxplore::hdf5detail {

namespace {

const char* typeClassName(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER:
      return "integer";
    case H5T_FLOAT:
      return "float";
    case H5T_TIME:
      return "time";
    case H5T_STRING:
      return "string";
    case H5T_BITFIELD:
      return "bitfield";
    case H5T_OPAQUE:
      return "opaque";
    case H5T_COMPOUND:
      return "compound";
    case H5T_REFERENCE:
      return "reference";
    case H5T_ENUM:
      return "enum";
    case H5T_VLEN:
      return "variable-length";
    case H5T_ARRAY:
      return "array";
    default:
      break;
  }
  return "unknown";
}

std::string filterName(H5Z_filter_t id, const char* stored) {
  switch (id) {
    case H5Z_FILTER_DEFLATE:
      return "deflate";
    case H5Z_FILTER_SHUFFLE:
      return "shuffle";
    case H5Z_FILTER_FLETCHER32:
      return "fletcher32";
    case H5Z_FILTER_SZIP:
      return "szip";
    case H5Z_FILTER_NBIT:
      return "nbit";
    case H5Z_FILTER_SCALEOFFSET:
      return "scaleoffset";
    default:
      break;
  }
  if (stored && stored[0]) return stored;
  return format("filter ", id);
}

}  // namespace

TypeInfo describeType(hid_t type) {
  TypeInfo t;
  const H5T_class_t c = H5Tget_class(type);
  t.size = H5Tget_size(type);
  t.name = typeClassName(c);
  if (t.size == 0) return t;
  const std::string bits = std::to_string(t.size * 8);
  // Only standard layouts: HDF5's conversion of unusual bit layouts (a damaged file's, say)
  // has been seen to read uninitialised memory, giving different numbers on every read.
  if (c == H5T_INTEGER) {
    // N-bit integers (precision below the storage size) are fine; bits outside the storage
    // are not.
    const std::size_t precision = H5Tget_precision(type);
    const int offset = H5Tget_offset(type);
    if ((t.size != 1 && t.size != 2 && t.size != 4 && t.size != 8) || precision == 0 ||
        offset < 0 || precision + static_cast<std::size_t>(offset) > t.size * 8) {
      t.name = "integer (of an unsupported bit layout)";
      t.unsupportedLayout = true;
      return t;
    }
  }
  if (c == H5T_FLOAT) {
    // IEEE binary32/binary64 in either byte order, and binary16 (h5py's float16).
    std::size_t spos = 0, epos = 0, esize = 0, mpos = 0, msize = 0;
    const bool half = t.size == 2 &&
                      H5Tget_fields(type, &spos, &epos, &esize, &mpos, &msize) >= 0 && spos == 15 &&
                      epos == 10 && esize == 5 && mpos == 0 && msize == 10;
    if (!half && H5Tequal(type, H5T_IEEE_F32LE) <= 0 && H5Tequal(type, H5T_IEEE_F32BE) <= 0 &&
        H5Tequal(type, H5T_IEEE_F64LE) <= 0 && H5Tequal(type, H5T_IEEE_F64BE) <= 0) {
      t.name = "float (not IEEE binary16, 32 or 64)";
      t.unsupportedLayout = true;
      return t;
    }
  }
  if (c == H5T_INTEGER) {
    const bool isSigned = H5Tget_sign(type) == H5T_SGN_2;
    t.numeric = true;
    t.name = (isSigned ? "int" : "uint") + bits;
    if (t.size == 1) {
      t.target = isSigned ? VoxelType::Int16 : VoxelType::UInt8;
      t.converted = isSigned;
    } else if (t.size == 2) {
      t.target = isSigned ? VoxelType::Int16 : VoxelType::UInt16;
    } else {
      t.target = VoxelType::Float32;
      t.converted = true;
    }
  } else if (c == H5T_FLOAT) {
    t.numeric = true;
    t.name = "float" + bits;
    t.target = VoxelType::Float32;
    t.converted = t.size != 4;
  }
  return t;
}

hid_t memoryType(VoxelType type) {
  switch (type) {
    case VoxelType::UInt8:
      return H5T_NATIVE_UINT8;
    case VoxelType::Int16:
      return H5T_NATIVE_INT16;
    case VoxelType::UInt16:
      return H5T_NATIVE_UINT16;
    case VoxelType::Float32:
      break;
  }
  return H5T_NATIVE_FLOAT;
}

std::vector<Filter> filtersOf(hid_t dcpl) {
  std::vector<Filter> out;
  const int n = H5Pget_nfilters(dcpl);
  for (int i = 0; i < n; ++i) {
    unsigned flags = 0;
    std::size_t count = 0;
    unsigned config = 0;
    char name[128] = {};
    const H5Z_filter_t id = H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &count, nullptr,
                                           sizeof name, name, &config);
    if (id < 0) continue;
    name[sizeof name - 1] = '\0';
    out.push_back({id, filterName(id, name)});
  }
  return out;
}

std::string joinFilters(const std::vector<Filter>& filters) {
  std::string out;
  for (const Filter& f : filters) out += (out.empty() ? "" : "+") + f.name;
  return out;
}

}  // namespace voxplore::hdf5detail
