// The HDF5 reader's voxel spacing: the first of the attributes element_size_um, spacing and
// voxel_size on a dataset, else on its parent group, each 3 numbers in z, y, x order.
#include <cmath>
#include <optional>

#include "core/error.h"
#include "io/hdf5_internal.h"

namespace voxplore::hdf5detail {

namespace {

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

}  // namespace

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
  // (A char: GCC 12 warns falsely, -Wrestrict, when a literal is assigned here.)
  if (parent.empty()) parent = '/';
  Hid group(H5Oopen(file, parent.c_str(), H5P_DEFAULT), H5Oclose);
  if (!group.valid()) {
    H5Eclear2(H5E_DEFAULT);
    return {1, 1, 1};
  }
  if (auto s = fromObject(group.get(), parent)) return *s;
  return {1, 1, 1};
}

}  // namespace voxplore::hdf5detail
