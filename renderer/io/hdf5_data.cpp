// The HDF5 reader's read of a dataset's voxels: checked before allocating, then read by
// hyperslabs of z-slices (or chunk by chunk when few chunks were written), in a forked child
// where isolateHdf5() says so.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "core/error.h"
#include "io/file_util.h"
#include "io/hdf5_internal.h"
#include "io/isolate.h"

namespace voxplore::hdf5detail {

namespace {

/// About this many bytes are read per hyperslab (a few z-slices).
constexpr std::uint64_t kSlabBytes = std::uint64_t{16} << 20;

/// A chunked dataset of which only a few chunks were ever written (the rest read as the fill
/// value) is read chunk by chunk: libhdf5 spends tens of microseconds on every chunk of a
/// whole-dataset read, written or not, so a sparse dataset of millions of small chunks would
/// take minutes. Returns false (nothing read) when most chunks are written, there are too
/// many to list one by one (H5Dget_chunk_info walks the index) or the dataset is 4D, leaving the
/// slab reader.
///
/// Either way, a chunk stored unfiltered must hold the whole chunk (chunk dimensions x the file
/// type's size; HDF5 stores edge chunks whole too): libhdf5 1.10 copies that many bytes out of a
/// shorter damaged chunk, past its own buffer (found by fuzz_hdf5), so such a file is refused.
bool readSparseChunks(hid_t ds, hid_t dcpl, hid_t space, const hsize_t (&h)[3],
                      const std::array<hsize_t, 3>& chunk, hsize_t timeChunk, bool fourD,
                      std::size_t fileTypeSize, hid_t memType, std::size_t memSize, Volume& volume,
                      const std::string& name, const std::string& dsPath,
                      const std::function<void(double)>& report) {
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
  const double chunkBytes = static_cast<double>(timeChunk) * static_cast<double>(chunk[0]) *
                            static_cast<double>(chunk[1]) * static_cast<double>(chunk[2]) *
                            static_cast<double>(fileTypeSize);
  const int filters = std::max(0, H5Pget_nfilters(dcpl));
  // A chunk's filter mask has bit i set where filter i was skipped for it.
  const unsigned allSkipped = filters >= 32 ? ~0u : (1u << filters) - 1;
  if (filters == 0) {
    const hsize_t stored = H5Dget_storage_size(ds);
    if (static_cast<double>(stored) < static_cast<double>(written) * chunkBytes)
      fail(name, ": dataset ", dsPath, " stores ", stored, " bytes for ", written,
           " unfiltered chunks of ", chunkBytes, " bytes each (damaged file)");
  }
  // (A 4D dataset's step is a slab of its chunks along time: the slab reader reads only those.)
  if (fourD || written > kMaxListed || static_cast<double>(written) * 2.0 >= total) return false;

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

/// Reads the dataset (the step `time` of a 4D one) into `volume` in slabs of `slabZ` whole
/// z-slices.
void readSlabs(hid_t ds, hid_t space, const hsize_t (&h)[3], std::optional<hsize_t> time,
               std::uint64_t slabZ, hid_t memType, std::size_t memSize, Volume& volume,
               const std::string& name, const std::string& dsPath,
               const std::function<void(double)>& report) {
  const std::uint64_t nz = h[0];
  const std::uint64_t sliceVoxels = static_cast<std::uint64_t>(h[1]) * h[2];
  for (std::uint64_t z0 = 0; z0 < nz; z0 += slabZ) {
    const std::uint64_t count = std::min(slabZ, nz - z0);
    const hsize_t extent[3] = {count, h[1], h[2]};
    // A 4D dataset's slab is one step thick; the memory space stays 3D (HDF5 matches the
    // selections by their number of elements).
    const hsize_t start4[4] = {time.value_or(0), z0, 0, 0};
    const hsize_t extent4[4] = {1, count, h[1], h[2]};
    const hsize_t start3[3] = {z0, 0, 0};
    if (H5Sselect_hyperslab(space, H5S_SELECT_SET, time ? start4 : start3, nullptr,
                            time ? extent4 : extent, nullptr) < 0)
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

/// The voxels of step `time` as the file's own pages, when the dataset is one contiguous run
/// in the file, stored as Voxplore keeps them (the native type of a voxel type: no conversion,
/// no byte swap): nothing for the library to decode. Otherwise (or with mapping off) nothing.
std::optional<Volume> mapContiguous(hid_t ds, hid_t fileType, const DatasetStorage& storage,
                                    const TypeInfo& t, const std::string& path, const Dims& dims,
                                    std::uint64_t stepOffset) {
  if (storage.layout != H5D_CONTIGUOUS || H5Pget_external_count(storage.dcpl.get()) > 0 ||
      t.converted || H5Tequal(fileType, memoryType(t.target)) <= 0)
    return std::nullopt;
  const haddr_t offset = H5Dget_offset(ds);
  H5Eclear2(H5E_DEFAULT);
  if (offset == HADDR_UNDEF) return std::nullopt;
  return Volume::mapFile(path, std::uint64_t(offset) + stepOffset, dims, t.target);
}

}  // namespace

/// Everything of readHdf5 except finalize(); the caller holds the HDF5 lock, which `report`
/// releases while the caller's progress runs. All handles are closed before returning, under
/// the lock.
Volume readLocked(const std::string& path, const std::string& dataset, std::size_t time,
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
  if (rank != 3 && rank != 4) fail(what, " has rank ", rank, ", must be 3 (or 4 with time first)");
  const bool fourD = rank == 4;
  hsize_t shape[4] = {1, 0, 0, 0};  // (time,) z, y, x
  if (H5Sget_simple_extent_dims(space.get(), fourD ? shape : shape + 1, nullptr) != rank)
    fail(what, " has an unreadable shape", hdf5Detail());
  const hsize_t h[3] = {shape[1], shape[2], shape[3]};  // one step's z, y, x
  for (hsize_t n : shape)
    if (n == 0 || n > static_cast<hsize_t>(std::numeric_limits<std::int64_t>::max()))
      fail(what, " has shape ", fourD ? format(shape[0], " x ") : std::string(), h[0], " x ", h[1],
           " x ", h[2], fourD ? " (time, z, y, x)" : " (z, y, x)", ", every size must be > 0");
  const hsize_t steps = shape[0];
  if (time >= steps) fail(name, ": ", timeStepRange(static_cast<std::size_t>(steps), time));
  const Dims dims{static_cast<std::int64_t>(h[2]), static_cast<std::int64_t>(h[1]),
                  static_cast<std::int64_t>(h[0])};
  const std::size_t memSize = voxelSize(t.target);
  checkedVolumeBytes(dims, memSize, what);
  const std::uint64_t stepBytes = checkedVolumeBytes(dims, t.size, what);
  // Every step is stored (the contiguous-size check wants them all); only one is allocated.
  if (steps > std::numeric_limits<std::uint64_t>::max() / stepBytes)
    fail(what, " has ", steps, " time steps of ", stepBytes, " bytes, more than a file can hold");
  const std::uint64_t fileBytes = stepBytes * steps;

  const DatasetStorage storage = checkStorage(ds.get(), space.get(), path, fileBytes, what);
  H5Eclear2(H5E_DEFAULT);

  const glm::dvec3 spacing = readSpacing(file.get(), ds.get(), dsPath, name);
  if (auto mapped = mapContiguous(ds.get(), type.get(), storage, t, path, dims, time * stepBytes)) {
    mapped->setSpacing(spacing);
    if (fourD) mapped->notes().push_back(format("time step ", time, " of ", steps, " read"));
    report(1.0);  // (and a cancel said now stops the load)
    return std::move(*mapped);
  }

  // Slabs of whole z-slices; for chunked data a multiple of the chunk depth so that every
  // chunk is decompressed by exactly one read.
  const std::uint64_t nz = h[0];
  const std::uint64_t sliceVoxels = static_cast<std::uint64_t>(h[1]) * h[2];
  const std::uint64_t sliceBytes = sliceVoxels * std::max<std::uint64_t>(memSize, t.size);
  std::uint64_t slabZ = std::max<std::uint64_t>(1, kSlabBytes / sliceBytes);
  if (storage.layout == H5D_CHUNKED)
    slabZ = (slabZ + storage.chunk[0] - 1) / storage.chunk[0] * storage.chunk[0];
  slabZ = std::min(slabZ, nz);

  const bool isolated = isolateHdf5();
  Volume volume(dims, t.target, spacing, {0, 0, 0},
                isolated ? Volume::Storage::Shared : Volume::Storage::Private);
  if (t.converted)
    volume.notes().push_back(format(t.name, " voxels converted to ", voxelTypeName(t.target)));
  if (fourD) volume.notes().push_back(format("time step ", time, " of ", steps, " read"));
  const hid_t memType = memoryType(t.target);
  // The voxels, through `post` (the caller's report, or the pipe to it from an isolated child).
  const auto readData = [&](const std::function<void(double)>& post) {
    if (storage.layout == H5D_CHUNKED &&
        readSparseChunks(ds.get(), storage.dcpl.get(), space.get(), h, storage.chunk,
                         storage.timeChunk, fourD, t.size, memType, memSize, volume, name, dsPath,
                         post))
      return;
    readSlabs(ds.get(), space.get(), h, fourD ? std::optional<hsize_t>(time) : std::nullopt, slabZ,
              memType, memSize, volume, name, dsPath, post);
  };
  // libhdf5 decodes the data of a damaged file with the same fragile code that walks its
  // metadata, so the read runs in a child too, straight into the volume's shared pages.
  IsolatedCall call = libraryCall(name, "the HDF5 library", "this file's data");
  // (A 4D dataset's chunks may span several steps: each read decodes them whole.)
  call.stallTimeout =
      dataStallTimeout(slabZ * sliceBytes * std::max<hsize_t>(1, storage.timeChunk));
  if (!isolated || !runIsolated([&](const PostProgress& post) { readData(post); }, report, call))
    readData(report);
  return volume;
}

}  // namespace voxplore::hdf5detail
