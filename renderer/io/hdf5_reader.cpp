#include "io/hdf5_reader.h"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <utility>

#include "core/error.h"
#include "io/isolate.h"

namespace voxplore {

std::mutex& hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
}

namespace {

/// About this many bytes are read per hyperslab (a few z-slices).
constexpr std::uint64_t kSlabBytes = std::uint64_t{16} << 20;

std::string baseName(const std::string& path) {
  std::string name = std::filesystem::path(path).filename().string();
  return name.empty() ? path : name;
}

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

/// The HDF5 error stack of the failure just reported.
struct Hdf5Failure {
  std::string description;  ///< the most specific non-empty description
  bool truncated = false;   ///< some entry says the file is truncated
};

herr_t noteFailure(unsigned, const H5E_error2_t* error, void* data) {
  auto* out = static_cast<Hdf5Failure*>(data);
  if (!error) return 0;
  if (error->min_num == H5E_TRUNCATED) out->truncated = true;
  if (out->description.empty() && error->desc && error->desc[0]) {
    try {
      out->description = error->desc;
    } catch (...) {
      return -1;
    }
  }
  return 0;
}

/// Reads and clears the HDF5 error stack.
Hdf5Failure hdf5Failure() {
  Hdf5Failure failure;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, noteFailure, &failure);
  H5Eclear2(H5E_DEFAULT);
  return failure;
}

/// " (most specific HDF5 error description)" for the failure just reported, or "".
std::string hdf5Detail() {
  const std::string d = hdf5Failure().description;
  return d.empty() ? std::string() : " (" + d + ")";
}

/// Turns off HDF5's printing of its error stack; the callers report errors themselves.
void silenceHdf5() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

enum class Signature { Unreadable, Absent, Present };

/// Looks for the HDF5 signature at 0, 512, 1024, 2048, ... (the possible superblock offsets).
Signature findSignature(const std::string& path, std::string* why) {
  static constexpr unsigned char kMagic[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (why) *why = "is a directory";
    return Signature::Unreadable;
  }
  errno = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) {
    if (why) *why = errno ? std::strerror(errno) : "cannot open";
    return Signature::Unreadable;
  }
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) return Signature::Absent;
  for (std::uint64_t offset = 0; offset + sizeof kMagic <= size;
       offset = offset == 0 ? 512 : offset * 2) {
    unsigned char buffer[sizeof kMagic];
    if (std::fseek(f.get(), static_cast<long>(offset), SEEK_SET) != 0) break;
    if (std::fread(buffer, 1, sizeof buffer, f.get()) != sizeof buffer) break;
    if (std::memcmp(buffer, kMagic, sizeof kMagic) == 0) return Signature::Present;
    if (offset > (std::uint64_t{1} << 40)) break;
  }
  return Signature::Absent;
}

/// Opens the file read-only; the caller holds the HDF5 lock.
Hid openFile(const std::string& path, const std::string& name) {
  std::string why;
  switch (findSignature(path, &why)) {
    case Signature::Unreadable:
      fail(name, ": cannot open the file (", why, ")");
    case Signature::Absent:
      fail(name, ": not an HDF5 file");
    case Signature::Present:
      break;
  }
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid()) fail(name, ": cannot set up HDF5 file access", hdf5Detail());
#if H5_VERSION_GE(1, 10, 7)
  // Keep HDF5's file locking but do not fail on file systems without locks (NFS etc.).
  H5Pset_file_locking(fapl.get(), true, true);
#endif
  Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!file.valid()) {
    const Hdf5Failure failure = hdf5Failure();
    if (failure.truncated) {
      std::error_code ec;
      const std::uintmax_t size = std::filesystem::file_size(path, ec);
      fail(name, ": the HDF5 file is truncated (", ec ? 0 : size,
           " bytes on disk, fewer than its superblock records)");
    }
    fail(name, ": cannot open the HDF5 file",
         failure.description.empty() ? std::string() : " (" + failure.description + ")");
  }
  return file;
}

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

