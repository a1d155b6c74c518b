// The HDF5 reader's walk of a file's metadata: listing its 3D and 4D numeric datasets, opening one
// by path and choosing the one to read.
#include <algorithm>
#include <limits>
#include <utility>

#include "core/error.h"
#include "io/hdf5_internal.h"

namespace voxplore::hdf5detail {

namespace {

herr_t collectHardLink(hid_t, const char* name, const H5L_info_t* info, void* data) {
  if (!info || info->type != H5L_TYPE_HARD) return 0;
  try {
    static_cast<std::vector<std::string>*>(data)->push_back(std::string("/") + name);
  } catch (...) {
    return -1;
  }
  return 0;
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

}  // namespace

/// Describes a dataset when it is numeric and 3D (z, y, x) or 4D (time, z, y, x).
std::optional<Hdf5DatasetInfo> describeDataset(hid_t dataset, const std::string& path) {
  Hid type(H5Dget_type(dataset), H5Tclose);
  Hid space(H5Dget_space(dataset), H5Sclose);
  Hid dcpl(H5Dget_create_plist(dataset), H5Pclose);
  if (!type.valid() || !space.valid() || !dcpl.valid()) return std::nullopt;
  const TypeInfo t = describeType(type.get());
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (!t.numeric || (rank != 3 && rank != 4)) return std::nullopt;
  hsize_t h[4] = {0, 0, 0, 0};
  if (H5Sget_simple_extent_dims(space.get(), h, nullptr) != rank) return std::nullopt;
  Hdf5DatasetInfo info;
  info.path = path;
  // (time, z, y, x) as NetCDF orders a 4D variable: the volume is the last three.
  const hsize_t* zyx = h + (rank - 3);
  for (int a = 0; a < 3; ++a)
    info.dims[a] = static_cast<std::int64_t>(
        std::min<hsize_t>(zyx[2 - a], std::numeric_limits<std::int64_t>::max()));
  info.rank = rank;
  if (rank == 4) info.timeSteps = static_cast<std::size_t>(h[0]);
  info.type = t.name;
  info.chunked = H5Pget_layout(dcpl.get()) == H5D_CHUNKED;
  info.compression = joinFilters(filtersOf(dcpl.get()));
  return info;
}

/// The file's 3D and 4D numeric datasets sorted by path; the caller holds the HDF5 lock.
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
         choices.empty() ? std::string() : " (volume datasets: " + choices + ")");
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

/// The dataset to read: the one named, else the file's only 3D or 4D dataset.
std::string chooseDataset(hid_t file, const std::string& dataset, const std::string& name) {
  std::string dsPath;
  if (dataset.empty()) {
    const std::vector<Hdf5DatasetInfo> all = collectDatasets(file, name);
    if (all.empty())
      fail(name, ": no 3D numeric dataset in the file (nor a 4D one: time, z, y, x)");
    if (all.size() > 1)
      fail(name, ": ", all.size(), " volume datasets, choose one of ", joinPaths(all));
    dsPath = all.front().path;
  } else {
    for (const std::string& part : pathComponents(dataset)) dsPath += "/" + part;
    // (A char: GCC 12 warns falsely, -Wrestrict, when a literal is assigned here.)
    if (dsPath.empty()) dsPath = '/';
  }
  return dsPath;
}

}  // namespace voxplore::hdf5detail
