// The NetCDF reader's geometry: coordinate variables (1D, named as their dimension) of the z, y
// and x dimensions give the origin and spacing; a descending one is flipped into place, an
// uneven one gives its mean step with a note, an unusable one is ignored with a note.
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "io/netcdf_internal.h"

namespace voxplore::netcdfdetail {

namespace {

/// Steps may differ by this fraction of the mean step and still count as even: coordinates
/// written in float32 carry rounding of about 1e-7 of their magnitude.
constexpr double kEvenTolerance = 1e-4;
/// Longer coordinate variables are not read (their values would need more than 128 MB).
constexpr std::size_t kMaxCoordinates = std::size_t{1} << 24;

/// The coordinate variable of dimension `dim`, looked up in the variable's group and then its
/// ancestors, as NetCDF-4 scopes dimensions; nullopt when there is none.
std::optional<VarRef> findCoordinate(int group, const std::string& dim) {
  for (int g = group, depth = 0; depth < 32; ++depth) {
    int id = -1;
    if (nc_inq_varid(g, dim.c_str(), &id) == NC_NOERR) return VarRef{g, id, dim};
    int parent = -1;
    if (nc_inq_grp_parent(g, &parent) != NC_NOERR) break;
    g = parent;
  }
  return std::nullopt;
}

/// Sets spacing[a], origin[a] and flip[a] from the coordinate values, or a note why not.
void fromValues(const std::vector<double>& c, int a, const std::string& dim, ReadPlan& p) {
  const std::string what = format("coordinate variable ", dim);
  for (double x : c)
    if (!std::isfinite(x)) {
      p.notes.push_back(
          format(what, " holds a value that is not finite; spacing 1 used along ", "xyz"[a]));
      return;
    }
  p.origin[a] = c[0];
  if (c.size() < 2) return;
  double lo = c[1] - c[0], hi = lo;
  for (std::size_t i = 1; i < c.size(); ++i) {
    const double d = c[i] - c[i - 1];
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  if (!(lo > 0 || hi < 0)) {
    p.origin[a] = 0.0;
    p.notes.push_back(format(what, " is not strictly monotonic (steps from ", lo, " to ", hi,
                             "); spacing 1 and origin 0 used along ", "xyz"[a]));
    return;
  }
  const double mean = (c.back() - c.front()) / static_cast<double>(c.size() - 1);
  const double step = std::abs(mean);
  if (!(step >= 1e-30 && step <= 1e30)) {
    p.origin[a] = 0.0;
    p.notes.push_back(format(what, " has a step of ", step,
                             ", outside 1e-30 to 1e30; spacing 1 and origin 0 used along ",
                             "xyz"[a]));
    return;
  }
  if (hi - lo > kEvenTolerance * step)
    p.notes.push_back(format("warning: ", what, " is not evenly spaced (steps from ", lo, " to ",
                             hi, "); its mean step ", step, " is used along ", "xyz"[a]));
  p.spacing[a] = step;
  if (mean < 0) p.flip[static_cast<std::size_t>(a)] = true;  // descending: flipped into place
}

}  // namespace

void readCoordinates(const NcFile& f, const VarRef& v, const std::array<std::string, 3>& zyx,
                     const std::array<std::size_t, 3>& lengths, ReadPlan& plan) {
  (void)f;
  for (int a = 0; a < 3; ++a) {
    const std::string& dim = zyx[static_cast<std::size_t>(2 - a)];
    const std::size_t n = lengths[static_cast<std::size_t>(2 - a)];
    const std::optional<VarRef> c = findCoordinate(v.group, dim);
    if (!c || (c->group == v.group && c->var == v.var)) continue;
    nc_type t = NC_NAT;
    int ndims = 0;
    if (nc_inq_var(c->group, c->var, nullptr, &t, &ndims, nullptr, nullptr) != NC_NOERR) continue;
    std::size_t len = 0;
    int dimId = -1;
    const bool oneDim = ndims == 1 && nc_inq_vardimid(c->group, c->var, &dimId) == NC_NOERR &&
                        nc_inq_dimlen(c->group, dimId, &len) == NC_NOERR;
    if (!oneDim || len != n) {
      plan.notes.push_back(format("coordinate variable ", dim, " is not 1D of length ", n,
                                  "; spacing 1 used along ", "xyz"[a]));
      continue;
    }
    if (t == NC_CHAR || t == NC_STRING || t < NC_BYTE || t > NC_UINT64) {
      plan.notes.push_back(
          format("coordinate variable ", dim, " is not numeric; spacing 1 used along ", "xyz"[a]));
      continue;
    }
    if (n > kMaxCoordinates) {
      plan.notes.push_back(format("coordinate variable ", dim, " has more than ", kMaxCoordinates,
                                  " values, not read; spacing 1 used along ", "xyz"[a]));
      continue;
    }
    std::vector<double> values(n);
    if (const int s = nc_get_var_double(c->group, c->var, values.data());
        s != NC_NOERR && s != NC_ERANGE) {
      plan.notes.push_back(format("coordinate variable ", dim, " cannot be read", ncDetail(s),
                                  "; spacing 1 used along ", "xyz"[a]));
      continue;
    }
    fromValues(values, a, dim, plan);
  }
}

}  // namespace voxplore::netcdfdetail