/// How a file datatype is read.
struct TypeInfo {
  bool numeric = false;
  std::string name;  ///< "int32", "float64", ... or the class name when not numeric
  std::size_t size = 0;
  VoxelType target = VoxelType::UInt8;
  bool converted = false;
  bool unsupportedLayout = false;  ///< a number type whose bit layout is refused
};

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

/// Filters of a dataset creation property list, in pipeline order.
struct Filter {
  H5Z_filter_t id;
  std::string name;
};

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

/// Describes a dataset when it is 3D and numeric.
std::optional<Hdf5DatasetInfo> describeDataset(hid_t dataset, const std::string& path) {
  Hid type(H5Dget_type(dataset), H5Tclose);
  Hid space(H5Dget_space(dataset), H5Sclose);
  Hid dcpl(H5Dget_create_plist(dataset), H5Pclose);
  if (!type.valid() || !space.valid() || !dcpl.valid()) return std::nullopt;
  const TypeInfo t = describeType(type.get());
  if (!t.numeric || H5Sget_simple_extent_ndims(space.get()) != 3) return std::nullopt;
  hsize_t h[3] = {0, 0, 0};
  if (H5Sget_simple_extent_dims(space.get(), h, nullptr) != 3) return std::nullopt;
  Hdf5DatasetInfo info;
  info.path = path;
  for (int a = 0; a < 3; ++a)
    info.dims[a] = static_cast<std::int64_t>(
        std::min<hsize_t>(h[2 - a], std::numeric_limits<std::int64_t>::max()));
  info.type = t.name;
  info.chunked = H5Pget_layout(dcpl.get()) == H5D_CHUNKED;
  info.compression = joinFilters(filtersOf(dcpl.get()));
  return info;
}

herr_t collectHardLink(hid_t, const char* name, const H5L_info_t* info, void* data) {
  if (!info || info->type != H5L_TYPE_HARD) return 0;
  try {
    static_cast<std::vector<std::string>*>(data)->push_back(std::string("/") + name);
  } catch (...) {
    return -1;
  }
  return 0;
}

/// The file's 3D numeric datasets sorted by path; the caller holds the HDF5 lock.
std::vector<Hdf5DatasetInfo> collectDatasets(hid_t file, const std::string& name) {
  std::vector<std::string> links;
  if (H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collectHardLink, &links) < 0)
    fail(name, ": cannot list the datasets of the HDF5 file", hdf5Detail());
  std::vector<Hdf5DatasetInfo> out;
  for (const std::string& link : links) {
    Hid object(H5Oopen(file, link.c_str(), H5P_DEFAULT), H5Oclose);
    if (!object.valid()) {
      H5Eclear2(H5E_DEFAULT);
      continue;
    }
    if (H5Iget_type(object.get()) != H5I_DATASET) continue;
    if (auto info = describeDataset(object.get(), link)) out.push_back(std::move(*info));
  }
  H5Eclear2(H5E_DEFAULT);
  std::sort(out.begin(), out.end(),
            [](const Hdf5DatasetInfo& a, const Hdf5DatasetInfo& b) { return a.path < b.path; });
  return out;
}

std::string joinPaths(const std::vector<Hdf5DatasetInfo>& datasets) {
  std::string out;
  for (const auto& d : datasets) out += (out.empty() ? "" : ", ") + d.path;
  return out;
}

