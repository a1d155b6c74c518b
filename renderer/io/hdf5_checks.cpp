// The HDF5 reader's checks of a dataset's storage before anything is allocated or read: its
// shape against its maximum shape, its chunks, its filters and its stored size.
#include <filesystem>

#include "core/error.h"
#include "io/hdf5_internal.h"

namespace voxplore::hdf5detail {

/// Refuses a dataset of rank 3 or 4 whose shape exceeds its maximum shape, or whose chunks
/// exceed a fixed dimension: libhdf5 never writes either (H5Dcreate refuses such chunks), and
/// reading a damaged file that has them makes libhdf5 1.10 read past its own buffers (found by
/// fuzz_hdf5). Returns the chunk dimensions (all > 0), or zeros for a dataset that is not chunked.
ChunkShape checkShapeAndChunks(hid_t space, hid_t dcpl, const std::string& what) {
  hsize_t h[4] = {0, 0, 0, 0}, maxh[4] = {0, 0, 0, 0};
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank != 3 && rank != 4) fail(what, " has rank ", rank, ", must be 3 (or 4 with time first)");
  if (H5Sget_simple_extent_dims(space, h, maxh) != rank)
    fail(what, " has an unreadable shape", hdf5Detail());
  const auto shape = [&](const hsize_t* d) {
    std::string out;
    for (int a = 0; a < rank; ++a) out += format(a ? " x " : "", d[a]);
    return out;
  };
  for (int a = 0; a < rank; ++a)
    if (maxh[a] != H5S_UNLIMITED && h[a] > maxh[a])
      fail(what, " has shape ", shape(h), " beyond its maximum shape ", shape(maxh),
           " (damaged file)");
  ChunkShape out;
  if (H5Pget_layout(dcpl) != H5D_CHUNKED) return out;
  hsize_t chunk[4] = {0, 0, 0, 0};
  if (H5Pget_chunk(dcpl, rank, chunk) != rank)
    fail(what, " has unreadable chunk dimensions", hdf5Detail());
  for (int a = 0; a < rank; ++a)
    if (chunk[a] == 0 || (maxh[a] != H5S_UNLIMITED && chunk[a] > maxh[a]))
      fail(what, " has chunks of ", shape(chunk), " that do not fit its fixed shape ", shape(maxh),
           " (damaged file)");
  const hsize_t* zyx = chunk + (rank - 3);
  out.zyx = {zyx[0], zyx[1], zyx[2]};
  out.time = rank == 4 ? chunk[0] : 1;
  return out;
}

DatasetStorage checkStorage(hid_t ds, hid_t space, const std::string& path, std::uint64_t fileBytes,
                            const std::string& what) {
  DatasetStorage s;
  s.dcpl = Hid(H5Dget_create_plist(ds), H5Pclose);
  if (!s.dcpl.valid()) fail(what, " has unreadable storage properties", hdf5Detail());
  s.layout = H5Pget_layout(s.dcpl.get());
  const ChunkShape chunks = checkShapeAndChunks(space, s.dcpl.get(), what);
  s.chunk = chunks.zyx;
  s.timeChunk = chunks.time;
  for (const Filter& f : filtersOf(s.dcpl.get()))
    if (H5Zfilter_avail(f.id) <= 0)
      fail(what, " uses the ", f.name, " filter (id ", f.id,
           "), which this HDF5 library does not have");
  if (s.layout == H5D_CONTIGUOUS && H5Pget_external_count(s.dcpl.get()) <= 0) {
    const hsize_t stored = H5Dget_storage_size(ds);
    if (stored < fileBytes)
      fail(what, " stores ", stored, " bytes but its shape and type need ", fileBytes,
           " (truncated file, or the data were never written)");
    const haddr_t offset = H5Dget_offset(ds);
    std::error_code ec;
    const std::uint64_t fileSize = std::filesystem::file_size(path, ec);
    if (offset != HADDR_UNDEF && !ec && (offset > fileSize || fileSize - offset < fileBytes))
      fail(what, " needs bytes ", offset, " to ", offset + fileBytes, " but the file has only ",
           fileSize, " (truncated file)");
  }
  return s;
}

}  // namespace voxplore::hdf5detail
