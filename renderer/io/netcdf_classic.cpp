// The classic NetCDF formats' data layout, read from the header (the format specification's
// grammar: magic, numrecs, dim_list, gatt_list, var_list, with each variable's `begin`):
// libnetcdf reads the bytes a truncated file lacks as zeros, so every variable's data is
// checked to lie inside the file before anything is read. libnetcdf has parsed the header
// already; this walk only needs the offsets, and checks every read against the file anyway.
#include <cstring>
#include <fstream>
#include <utility>

#include "core/error.h"
#include "io/netcdf_internal.h"

namespace voxplore::netcdfdetail {

namespace {

/// Reads big-endian words of the header at increasing offsets.
class HeaderReader {
 public:
  explicit HeaderReader(const NcFile& f) : f_(f) {
    if (!f.memory()) in_.open(f.path(), std::ios::binary);
  }
  std::uint64_t word(std::size_t bytes) {
    std::uint8_t b[8] = {};
    read(b, bytes);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < bytes; ++i) v = (v << 8) | b[i];
    return v;
  }
  void skip(std::uint64_t n) {
    if (n > f_.size() || at_ + n > f_.size()) bad();
    at_ += n;
  }
  std::string text(std::size_t n) {
    std::string s(n, '\0');
    read(reinterpret_cast<std::uint8_t*>(s.data()), n);
    return s;
  }
  std::uint64_t at() const { return at_; }
  [[noreturn]] void bad() const {
    fail(f_.name(), ": the NetCDF header ends before its variables are described (damaged file)");
  }

 private:
  void read(std::uint8_t* dst, std::size_t n) {
    if (at_ + n > f_.size()) bad();
    if (f_.memory()) {
      std::memcpy(dst, static_cast<const std::uint8_t*>(f_.memory()) + at_, n);
    } else {
      in_.seekg(static_cast<std::streamoff>(at_));
      if (!in_.read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(n))) bad();
    }
    at_ += n;
  }
  const NcFile& f_;
  std::ifstream in_;
  std::uint64_t at_ = 0;
};

std::uint64_t pad4(std::uint64_t n) {
  return (n + 3) / 4 * 4;
}

std::size_t typeSize(std::uint64_t t) {
  switch (t) {
    case NC_BYTE:
    case NC_CHAR:
    case NC_UBYTE:
      return 1;
    case NC_SHORT:
    case NC_USHORT:
      return 2;
    case NC_INT:
    case NC_FLOAT:
    case NC_UINT:
      return 4;
    case NC_DOUBLE:
    case NC_INT64:
    case NC_UINT64:
      return 8;
    default:
      return 0;
  }
}

struct ClassicVar {
  std::string name;
  bool record = false;
  std::uint64_t begin = 0;
  double bytes = 0;  ///< whole (non-record) or one record's
};

/// The header's walk: every count and size checked against the file as it is read.
struct ClassicHeader {
  std::uint64_t numrecs = 0;
  std::vector<ClassicVar> vars;
};

ClassicHeader walkHeader(const NcFile& f) {
  HeaderReader r(f);
  r.skip(3);
  const auto version = r.word(1);
  const std::size_t nonNeg = version == 5 ? 8 : 4;
  const std::size_t offsetSize = version == 1 ? 4 : 8;
  std::uint64_t numrecs = r.word(nonNeg);
  if (numrecs == (nonNeg == 8 ? ~0ull : 0xffffffffull)) numrecs = 0;  // streaming: none yet
  const auto name = [&] {
    const std::uint64_t n = r.word(nonNeg);
    if (n > NC_MAX_NAME) r.bad();
    std::string s = r.text(n);
    r.skip(pad4(n) - n);
    return s;
  };
  const auto skipAttributes = [&] {
    r.word(4);  // NC_ATTRIBUTE or ZERO
    const std::uint64_t n = r.word(nonNeg);
    for (std::uint64_t i = 0; i < n; ++i) {
      name();
      const std::size_t size = typeSize(r.word(4));
      const std::uint64_t count = r.word(nonNeg);
      if (size == 0 || count > f.size()) r.bad();
      r.skip(pad4(count * size));
    }
  };
  // dim_list
  r.word(4);
  const std::uint64_t ndims = r.word(nonNeg);
  if (ndims > f.size()) r.bad();
  std::vector<std::uint64_t> lengths;
  for (std::uint64_t i = 0; i < ndims; ++i) {
    name();
    lengths.push_back(r.word(nonNeg));
  }
  skipAttributes();
  // var_list
  r.word(4);
  const std::uint64_t nvars = r.word(nonNeg);
  if (nvars > f.size()) r.bad();
  std::vector<ClassicVar> vars;
  for (std::uint64_t i = 0; i < nvars; ++i) {
    ClassicVar v;
    v.name = name();
    const std::uint64_t rank = r.word(nonNeg);
    if (rank > NC_MAX_VAR_DIMS) r.bad();
    double elements = 1.0;
    for (std::uint64_t d = 0; d < rank; ++d) {
      const std::uint64_t id = r.word(nonNeg);
      if (id >= lengths.size()) r.bad();
      if (d == 0 && lengths[id] == 0)
        v.record = true;
      else
        elements *= static_cast<double>(lengths[id]);
    }
    skipAttributes();
    const std::size_t size = typeSize(r.word(4));
    if (size == 0) r.bad();
    r.word(nonNeg);  // vsize: redundant, and wrong for variables beyond 4 GiB
    v.begin = r.word(offsetSize);
    v.bytes = elements * static_cast<double>(size);
    vars.push_back(v);
  }
  return {numrecs, std::move(vars)};
}

}  // namespace

void checkClassicHeader(const NcFile& f) {
  walkHeader(f);
}

void checkClassicLayout(const NcFile& f) {
  const auto [numrecs, vars] = walkHeader(f);
  // A record holds every record variable's slab, each padded to 4 bytes, except when there is
  // just one record variable (the format's special case: no padding).
  double recordBytes = 0.0;
  int records = 0;
  for (const ClassicVar& v : vars)
    if (v.record) {
      recordBytes += static_cast<double>(pad4(static_cast<std::uint64_t>(v.bytes)));
      ++records;
    }
  if (records == 1)
    for (const ClassicVar& v : vars)
      if (v.record) recordBytes = v.bytes;
  const double size = static_cast<double>(f.size());
  for (const ClassicVar& v : vars) {
    const double end =
        v.record ? (numrecs == 0 ? 0.0
                                 : static_cast<double>(v.begin) +
                                       static_cast<double>(numrecs - 1) * recordBytes + v.bytes)
                 : static_cast<double>(v.begin) + v.bytes;
    if (end > size)
      fail(f.name(), ": the data of variable ", v.name, " ends at byte ", end,
           ", beyond the file's ", f.size(), " bytes (truncated file)");
  }
}

}  // namespace voxplore::netcdfdetail