/// Splits "a//b/" into {"a", "b"}.
std::vector<std::string> pathComponents(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    if (end > start) parts.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

/// Opens the dataset at `path` (already normalised to "/a/b"); the caller holds the lock.
Hid openDataset(hid_t file, const std::string& path, const std::string& name) {
  const std::vector<std::string> parts = pathComponents(path);
  if (parts.empty()) fail(name, ": / is the root group, not a dataset");
  auto notFound = [&]() {
    std::string choices;
    try {
      choices = joinPaths(collectDatasets(file, name));
    } catch (const Error&) {
    }
    fail(name, ": no dataset ", path, " in the file",
         choices.empty() ? std::string() : " (3D datasets: " + choices + ")");
  };
  std::string prefix;
  for (const std::string& part : parts) {
    prefix += "/" + part;
    // H5Lexists fails (< 0) when an earlier component is not a group: also "not found".
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      notFound();
    }
  }
  Hid object(H5Oopen(file, path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!object.valid()) fail(name, ": cannot open dataset ", path, hdf5Detail());
  const H5I_type_t kind = H5Iget_type(object.get());
  if (kind == H5I_GROUP) fail(name, ": ", path, " is a group, not a dataset");
  if (kind != H5I_DATASET) fail(name, ": ", path, " is not a dataset");
  return object;
}

/// Reads a spacing attribute (3 numbers, z y x) of the object at `objectPath`.
glm::dvec3 readSpacingAttribute(hid_t object, const char* attribute, const std::string& objectPath,
                                const std::string& name) {
  const std::string what = format(name, ": attribute ", attribute, " of ", objectPath);
  Hid attr(H5Aopen(object, attribute, H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) fail(what, " cannot be opened", hdf5Detail());
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  if (!type.valid() || !space.valid()) fail(what, " cannot be read", hdf5Detail());
  const TypeInfo t = describeType(type.get());
  if (!t.numeric) fail(what, " has ", t.name, " type, must be 3 numbers (z, y, x)");
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count != 3) fail(what, " has ", count, " values, must be 3 (z, y, x)");
  double v[3] = {0, 0, 0};
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, v) < 0) fail(what, " cannot be read", hdf5Detail());
  for (double x : v)
    if (!std::isfinite(x) || x <= 0)
      fail(what, " = (", v[0], ", ", v[1], ", ", v[2],
           ") (z, y, x), every value must be finite and > 0");
  return {v[2], v[1], v[0]};
}

/// Spacing from the dataset's attributes, else its parent group's, else 1.
glm::dvec3 readSpacing(hid_t file, hid_t dataset, const std::string& path,
                       const std::string& name) {
  static constexpr const char* kNames[] = {"element_size_um", "spacing", "voxel_size"};
  auto fromObject = [&](hid_t object, const std::string& objectPath) -> std::optional<glm::dvec3> {
    for (const char* attribute : kNames) {
      const htri_t exists = H5Aexists(object, attribute);
      if (exists < 0)
        fail(name, ": cannot look up attribute ", attribute, " of ", objectPath, hdf5Detail());
      if (exists > 0) return readSpacingAttribute(object, attribute, objectPath, name);
    }
    return std::nullopt;
  };
  if (auto s = fromObject(dataset, path)) return *s;
  std::string parent = path.substr(0, path.find_last_of('/'));
  if (parent.empty()) parent = "/";
  Hid group(H5Oopen(file, parent.c_str(), H5P_DEFAULT), H5Oclose);
  if (!group.valid()) {
    H5Eclear2(H5E_DEFAULT);
    return {1, 1, 1};
  }
  if (auto s = fromObject(group.get(), parent)) return *s;
  return {1, 1, 1};
}

/// The dataset to read: the one named, else the file's only 3D dataset.
std::string chooseDataset(hid_t file, const std::string& dataset, const std::string& name) {
  std::string dsPath;
  if (dataset.empty()) {
    const std::vector<Hdf5DatasetInfo> all = collectDatasets(file, name);
    if (all.empty()) fail(name, ": no 3D numeric dataset in the file");
    if (all.size() > 1)
      fail(name, ": ", all.size(), " 3D datasets, choose one of ", joinPaths(all));
    dsPath = all.front().path;
  } else {
    for (const std::string& part : pathComponents(dataset)) dsPath += "/" + part;
    if (dsPath.empty()) dsPath = "/";
  }
  return dsPath;
}

/// Re-acquires a lock when leaving a scope, also when unwinding.
struct Relock {
  std::unique_lock<std::mutex>& lock;
  ~Relock() { lock.lock(); }
};

