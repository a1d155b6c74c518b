// The NetCDF reader's open file and its variables: which of them are volumes, their listing,
// and the one a name picks.
#include <hdf5.h>
#include <netcdf.h>
#include <netcdf_mem.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "core/file_info.h"
#include "io/netcdf.h"
#include "io/netcdf_internal.h"

namespace voxplore::netcdfdetail {

namespace {

/// More variables or groups than this is not a volume file; refused rather than walked.
constexpr std::size_t kMaxVariables = 4096;
constexpr int kMaxGroupDepth = 16;

std::string varName(int group, int var) {
  char buf[NC_MAX_NAME + 1] = {};
  if (nc_inq_varname(group, var, buf) != NC_NOERR) return format("#", var);
  return buf;
}

void collect(const NcFile& f, int group, const std::string& prefix, int depth,
             std::vector<VarRef>& out) {
  if (depth > kMaxGroupDepth) fail(f.name(), ": groups nest deeper than ", kMaxGroupDepth);
  int nvars = 0;
  if (const int s = nc_inq_nvars(group, &nvars); s != NC_NOERR || nvars < 0)
    fail(f.name(), ": cannot list the variables", ncDetail(s));
  for (int i = 0; i < nvars; ++i) {
    if (out.size() >= kMaxVariables)
      fail(f.name(), ": holds more than ", kMaxVariables, " variables");
    out.push_back({group, i, prefix + varName(group, i)});
  }
  int ngroups = 0;
  if (nc_inq_grps(group, &ngroups, nullptr) != NC_NOERR || ngroups <= 0) return;
  if (static_cast<std::size_t>(ngroups) > kMaxVariables)
    fail(f.name(), ": holds more than ", kMaxVariables, " groups");
  std::vector<int> ids(static_cast<std::size_t>(ngroups));
  if (const int s = nc_inq_grps(group, &ngroups, ids.data()); s != NC_NOERR)
    fail(f.name(), ": cannot list the groups", ncDetail(s));
  for (int g : ids) {
    char buf[NC_MAX_NAME + 1] = {};
    if (nc_inq_grpname(g, buf) != NC_NOERR) continue;
    collect(f, g, prefix + buf + "/", depth + 1, out);
  }
}

bool isNumeric(nc_type t) {
  switch (t) {
    case NC_BYTE:
    case NC_UBYTE:
    case NC_SHORT:
    case NC_USHORT:
    case NC_INT:
    case NC_UINT:
    case NC_INT64:
    case NC_UINT64:
    case NC_FLOAT:
    case NC_DOUBLE:
      return true;
    default:
      return false;
  }
}

const char* ncTypeName(nc_type t) {
  switch (t) {
    case NC_BYTE:
      return "int8";
    case NC_UBYTE:
      return "uint8";
    case NC_SHORT:
      return "int16";
    case NC_USHORT:
      return "uint16";
    case NC_INT:
      return "int32";
    case NC_UINT:
      return "uint32";
    case NC_INT64:
      return "int64";
    case NC_UINT64:
      return "uint64";
    case NC_FLOAT:
      return "float32";
    case NC_DOUBLE:
      return "float64";
    case NC_CHAR:
      return "char";
    case NC_STRING:
      return "string";
    default:
      return "user-defined";
  }
}

/// Whether a buffer starts as a classic-format file does ("CDF" and version 1, 2 or 5).
bool hasClassicMagic(const void* data, std::size_t size) {
  const auto* b = static_cast<const unsigned char*>(data);
  return size >= 4 && std::memcmp(b, "CDF", 3) == 0 && (b[3] == 1 || b[3] == 2 || b[3] == 5);
}

/// The identifiers of every HDF5 object open in the process.
std::vector<hid_t> openHdf5Objects() {
  const ssize_t n = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  std::vector<hid_t> ids(n > 0 ? static_cast<std::size_t>(n) : 0);
  if (n > 0)
    ids.resize(static_cast<std::size_t>(
        std::max<ssize_t>(0, H5Fget_obj_ids(H5F_OBJ_ALL, H5F_OBJ_ALL, ids.size(), ids.data()))));
  return ids;
}

/// Closes the HDF5 objects open now that were not open `before`: libnetcdf 4.9 leaves a damaged
/// NetCDF-4 file's HDF5 file (and its descriptor) open when it fails to open it, and no one else
/// holds their identifiers. The caller holds hdf5Mutex, so no other thread opened them.
void closeLeftOpen(const std::vector<hid_t>& before) {
  for (hid_t id : openHdf5Objects()) {
    if (std::find(before.begin(), before.end(), id) != before.end()) continue;
    switch (H5Iget_type(id)) {
      case H5I_FILE:
        H5Fclose(id);
        break;
      case H5I_GROUP:
        H5Gclose(id);
        break;
      case H5I_DATASET:
        H5Dclose(id);
        break;
      case H5I_DATATYPE:
        H5Tclose(id);
        break;
      case H5I_ATTR:
        H5Aclose(id);
        break;
      default:
        break;
    }
  }
}

}  // namespace

std::string ncDetail(int status) {
  return format(" (libnetcdf: ", nc_strerror(status), ")");
}

NcFile::NcFile(const std::string& path, const std::string& name, const void* memory,
               std::size_t size)
    : path_(path), memory_(memory), name_(name) {
  // libhdf5 under NetCDF-4 would print its error stack for every attribute libnetcdf looks for
  // and does not find.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::vector<hid_t> openBefore = openHdf5Objects();
  int status = NC_NOERR;
  if (memory) {
    size_ = size;
    if (hasClassicMagic(memory, size)) checkClassicHeader(*this);
    // (libnetcdf does not write to a buffer opened NC_NOWRITE.)
    status = nc_open_mem(name.c_str(), NC_NOWRITE, size, const_cast<void*>(memory), &id_);
  } else {
    size_ = fileSize(path);
    if (isClassicNetcdfFile(path)) checkClassicHeader(*this);
    // An absolute path: libnetcdf reads a name with a scheme ("http://") as a remote URL.
    const std::string absolute = std::filesystem::absolute(path).string();
    status = nc_open(absolute.c_str(), NC_NOWRITE, &id_);
  }
  if (status != NC_NOERR) {
    id_ = -1;
    closeLeftOpen(openBefore);
    if (status == NC_ENOTNC || status == NC_EHDFERR)
      fail(name, ": not a NetCDF file libnetcdf can read", ncDetail(status));
    fail(name, ": libnetcdf cannot open this file", ncDetail(status));
  }
  int fmt = 0, mode = 0;
  if (nc_inq_format_extended(id_, &fmt, &mode) == NC_NOERR) classic_ = fmt == NC_FORMATX_NC3;
}

NcFile::~NcFile() {
  if (id_ >= 0) nc_close(id_);
}

std::vector<VarRef> allVariables(const NcFile& f) {
  std::vector<VarRef> out;
  collect(f, f.id(), "", 0, out);
  return out;
}

VarShape varShape(const NcFile& f, const VarRef& v) {
  VarShape s;
  int ndims = 0;
  if (const int st = nc_inq_var(v.group, v.var, nullptr, &s.type, &ndims, nullptr, nullptr);
      st != NC_NOERR || ndims < 0 || ndims > NC_MAX_VAR_DIMS)
    fail(f.name(), ": variable ", v.name, " cannot be read", ncDetail(st));
  s.dimIds.resize(static_cast<std::size_t>(ndims));
  if (ndims > 0) {
    if (const int st = nc_inq_vardimid(v.group, v.var, s.dimIds.data()); st != NC_NOERR)
      fail(f.name(), ": variable ", v.name, " has unreadable dimensions", ncDetail(st));
  }
  for (int d : s.dimIds) {
    char buf[NC_MAX_NAME + 1] = {};
    std::size_t len = 0;
    if (const int st = nc_inq_dim(v.group, d, buf, &len); st != NC_NOERR)
      fail(f.name(), ": variable ", v.name, " has an unreadable dimension", ncDetail(st));
    s.lengths.push_back(len);
    s.dimNames.push_back(buf);
  }
  return s;
}

bool isVolumeVariable(const VarShape& s) {
  return isNumeric(s.type) && (s.dimIds.size() == 3 || s.dimIds.size() == 4);
}

NetcdfVariableInfo describeVariable(const NcFile& f, const VarRef& v, const VarShape& s) {
  (void)f;
  NetcdfVariableInfo info;
  info.name = v.name;
  const std::size_t n = s.lengths.size();
  for (std::size_t a = 0; a < 3; ++a)
    info.dims[a] = static_cast<std::int64_t>(std::min<std::size_t>(
        s.lengths[n - 1 - a], static_cast<std::size_t>(std::numeric_limits<std::int64_t>::max())));
  if (n == 4) info.timeSteps = s.lengths[0];
  for (std::size_t i = 0; i < n; ++i) info.dimensions += (i ? ", " : "") + s.dimNames[i];
  info.type = ncTypeName(s.type);
  nc_type at = NC_NAT;
  std::size_t len = 0;
  info.packed = nc_inq_att(v.group, v.var, "scale_factor", &at, &len) == NC_NOERR ||
                nc_inq_att(v.group, v.var, "add_offset", &at, &len) == NC_NOERR;
  int shuffle = 0, deflate = 0, level = 0;
  if (!f.classic() && nc_inq_var_deflate(v.group, v.var, &shuffle, &deflate, &level) == NC_NOERR)
    info.compressed = deflate != 0;
  return info;
}

VarRef chooseVariable(const NcFile& f, const std::string& name) {
  const std::vector<VarRef> vars = allVariables(f);
  std::vector<std::string> volumes;
  for (const VarRef& v : vars) {
    const VarShape s = varShape(f, v);
    if (!name.empty() && v.name == name) {
      if (!isNumeric(s.type))
        fail(f.name(), ": variable ", name, " holds ", ncTypeName(s.type),
             " values, must be numeric");
      if (!isVolumeVariable(s))
        fail(f.name(), ": variable ", name, " has ", s.dimIds.size(),
             " dimensions, must have 3 (z, y, x) or 4 (time, z, y, x)");
      return v;
    }
    if (isVolumeVariable(s)) volumes.push_back(v.name);
  }
  std::string list;
  for (std::size_t i = 0; i < volumes.size(); ++i) list += (i ? ", " : "") + volumes[i];
  if (!name.empty())
    fail(f.name(), ": has no variable ", name,
         volumes.empty() ? std::string(" (and no 3D or 4D numeric variable)")
                         : " (its volume variables: " + list + ")");
  if (volumes.empty())
    fail(f.name(), ": has no 3D or 4D numeric variable (a volume needs z, y and x dimensions)");
  if (volumes.size() > 1)
    fail(f.name(), ": holds ", volumes.size(), " volume variables (", list,
         "); choose one with --dataset");
  for (const VarRef& v : vars)
    if (v.name == volumes[0]) return v;
  fail(f.name(), ": variable ", volumes[0], " disappeared");
}

}  // namespace voxplore::netcdfdetail
