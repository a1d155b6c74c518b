// NetCDF files written with libnetcdf itself for the tests, the malformed corpus and the fuzz
// seeds: a small description (dimensions, variables with values and attributes) written in any
// of the formats. Holds the process-wide HDF5 lock while libnetcdf runs (hdf5Mutex()).
#pragma once

#include <netcdf.h>

#include <cstdint>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "io/hdf5_reader.h"

namespace voxplore::test {

struct NcAttr {
  NcAttr(std::string n, nc_type t, std::vector<double> v)
      : name(std::move(n)), type(t), values(std::move(v)) {}
  /// A text attribute.
  NcAttr(std::string n, std::string t) : name(std::move(n)), type(NC_CHAR), text(std::move(t)) {}
  std::string name;
  nc_type type = NC_DOUBLE;  ///< NC_CHAR for text
  std::vector<double> values;
  std::string text;
};

struct NcVarSpec {
  std::string name;
  nc_type type = NC_FLOAT;
  std::vector<std::string> dims;  ///< C order: slowest first
  std::vector<double> values;     ///< converted to `type` by libnetcdf (nc_put_var_double)
  std::vector<NcAttr> attrs;
  bool deflate = false;             ///< NetCDF-4 only
  std::vector<std::size_t> chunks;  ///< NetCDF-4 only: chunk sizes, empty: default
};

struct NcSpec {
  std::vector<std::pair<std::string, std::size_t>> dims;  ///< length 0: the unlimited dimension
  std::vector<NcVarSpec> vars;
  std::size_t records = 0;  ///< records written when a dimension is unlimited
};

/// Writes the spec with libnetcdf in `cmode` (NC_CLOBBER | NC_64BIT_OFFSET, NC_NETCDF4, ...).
inline void writeNetcdf(const std::string& path, const NcSpec& spec, int cmode) {
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  const auto check = [&](int status, const std::string& what) {
    if (status != NC_NOERR)
      throw std::runtime_error("test libnetcdf call failed: " + what + ": " + nc_strerror(status));
  };
  int nc = -1;
  check(nc_create(path.c_str(), cmode | NC_CLOBBER, &nc), "nc_create " + path);
  std::vector<std::pair<std::string, int>> dimIds;
  for (const auto& [name, len] : spec.dims) {
    int id = -1;
    check(nc_def_dim(nc, name.c_str(), len == 0 ? NC_UNLIMITED : len, &id), "dim " + name);
    dimIds.push_back({name, id});
  }
  std::vector<int> varIds;
  for (const NcVarSpec& v : spec.vars) {
    std::vector<int> ids;
    for (const std::string& d : v.dims)
      for (const auto& [name, id] : dimIds)
        if (name == d) ids.push_back(id);
    int id = -1;
    check(nc_def_var(nc, v.name.c_str(), v.type, static_cast<int>(ids.size()), ids.data(), &id),
          "var " + v.name);
    if (!v.chunks.empty())
      check(nc_def_var_chunking(nc, id, NC_CHUNKED, v.chunks.data()), "chunks");
    if (v.deflate) check(nc_def_var_deflate(nc, id, 1, 1, 4), "deflate");
    for (const NcAttr& a : v.attrs) {
      if (a.type == NC_CHAR)
        check(nc_put_att_text(nc, id, a.name.c_str(), a.text.size(), a.text.c_str()), a.name);
      else
        check(nc_put_att_double(nc, id, a.name.c_str(), a.type, a.values.size(), a.values.data()),
              a.name);
    }
    varIds.push_back(id);
  }
  check(nc_enddef(nc), "enddef");
  for (std::size_t i = 0; i < spec.vars.size(); ++i) {
    const NcVarSpec& v = spec.vars[i];
    if (v.values.empty()) continue;
    std::vector<std::size_t> start(v.dims.size(), 0), count;
    for (const std::string& d : v.dims)
      for (const auto& [name, len] : spec.dims)
        if (name == d) count.push_back(len == 0 ? spec.records : len);
    check(nc_put_vara_double(nc, varIds[i], start.data(), count.data(), v.values.data()),
          "put " + v.name);
  }
  check(nc_close(nc), "close");
}

/// x + 10 y + 100 z (+ 1000 t) over a (t,) z, y, x grid, C order.
inline std::vector<double> ncRamp(std::size_t nz, std::size_t ny, std::size_t nx,
                                  std::size_t nt = 1) {
  std::vector<double> v;
  for (std::size_t t = 0; t < nt; ++t)
    for (std::size_t z = 0; z < nz; ++z)
      for (std::size_t y = 0; y < ny; ++y)
        for (std::size_t x = 0; x < nx; ++x)
          v.push_back(static_cast<double>(x + 10 * y + 100 * z + 1000 * t));
  return v;
}

/// A small spec: dims z=3, y=4, x=5 and one variable `v` of `type` holding ncRamp % mod.
inline NcSpec ncSmall(nc_type type, double mod = 256.0) {
  NcSpec s;
  s.dims = {{"z", 3}, {"y", 4}, {"x", 5}};
  NcVarSpec v;
  v.name = "v";
  v.type = type;
  v.dims = {"z", "y", "x"};
  for (double x : ncRamp(3, 4, 5)) v.values.push_back(x - mod * static_cast<double>(int(x / mod)));
  s.vars.push_back(v);
  return s;
}

}  // namespace voxplore::test