/// Refuses a rank-3 dataset whose shape exceeds its maximum shape, or whose chunks exceed a
/// fixed dimension: libhdf5 never writes either (H5Dcreate refuses such chunks), and reading a
/// damaged file that has them makes libhdf5 1.10 read past its own buffers (found by fuzz_hdf5).
/// Returns the chunk dimensions (z, y, x; all > 0), or zeros for a dataset that is not chunked.
std::array<hsize_t, 3> checkShapeAndChunks(hid_t space, hid_t dcpl, const std::string& what) {
  hsize_t h[3] = {0, 0, 0}, maxh[3] = {0, 0, 0};
  if (H5Sget_simple_extent_dims(space, h, maxh) != 3)
    fail(what, " has an unreadable shape", hdf5Detail());
  for (int a = 0; a < 3; ++a)
    if (maxh[a] != H5S_UNLIMITED && h[a] > maxh[a])
      fail(what, " has shape ", h[0], " x ", h[1], " x ", h[2], " beyond its maximum shape ",
           maxh[0], " x ", maxh[1], " x ", maxh[2], " (damaged file)");
  std::array<hsize_t, 3> chunk{0, 0, 0};
  if (H5Pget_layout(dcpl) != H5D_CHUNKED) return chunk;
  if (H5Pget_chunk(dcpl, 3, chunk.data()) != 3)
    fail(what, " has unreadable chunk dimensions", hdf5Detail());
  for (int a = 0; a < 3; ++a)
    if (chunk[a] == 0 || (maxh[a] != H5S_UNLIMITED && chunk[a] > maxh[a]))
      fail(what, " has chunks of ", chunk[0], " x ", chunk[1], " x ", chunk[2],
           " that do not fit its fixed shape ", maxh[0], " x ", maxh[1], " x ", maxh[2],
           " (damaged file)");
  return chunk;
}

