// The HDF5 reader's checks of a dataset's storage before anything is allocated or read: its
// shape against its maximum shape, its chunks, its filters and its stored size.
#include <filesystem>

#include "core/error.h"
#include "io/hdf5_internal.h"

namespace voxplore::hdf5detail {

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

DatasetStorage checkStorage(hid_t ds, hid_t space, const std::string& path, std::uint64_t fileBytes,
                            const std::string& what) {
  DatasetStorage s;
  s.dcpl = Hid(H5Dget_create_plist(ds), H5Pclose);
  if (!s.dcpl.valid()) fail(what, " has unreadable storage properties", hdf5Detail());
  s.layout = H5Pget_layout(s.dcpl.get());
  s.chunk = checkShapeAndChunks(space, s.dcpl.get(), what);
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
