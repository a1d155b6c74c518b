// The NetCDF reader's plan for one variable: its stored type (with _Unsigned), packing
// (scale_factor, add_offset) and the storage it allows, missing values (_FillValue,
// missing_value, valid_range, valid_min, valid_max), the time step, and the sizes checked before
// anything is allocated.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/parse.h"
#include "io/netcdf_internal.h"
#include "io/volume_ops.h"

namespace voxplore::netcdfdetail {

namespace {

/// A missing_value may list several values; more than this is not a list of markers.
constexpr std::size_t kMaxMissingValues = 16;

NcScalar scalarOf(nc_type t, bool isUnsigned) {
  switch (t) {
    case NC_BYTE:
      return isUnsigned ? NcScalar::UInt8 : NcScalar::Int8;
    case NC_UBYTE:
      return NcScalar::UInt8;
    case NC_SHORT:
      return isUnsigned ? NcScalar::UInt16 : NcScalar::Int16;
    case NC_USHORT:
      return NcScalar::UInt16;
    case NC_INT:
      return isUnsigned ? NcScalar::UInt32 : NcScalar::Int32;
    case NC_UINT:
      return NcScalar::UInt32;
    case NC_INT64:
      return isUnsigned ? NcScalar::UInt64 : NcScalar::Int64;
    case NC_UINT64:
      return NcScalar::UInt64;
    case NC_FLOAT:
      return NcScalar::Float32;
    default:
      return NcScalar::Float64;
  }
}

bool isInteger(NcScalar t) {
  return t != NcScalar::Float32 && t != NcScalar::Float64;
}

/// The range of an integer type's values.
std::pair<double, double> integerRange(NcScalar t) {
  switch (t) {
    case NcScalar::Int8:
      return {-128.0, 127.0};
    case NcScalar::UInt8:
      return {0.0, 255.0};
    case NcScalar::Int16:
      return {-32768.0, 32767.0};
    case NcScalar::UInt16:
      return {0.0, 65535.0};
    case NcScalar::Int32:
      return {-2147483648.0, 2147483647.0};
    case NcScalar::UInt32:
      return {0.0, 4294967295.0};
    case NcScalar::Int64:
      return {-0x1p63, 0x1p63};
    default:
      return {0.0, 0x1p64};
  }
}

/// A text attribute (NC_CHAR), or nullopt when absent or not text.
std::optional<std::string> textAttribute(const VarRef& v, const char* name) {
  nc_type t = NC_NAT;
  std::size_t len = 0;
  if (nc_inq_att(v.group, v.var, name, &t, &len) != NC_NOERR || t != NC_CHAR || len > 64)
    return std::nullopt;
  std::string s(len, '\0');
  if (len > 0 && nc_get_att_text(v.group, v.var, name, s.data()) != NC_NOERR) return std::nullopt;
  return trimSpace(std::string(s.c_str()));
}

bool isNumericAttribute(nc_type t) {
  return t >= NC_BYTE && t <= NC_UINT64 && t != NC_CHAR && t != NC_STRING;
}

/// A numeric attribute's values, nullopt when absent; anything else is an Error naming it.
std::optional<std::vector<double>> numericAttribute(const ReadPlan& p, const char* name,
                                                    std::size_t maxValues, bool allowNaN,
                                                    std::size_t minValues = 1) {
  nc_type t = NC_NAT;
  std::size_t len = 0;
  const int s = nc_inq_att(p.var.group, p.var.var, name, &t, &len);
  if (s == NC_ENOTATT) return std::nullopt;
  if (s != NC_NOERR) fail(p.what, ": attribute ", name, " cannot be read", ncDetail(s));
  if (!isNumericAttribute(t))
    fail(p.what, ": attribute ", name, " is ", t == NC_CHAR ? "text" : "not a number",
         ", must be numeric");
  if (len < std::max<std::size_t>(1, minValues) || len > maxValues)
    fail(p.what, ": attribute ", name, " holds ", len, len == 1 ? " value" : " values",
         ", must hold ",
         maxValues == 1           ? std::string("one")
         : minValues == maxValues ? format(maxValues)
                                  : format("1 to ", maxValues));
  std::vector<double> values(len);
  if (const int st = nc_get_att_double(p.var.group, p.var.var, name, values.data());
      st != NC_NOERR && st != NC_ERANGE)
    fail(p.what, ": attribute ", name, " cannot be read", ncDetail(st));
  for (double x : values)
    if (!(std::isfinite(x) || (allowNaN && std::isnan(x))))
      fail(p.what, ": attribute ", name, " = ", x, ", must be finite");
  return values;
}

/// A negative attribute value of an unsigned (or _Unsigned) variable, as the unsigned value of
/// the same bits.
double asUnsigned(double x, NcScalar t) {
  const bool isUnsigned = t == NcScalar::UInt8 || t == NcScalar::UInt16 || t == NcScalar::UInt32 ||
                          t == NcScalar::UInt64;
  if (x >= 0 || !isUnsigned) return x;
  const double bits = static_cast<double>(scalarSize(t) * 8);
  return x + std::exp2(bits);
}

bool isIntegral(double x) {
  return std::isfinite(x) && std::floor(x) == x && std::abs(x) < 0x1p53;
}

/// The storage the unpacked values allow: an integer type when they are integers in its range.
VoxelType targetType(NcScalar stored, double scale, double offset) {
  if (!isInteger(stored) || !isIntegral(scale) || !isIntegral(offset)) return VoxelType::Float32;
  const auto [lo, hi] = integerRange(stored);
  const double a = lo * scale + offset, b = hi * scale + offset;
  const double mn = std::min(a, b), mx = std::max(a, b);
  if (mn >= 0 && mx <= 255) return VoxelType::UInt8;
  if (mn >= -32768 && mx <= 32767) return VoxelType::Int16;
  if (mn >= 0 && mx <= 65535) return VoxelType::UInt16;
  return VoxelType::Float32;
}

void readPacking(ReadPlan& p) {
  const auto scale = numericAttribute(p, "scale_factor", 1, false);
  const auto offset = numericAttribute(p, "add_offset", 1, false);
  if (scale) {
    if ((*scale)[0] == 0.0) fail(p.what, ": attribute scale_factor = 0, must not be 0");
    p.scale = (*scale)[0];
  }
  if (offset) p.offset = (*offset)[0];
  p.packed = p.scale != 1.0 || p.offset != 0.0;
  p.target = targetType(p.stored, p.scale, p.offset);
  const bool sameKind = isInteger(p.stored) == (p.target != VoxelType::Float32);
  if (p.packed)
    p.notes.push_back(format("packed ", scalarName(p.stored), " voxels unpacked (scale_factor ",
                             p.scale, ", add_offset ", p.offset, ") to ", voxelTypeName(p.target)));
  else if (!sameKind || scalarSize(p.stored) != voxelSize(p.target) || p.stored == NcScalar::Int8)
    p.notes.push_back(
        format(scalarName(p.stored), " voxels converted to ", voxelTypeName(p.target)));
}

void readMissing(ReadPlan& p) {
  const std::pair<const char*, std::size_t> attributes[] = {{"_FillValue", 1},
                                                            {"missing_value", kMaxMissingValues}};
  for (const auto& [name, most] : attributes) {
    const auto values = numericAttribute(p, name, most, true);
    if (!values) continue;
    for (double x : *values) {
      x = asUnsigned(x, p.stored);
      std::vector<double>& listed = p.missingStored.values;
      if (!std::isnan(x) && std::find(listed.begin(), listed.end(), x) == listed.end())
        listed.push_back(x);
    }
  }
}

/// valid_range, or valid_min and valid_max, in stored units as the NetCDF conventions define
/// them: stored values outside are missing, as _FillValue ones are.
void readValidRange(ReadPlan& p) {
  MissingValues& m = p.missingStored;
  if (const auto range = numericAttribute(p, "valid_range", 2, false, 2)) {
    m.validMin = asUnsigned((*range)[0], p.stored);
    m.validMax = asUnsigned((*range)[1], p.stored);
    if (m.validMin > m.validMax)
      fail(p.what, ": attribute valid_range = ", (*range)[0], " ", (*range)[1],
           ", its minimum must not be above its maximum");
    return;
  }
  const auto lo = numericAttribute(p, "valid_min", 1, false);
  const auto hi = numericAttribute(p, "valid_max", 1, false);
  if (lo) m.validMin = asUnsigned((*lo)[0], p.stored);
  if (hi) m.validMax = asUnsigned((*hi)[0], p.stored);
  if (m.validMin > m.validMax)
    fail(p.what, ": attributes valid_min = ", (*lo)[0], " and valid_max = ", (*hi)[0],
         ", the minimum must not be above the maximum");
}

}  // namespace

std::size_t scalarSize(NcScalar t) {
  switch (t) {
    case NcScalar::Int8:
    case NcScalar::UInt8:
      return 1;
    case NcScalar::Int16:
    case NcScalar::UInt16:
      return 2;
    case NcScalar::Int32:
    case NcScalar::UInt32:
    case NcScalar::Float32:
      return 4;
    default:
      return 8;
  }
}

const char* scalarName(NcScalar t) {
  static const char* names[] = {"int8",   "uint8", "int16",  "uint16",  "int32",
                                "uint32", "int64", "uint64", "float32", "float64"};
  return names[static_cast<int>(t)];
}

ReadPlan makePlan(const NcFile& f, const std::string& variable, std::optional<std::size_t> time) {
  ReadPlan p;
  p.var = chooseVariable(f, variable);
  p.what = format(f.name(), ": variable ", p.var.name);
  const VarShape s = varShape(f, p.var);
  const std::optional<std::string> uns = textAttribute(p.var, "_Unsigned");
  p.stored = scalarOf(s.type, uns && asciiLower(*uns) == "true");

  const std::size_t n = s.lengths.size();
  for (std::size_t i = 0; i < n; ++i)
    if (s.lengths[i] == 0)
      fail(p.what, ": dimension ", s.dimNames[i], " has length 0, must be > 0");
  p.hasTime = n == 4;
  if (p.hasTime) p.timeSteps = s.lengths[0];
  if (time) {
    if (!p.hasTime && *time != 0)
      fail(p.what, " has no time dimension, so it has no time step ", *time);
    if (*time >= p.timeSteps)
      fail(p.what, ": time step ", *time, " does not exist (", s.dimNames[0], " has ", p.timeSteps,
           " steps, 0 to ", p.timeSteps - 1, ")");
    p.time = *time;
  }
  // C order, last dimension fastest: (z, y, x) is x-fastest as it stands.
  for (std::size_t a = 0; a < 3; ++a) {
    const std::size_t len = s.lengths[n - 1 - a];
    if (len > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
      fail(p.what, ": dimension ", s.dimNames[n - 1 - a], " has length ", len, ", too large");
    p.dims[a] = static_cast<std::int64_t>(len);
  }
  readPacking(p);
  readMissing(p);
  readValidRange(p);
  const std::uint64_t volumeBytes = checkedVolumeBytes(p.dims, voxelSize(p.target), p.what);
  const std::uint64_t storedBytes = checkedVolumeBytes(p.dims, scalarSize(p.stored), p.what);
  if (f.classic()) {
    if (storedBytes > f.size())
      fail(p.what, ": needs ", storedBytes, " bytes of data (", p.dims[0], " x ", p.dims[1], " x ",
           p.dims[2], " ", scalarName(p.stored), "), more than the file's ", f.size(), " bytes");
    checkClassicLayout(f);
  } else {
    int shuffle = 0, deflate = 0, level = 0;
    if (nc_inq_var_deflate(p.var.group, p.var.var, &shuffle, &deflate, &level) == NC_NOERR)
      p.compressed = deflate != 0;
  }
  checkMemoryBudget(volumeBytes + stagingBytes(p), p.what);
  readCoordinates(f, p.var, {s.dimNames[n - 3], s.dimNames[n - 2], s.dimNames[n - 1]},
                  {s.lengths[n - 3], s.lengths[n - 2], s.lengths[n - 1]}, p);
  return p;
}

VolumeHeader planHeader(const ReadPlan& p) {
  VolumeHeader h;
  h.format = "NetCDF";
  h.dims = p.dims;
  h.fileType = scalarName(p.stored);
  h.storedAs = p.target;
  h.spacing = p.spacing;
  const bool flipped[3] = {p.flip[0], p.flip[1], p.flip[2]};
  h.origin = originAfterFlips(p.origin, p.dims, p.spacing, flipped);
  h.compressed = p.compressed;
  h.timeSteps = p.timeSteps;
  return h;
}

MissingValues missingValues(const ReadPlan& p) {
  // Integer volumes only: their scale and offset are integers, so the mapping is exact.
  MissingValues out;
  for (double m : p.missingStored.values) out.values.push_back(m * p.scale + p.offset);
  if (p.missingStored.hasValidRange()) {
    const double a = p.missingStored.validMin * p.scale + p.offset;
    const double b = p.missingStored.validMax * p.scale + p.offset;
    out.validMin = std::min(a, b);  // a negative scale_factor swaps them
    out.validMax = std::max(a, b);
  }
  return out;
}

}  // namespace voxplore::netcdfdetail