/// A chunked dataset of which only a few chunks were ever written (the rest read as the fill
/// value) is read chunk by chunk: libhdf5 spends tens of microseconds on every chunk of a
/// whole-dataset read, written or not, so a sparse dataset of millions of small chunks would
/// take minutes. Returns false (nothing read) when most chunks are written or there are too
/// many to list one by one (H5Dget_chunk_info walks the index), leaving the slab reader.
///
/// Either way, a chunk stored unfiltered must hold the whole chunk (chunk dimensions x the file
/// type's size; HDF5 stores edge chunks whole too): libhdf5 1.10 copies that many bytes out of a
/// shorter damaged chunk, past its own buffer (found by fuzz_hdf5), so such a file is refused.
bool readSparseChunks(hid_t ds, hid_t dcpl, hid_t space, const hsize_t (&h)[3],
                      const std::array<hsize_t, 3>& chunk, std::size_t fileTypeSize, hid_t memType,
                      std::size_t memSize, Volume& volume, const std::string& name,
                      const std::string& dsPath, const std::function<void(double)>& report) {
  constexpr hsize_t kMaxListed = 4096;
  double total = 1.0;
  for (int a = 0; a < 3; ++a) total *= std::ceil(static_cast<double>(h[a]) / chunk[a]);
  hsize_t written = 0;
  // (libhdf5 1.10 lists every written chunk whatever the selection; select all for later ones.)
  if (H5Sselect_all(space) < 0 || H5Dget_num_chunks(ds, space, &written) < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  // (In doubles: an extendible dataset's chunks may exceed its shape, and a damaged file's
  // dimensions anything; the products are exact below 2^53.)
  const double chunkBytes = static_cast<double>(chunk[0]) * static_cast<double>(chunk[1]) *
                            static_cast<double>(chunk[2]) * static_cast<double>(fileTypeSize);
  const int filters = std::max(0, H5Pget_nfilters(dcpl));
  // A chunk's filter mask has bit i set where filter i was skipped for it.
  const unsigned allSkipped = filters >= 32 ? ~0u : (1u << filters) - 1;
  if (filters == 0) {
    const hsize_t stored = H5Dget_storage_size(ds);
    if (static_cast<double>(stored) < static_cast<double>(written) * chunkBytes)
      fail(name, ": dataset ", dsPath, " stores ", stored, " bytes for ", written,
           " unfiltered chunks of ", chunkBytes, " bytes each (damaged file)");
  }
  if (written > kMaxListed || static_cast<double>(written) * 2.0 >= total) return false;

  // Unwritten chunks read as the dataset's fill value (0 when none is defined).
  H5D_fill_value_t defined = H5D_FILL_VALUE_UNDEFINED;
  std::array<std::uint8_t, 16> fill{};
  if (H5Pfill_value_defined(dcpl, &defined) >= 0 && defined != H5D_FILL_VALUE_UNDEFINED &&
      H5Pget_fill_value(dcpl, memType, fill.data()) < 0)
    fill.fill(0);
  H5Eclear2(H5E_DEFAULT);
  // (The volume starts zeroed.)
  if (std::any_of(fill.begin(), fill.begin() + memSize, [](std::uint8_t b) { return b != 0; })) {
    std::uint8_t* out = volume.data();
    for (std::int64_t i = 0, n = volume.voxelCount(); i < n; ++i, out += memSize)
      std::memcpy(out, fill.data(), memSize);
  }

  Hid memSpace(H5Screate_simple(3, h, nullptr), H5Sclose);
  if (!memSpace.valid()) fail(name, ": cannot set up reading dataset ", dsPath, hdf5Detail());
  for (hsize_t i = 0; i < written; ++i) {
    hsize_t offset[3] = {0, 0, 0};
    unsigned mask = 0;
    haddr_t addr = 0;
    hsize_t bytes = 0;
    if (H5Sselect_all(space) < 0 ||
        H5Dget_chunk_info(ds, space, i, offset, &mask, &addr, &bytes) < 0)
      fail(name, ": cannot locate chunk ", i, " of dataset ", dsPath, hdf5Detail());
    if ((mask & allSkipped) == allSkipped && static_cast<double>(bytes) < chunkBytes)
      fail(name, ": chunk ", i, " of dataset ", dsPath, " stores ", bytes, " bytes, less than the ",
           chunkBytes, " of a whole unfiltered chunk (damaged file)");
    hsize_t extent[3];
    for (int a = 0; a < 3; ++a) {
      if (offset[a] >= h[a])
        fail(name, ": chunk ", i, " of dataset ", dsPath, " lies outside its shape");
      extent[a] = std::min(chunk[a], h[a] - offset[a]);
    }
    if (H5Sselect_hyperslab(space, H5S_SELECT_SET, offset, nullptr, extent, nullptr) < 0 ||
        H5Sselect_hyperslab(memSpace.get(), H5S_SELECT_SET, offset, nullptr, extent, nullptr) < 0)
      fail(name, ": cannot select chunk ", i, " of dataset ", dsPath, hdf5Detail());
    if (H5Dread(ds, memType, memSpace.get(), space, H5P_DEFAULT, volume.data()) < 0)
      fail(name, ": cannot read chunk ", i, " of dataset ", dsPath, hdf5Detail());
    report(static_cast<double>(i + 1) / static_cast<double>(written));
  }
  if (written == 0) report(1.0);
  return true;
}

/// Whether libhdf5 runs in forked children (isolate.h). Fuzzing (tests/fuzz/run_fuzzers.sh)
/// wants its faults in-process, where libFuzzer sees them; a fork of an ASan process per input
/// also made fuzzing 50x slower.
bool isolateHdf5() {
  static const bool inProcess = std::getenv("VOXPLORE_HDF5_IN_PROCESS") != nullptr;
  return !inProcess;
}

/// Reads the dataset into `volume` in slabs of `slabZ` whole z-slices.
void readSlabs(hid_t ds, hid_t space, const hsize_t (&h)[3], std::uint64_t slabZ, hid_t memType,
               std::size_t memSize, Volume& volume, const std::string& name,
               const std::string& dsPath, const std::function<void(double)>& report) {
  const std::uint64_t nz = h[0];
  const std::uint64_t sliceVoxels = static_cast<std::uint64_t>(h[1]) * h[2];
  for (std::uint64_t z0 = 0; z0 < nz; z0 += slabZ) {
    const std::uint64_t count = std::min(slabZ, nz - z0);
    const hsize_t start[3] = {z0, 0, 0};
    const hsize_t extent[3] = {count, h[1], h[2]};
    if (H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, extent, nullptr) < 0)
      fail(name, ": cannot select z-slices ", z0, " to ", z0 + count - 1, " of dataset ", dsPath,
           hdf5Detail());
    Hid memSpace(H5Screate_simple(3, extent, nullptr), H5Sclose);
    if (!memSpace.valid()) fail(name, ": cannot set up reading dataset ", dsPath, hdf5Detail());
    std::uint8_t* target = volume.data() + z0 * sliceVoxels * memSize;
    if (H5Dread(ds, memType, memSpace.get(), space, H5P_DEFAULT, target) < 0)
      fail(name, ": cannot read z-slices ", z0, " to ", z0 + count - 1, " of dataset ", dsPath,
           hdf5Detail());
    report(static_cast<double>(z0 + count) / static_cast<double>(nz));
  }
}

/// The least time a read between two progress posts may take before the child counts as hung:
/// the default stall timeout, or 4 MB a second for a larger slab (chunks as deep as the volume
/// make one read of it all).
std::chrono::milliseconds dataStallTimeout(std::uint64_t bytesPerPost) {
  constexpr std::uint64_t kSlowestBytesPerSecond = std::uint64_t{4} << 20;
  const auto bySize = std::chrono::seconds(bytesPerPost / kSlowestBytesPerSecond);
  return std::max<std::chrono::milliseconds>(kDefaultStallTimeout, bySize);
}

/// Everything of readHdf5 except finalize(); the caller holds the HDF5 lock, which `report`
/// releases while the caller's progress runs. All handles are closed before returning, under
/// the lock.
Volume readLocked(const std::string& path, const std::string& dataset,
                  const std::function<void(double)>& report) {
  const std::string name = baseName(path);
  Hid file = openFile(path, name);
  const std::string dsPath = chooseDataset(file.get(), dataset, name);
  Hid ds = openDataset(file.get(), dsPath, name);
  const std::string what = format(name, ": dataset ", dsPath);

  Hid type(H5Dget_type(ds.get()), H5Tclose);
  if (!type.valid()) fail(what, " has an unreadable datatype", hdf5Detail());
  const TypeInfo t = describeType(type.get());
  if (!t.numeric && t.unsupportedLayout)
    fail(what, " has ", t.name,
         " voxels, which Voxplore cannot read (it reads integers and IEEE floats)");
  if (!t.numeric) fail(what, " has ", t.name, " voxels, must be numeric (integer or float)");

  Hid space(H5Dget_space(ds.get()), H5Sclose);
  if (!space.valid()) fail(what, " has an unreadable dataspace", hdf5Detail());
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail(what, " has an unreadable dataspace", hdf5Detail());
  if (rank != 3) fail(what, " has rank ", rank, ", must be 3");
  hsize_t h[3] = {0, 0, 0};
  if (H5Sget_simple_extent_dims(space.get(), h, nullptr) != 3)
    fail(what, " has an unreadable shape", hdf5Detail());
  for (hsize_t n : h)
    if (n == 0 || n > static_cast<hsize_t>(std::numeric_limits<std::int64_t>::max()))
      fail(what, " has shape ", h[0], " x ", h[1], " x ", h[2],
           " (z, y, x), every size must be > 0");
  const Dims dims{static_cast<std::int64_t>(h[2]), static_cast<std::int64_t>(h[1]),
                  static_cast<std::int64_t>(h[0])};
  const std::size_t memSize = voxelSize(t.target);
  checkedVolumeBytes(dims, memSize, what);
  const std::uint64_t fileBytes = checkedVolumeBytes(dims, t.size, what);

  Hid dcpl(H5Dget_create_plist(ds.get()), H5Pclose);
  if (!dcpl.valid()) fail(what, " has unreadable storage properties", hdf5Detail());
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  const std::array<hsize_t, 3> chunk = checkShapeAndChunks(space.get(), dcpl.get(), what);
  for (const Filter& f : filtersOf(dcpl.get()))
    if (H5Zfilter_avail(f.id) <= 0)
      fail(what, " uses the ", f.name, " filter (id ", f.id,
           "), which this HDF5 library does not have");
  if (layout == H5D_CONTIGUOUS && H5Pget_external_count(dcpl.get()) <= 0) {
    const hsize_t stored = H5Dget_storage_size(ds.get());
    if (stored < fileBytes)
      fail(what, " stores ", stored, " bytes but its shape and type need ", fileBytes,
           " (truncated file, or the data were never written)");
    const haddr_t offset = H5Dget_offset(ds.get());
    std::error_code ec;
    const std::uint64_t fileSize = std::filesystem::file_size(path, ec);
    if (offset != HADDR_UNDEF && !ec && (offset > fileSize || fileSize - offset < fileBytes))
      fail(what, " needs bytes ", offset, " to ", offset + fileBytes, " but the file has only ",
           fileSize, " (truncated file)");
  }
  H5Eclear2(H5E_DEFAULT);

  const glm::dvec3 spacing = readSpacing(file.get(), ds.get(), dsPath, name);

  // Slabs of whole z-slices; for chunked data a multiple of the chunk depth so that every
  // chunk is decompressed by exactly one read.
  const std::uint64_t nz = h[0];
  const std::uint64_t sliceVoxels = static_cast<std::uint64_t>(h[1]) * h[2];
  const std::uint64_t sliceBytes = sliceVoxels * std::max<std::uint64_t>(memSize, t.size);
  std::uint64_t slabZ = std::max<std::uint64_t>(1, kSlabBytes / sliceBytes);
  if (layout == H5D_CHUNKED) slabZ = (slabZ + chunk[0] - 1) / chunk[0] * chunk[0];
  slabZ = std::min(slabZ, nz);

  const bool isolated = isolateHdf5();
  Volume volume(dims, t.target, spacing, {0, 0, 0},
                isolated ? Volume::Storage::Shared : Volume::Storage::Private);
  if (t.converted)
    volume.notes().push_back(format(t.name, " voxels converted to ", voxelTypeName(t.target)));
  const hid_t memType = memoryType(t.target);
  // The voxels, through `post` (the caller's report, or the pipe to it from an isolated child).
  const auto readData = [&](const std::function<void(double)>& post) {
    if (layout == H5D_CHUNKED &&
        readSparseChunks(ds.get(), dcpl.get(), space.get(), h, chunk, t.size, memType, memSize,
                         volume, name, dsPath, post))
      return;
    readSlabs(ds.get(), space.get(), h, slabZ, memType, memSize, volume, name, dsPath, post);
  };
  // libhdf5 decodes the data of a damaged file with the same fragile code that walks its
  // metadata, so the read runs in a child too, straight into the volume's shared pages.
  IsolatedCall call;
  call.crashed = format(name, ": the HDF5 library crashed reading this file's data");
  call.failed = format(name, ": the HDF5 library failed reading this file's data");
  call.stalled = format(name, ": the HDF5 library stopped responding reading this file's data");
  call.stallTimeout = dataStallTimeout(slabZ * sliceBytes);
  if (!isolated || !runIsolated([&](const PostProgress& post) { readData(post); }, report, call))
    readData(report);
  return volume;
}

/// Debian 12's libhdf5 (1.10.8) can crash the process on damaged metadata (a NULL read inside
/// H5Lvisit, found by fuzz_hdf5). So before the process itself walks a file's metadata, a forked
/// child walks it the same way — every dataset, its type, shape, filters and spacing attributes —
/// and a child killed by a signal turns into one sentence (runIsolated). The caller holds
/// hdf5Mutex, so no other thread is inside HDF5 when the child is forked, and the child
/// (single-threaded) never locks it. Files that passed are remembered by path, size and
/// modification time.
void checkMetadataInChild(const std::string& path, const std::string& name,
                          const std::function<void(double)>& report = {}) {
  if (!isolateHdf5()) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto time = fs::last_write_time(path, ec);
  const std::string key = format(path, "|", size, "|", time.time_since_epoch().count());
  static std::set<std::string> passed;
  if (!ec && passed.count(key)) return;
  // Each step posts (fraction 0: the voxels are still to come), so that only a step that
  // hangs inside libhdf5 counts as a stall.
  const auto walk = [&](const PostProgress& post) {
    try {
      silenceHdf5();
      Hid file = openFile(path, name);
      post(0.0);
      const auto datasets = collectDatasets(file.get(), name);
      post(0.0);
      for (std::size_t i = 0; i < datasets.size() && i < 64; ++i) {
        Hid ds = openDataset(file.get(), datasets[i].path, name);
        Hid type(H5Dget_type(ds.get()), H5Tclose);
        if (type.valid()) describeType(type.get());
        readSpacing(file.get(), ds.get(), datasets[i].path, name);
        post(0.0);
      }
    } catch (...) {
      // Errors are the process's own walk to report; only a fault matters here.
    }
  };
  IsolatedCall call;
  call.crashed = format(name, ": the HDF5 library crashed reading this file's metadata");
  call.failed = format(name, ": the HDF5 library failed reading this file's metadata");
  call.stalled = format(name, ": the HDF5 library stopped responding reading this file's metadata");
  if (!runIsolated(walk, report, call)) return;  // cannot isolate: read in-process as before
  if (!ec) passed.insert(key);
}

}  // namespace

bool isHdf5File(const std::string& path) {
  try {
    return findSignature(path, nullptr) == Signature::Present;
  } catch (...) {
    return false;
  }
}

std::vector<Hdf5DatasetInfo> listHdf5Datasets(const std::string& path) {
  const std::string name = baseName(path);
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  checkMetadataInChild(path, name);
  silenceHdf5();
  Hid file = openFile(path, name);
  return collectDatasets(file.get(), name);
}

VolumeHeader probeHdf5(const std::string& path, const std::string& dataset) {
  const std::string name = baseName(path);
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  checkMetadataInChild(path, name);
  silenceHdf5();
  Hid file = openFile(path, name);
  const std::string dsPath = chooseDataset(file.get(), dataset, name);
  Hid ds = openDataset(file.get(), dsPath, name);
  const std::optional<Hdf5DatasetInfo> info = describeDataset(ds.get(), dsPath);
  if (!info) fail(name, ": dataset ", dsPath, " is not a 3D numeric dataset");
  {
    Hid space(H5Dget_space(ds.get()), H5Sclose);
    Hid dcpl(H5Dget_create_plist(ds.get()), H5Pclose);
    if (!space.valid() || !dcpl.valid())
      fail(name, ": dataset ", dsPath, " has unreadable storage", hdf5Detail());
    checkShapeAndChunks(space.get(), dcpl.get(),
                        format(name, ": dataset ", dsPath));  // as readHdf5 does
  }
  Hid type(H5Dget_type(ds.get()), H5Tclose);
  if (!type.valid()) fail(name, ": dataset ", dsPath, " has an unreadable datatype", hdf5Detail());
  VolumeHeader h;
  h.format = "HDF5";
  h.dims = info->dims;
  h.fileType = info->type;
  h.storedAs = describeType(type.get()).target;
  h.spacing = readSpacing(file.get(), ds.get(), dsPath, name);
  h.compressed = !info->compression.empty();
  checkedVolumeBytes(h.dims, voxelSize(h.storedAs), name);  // refused as readHdf5 refuses it
  return h;
}

Volume readHdf5(const std::string& path, const std::string& dataset, const Progress& progress) {
  Volume volume;
  {
    std::unique_lock<std::mutex> lock(hdf5Mutex());
    // The caller's progress runs without the HDF5 lock (it may take long, or take locks of its
    // own); returning false cancels.
    const auto report = [&](double fraction) {
      if (!progress) return;
      bool keepGoing = true;
      {
        lock.unlock();
        Relock relock{lock};
        keepGoing = progress(fraction);
      }
      if (!keepGoing) fail("loading cancelled");
    };
    checkMetadataInChild(path, baseName(path), report);
    silenceHdf5();
    volume = readLocked(path, dataset, report);
  }
  volume.finalize();
  volume.source = path;
  return volume;
}

}  // namespace voxplore
