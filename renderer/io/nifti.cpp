#include "io/nifti.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <glm/mat3x3.hpp>

#include "core/error.h"
#include "io/file_util.h"
#include "io/volume_ops.h"

namespace voxplore {

namespace {

constexpr std::size_t kHeaderBytes = 348;

struct HeaderReader {
  const std::uint8_t* p;
  bool swap;
  template <typename T>
  T get(std::size_t offset) const {
    T v;
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, p + offset, sizeof(T));
    if (swap)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
};

FileType niftiType(int datatype, const std::string& what) {
  switch (datatype) {
    case 2:
      return FileType::UInt8;
    case 4:
      return FileType::Int16;
    case 8:
      return FileType::Int32;
    case 16:
      return FileType::Float32;
    case 64:
      return FileType::Float64;
    case 256:
      return FileType::Int8;
    case 512:
      return FileType::UInt16;
    case 768:
      return FileType::UInt32;
    case 1024:
      return FileType::Int64;
    case 1280:
      return FileType::UInt64;
    default:
      break;
  }
  fail(what, ": datatype = ", datatype, " is not a scalar type Voxplore reads");
}

bool readSizeofHdr(const std::vector<std::uint8_t>& head, bool* swap) {
  if (head.size() < kHeaderBytes) return false;
  std::int32_t n;
  std::memcpy(&n, head.data(), 4);
  if (n == 348) {
    *swap = false;
    return true;
  }
  const std::int32_t swapped =
      static_cast<std::int32_t>(__builtin_bswap32(static_cast<std::uint32_t>(n)));
  if (swapped == 348) {
    *swap = true;
    return true;
  }
  return false;
}

/// Rotation part of the qform (NIfTI-1 quaternion convention), with qfac.
glm::dmat3 qformRotation(double b, double c, double d, double qfac) {
  double a = 1.0 - (b * b + c * c + d * d);
  if (a < 1e-7) {
    const double s = 1.0 / std::sqrt(b * b + c * c + d * d);
    b *= s;
    c *= s;
    d *= s;
    a = 0.0;
  } else {
    a = std::sqrt(a);
  }
  glm::dmat3 r;  // r[col][row]
  r[0][0] = a * a + b * b - c * c - d * d;
  r[1][0] = 2 * (b * c - a * d);
  r[2][0] = 2 * (b * d + a * c);
  r[0][1] = 2 * (b * c + a * d);
  r[1][1] = a * a + c * c - b * b - d * d;
  r[2][1] = 2 * (c * d - a * b);
  r[0][2] = 2 * (b * d - a * c);
  r[1][2] = 2 * (c * d + a * b);
  r[2][2] = a * a + d * d - c * c - b * b;
  if (qfac < 0) r[2] = -r[2];
  return r;
}

}  // namespace

bool isNiftiFile(const std::string& path) {
  try {
    const auto head = readHead(path, kHeaderBytes);
    bool swap = false;
    if (!readSizeofHdr(head, &swap)) return false;
    return std::memcmp(head.data() + 344, "n+1", 4) == 0 ||
           std::memcmp(head.data() + 344, "ni1", 4) == 0;
  } catch (const Error&) {
    return false;
  }
}

namespace {

/// Everything the header says: where the voxels are and how to place and scale them.
struct NiftiLayout {
  FileType type;
  Dims dims;
  bool swap = false, gzip = false;
  std::string dataPath;
  std::uint64_t voxOffset = 0;
  std::int64_t extraVolumes = 1;  ///< dim[4] x ... x dim[7]: the time steps, one volume each
  std::uint64_t stepBytes = 0;
  std::string orientationNote;  ///< why the sform or qform was not used, or empty
  Orientation orientation;      ///< flips, origin and rotation from the sform or qform
  bool patient = false;         ///< placed by a form: world coordinates are RAS
  double slope = 1, inter = 0;
  glm::dvec3 spacing{1.0};
};

NiftiLayout parseNiftiHeader(const std::string& path) {
  const std::string what = baseName(path);
  fileSize(path);  // exists and is a regular file
  const bool gzip = isGzipFile(path);
  const auto head = readHead(path, kHeaderBytes);
  if (head.size() < kHeaderBytes)
    fail(what, ": file is ", head.size(), " bytes, shorter than a NIfTI-1 header (348)");
  bool swap = false;
  if (!readSizeofHdr(head, &swap)) fail(what, ": sizeof_hdr is not 348 (not a NIfTI-1 file)");
  const HeaderReader h{head.data(), swap};

  const bool single = std::memcmp(head.data() + 344, "n+1", 4) == 0;
  const bool pair = std::memcmp(head.data() + 344, "ni1", 4) == 0;
  if (!single && !pair) fail(what, ": magic is not 'n+1' or 'ni1'");

  const int ndim = h.get<std::int16_t>(40);
  if (ndim < 2 || ndim > 7) fail(what, ": dim[0] = ", ndim, ", must be 2 to 7");
  Dims dims{1, 1, 1};
  for (int a = 0; a < std::min(ndim, 3); ++a) {
    const int n = h.get<std::int16_t>(42 + 2 * static_cast<std::size_t>(a));
    if (n <= 0) fail(what, ": dim[", a + 1, "] = ", n, ", must be > 0");
    dims[a] = n;
  }
  std::int64_t extraVolumes = 1;
  for (int a = 3; a < ndim; ++a) {
    const int n = h.get<std::int16_t>(42 + 2 * static_cast<std::size_t>(a));
    if (n <= 0) fail(what, ": dim[", a + 1, "] = ", n, ", must be > 0");
    extraVolumes *= n;
  }
  const int datatype = h.get<std::int16_t>(70);
  const FileType type = niftiType(datatype, what);
  const int bitpix = h.get<std::int16_t>(72);
  if (bitpix != static_cast<int>(8 * fileTypeSize(type)))
    fail(what, ": bitpix = ", bitpix, ", must be ", 8 * fileTypeSize(type), " for datatype ",
         datatype);
  const std::uint64_t stepBytes = checkedVolumeBytes(dims, fileTypeSize(type), what);
  if (static_cast<std::uint64_t>(extraVolumes) > (std::uint64_t{1} << 62) / stepBytes)
    fail(what, ": dim[4] = ", extraVolumes, " time steps of ", stepBytes,
         " bytes each overflow 64 bits");

  glm::dvec3 spacing(1.0);
  for (int a = 0; a < 3; ++a) {
    const double s = h.get<float>(80 + 4 * static_cast<std::size_t>(a));
    if (a >= ndim) {  // a 2D image: the missing axis keeps spacing 1 when unset
      spacing[a] = (std::isfinite(s) && s > 0) ? s : 1.0;
      continue;
    }
    if (!std::isfinite(s) || s <= 0)
      fail(what, ": pixdim[", a + 1, "] = ", s, ", must be finite and > 0");
    spacing[a] = s;
  }
  const double voxOffsetF = h.get<float>(108);
  if (!std::isfinite(voxOffsetF) || voxOffsetF < 0 || voxOffsetF > 1e15)
    fail(what, ": vox_offset = ", voxOffsetF, " is not a valid byte offset");
  const auto voxOffset = static_cast<std::uint64_t>(voxOffsetF);
  if (single && voxOffset < kHeaderBytes)
    fail(what, ": vox_offset = ", voxOffset, ", must be >= 348 in a single .nii file");
  double slope = h.get<float>(112);
  double inter = h.get<float>(116);
  if (!std::isfinite(slope) || slope == 0.0) {
    slope = 1.0;
    inter = 0.0;
  }
  if (!std::isfinite(inter)) fail(what, ": scl_inter = ", inter, ", must be finite");

  // Orientation (model section 1): the sform (preferred) or the qform places the grid; a
  // sheared sform gives way to the qform, which is a rotation by construction.
  const int qformCode = h.get<std::int16_t>(252);
  const int sformCode = h.get<std::int16_t>(254);
  std::string orientationNote;
  Orientation orientation;
  orientation.origin = glm::dvec3(0.0);
  // False (and nothing changed) when the matrix has a non-finite entry.
  auto useMatrix = [&](const glm::dmat3& m, glm::dvec3 t, const char* name) {
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(t[a]) || !std::isfinite(m[a][0] + m[a][1] + m[a][2])) return false;
    orientation = orientationOf(m, t, dims, spacing, what + ": the " + name);
    return true;
  };
  auto useQform = [&] {
    const double qfac = h.get<float>(76) < 0 ? -1.0 : 1.0;
    const glm::dmat3 r =
        qformRotation(h.get<float>(256), h.get<float>(260), h.get<float>(264), qfac);
    return useMatrix(r, {h.get<float>(268), h.get<float>(272), h.get<float>(276)}, "qform");
  };
  // The sform when valid, else the qform, else pixdim alone (NIfTI-1 methods 3, 2, 1).
  bool placed = false;
  if (sformCode > 0) {
    glm::dmat3 m;
    glm::dvec3 t;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col)
        m[col][row] = h.get<float>(280 + 16 * static_cast<std::size_t>(row) +
                                   4 * static_cast<std::size_t>(col));
      t[row] = h.get<float>(280 + 16 * static_cast<std::size_t>(row) + 12);
    }
    try {
      placed = useMatrix(m, t, "sform");
      if (!placed) orientationNote = "the sform has a non-finite entry and is ignored";
    } catch (const Error& e) {
      if (qformCode <= 0) throw;
      orientationNote = std::string(e.what()) + "; the qform is used instead";
      orientationNote.erase(0, what.size() + 2);
    }
  }
  if (!placed && qformCode > 0) {
    placed = useQform();
    if (!placed)
      orientationNote += std::string(orientationNote.empty() ? "" : "; ") +
                         "the qform has a non-finite entry and is ignored";
  }
  const bool patient = placed;

  std::string dataPath = path;
  if (pair) {
    namespace fs = std::filesystem;
    fs::path img(path);
    std::string stem = img.filename().string();
    if (stem.size() > 3 && stem.substr(stem.size() - 3) == ".gz") stem.resize(stem.size() - 3);
    img = img.parent_path() / fs::path(stem).replace_extension(".img");
    if (!fs::exists(img) && fs::exists(img.string() + ".gz")) img = img.string() + ".gz";
    dataPath = img.string();
  }
  const bool dataGzip = pair ? isGzipFile(dataPath) : gzip;
  NiftiLayout l;
  l.type = type;
  l.dims = dims;
  l.swap = swap;
  l.gzip = dataGzip;
  l.dataPath = dataPath;
  l.voxOffset = voxOffset;
  l.extraVolumes = extraVolumes;
  l.stepBytes = stepBytes;
  l.orientationNote = orientationNote;
  l.orientation = orientation;
  l.patient = patient;
  l.slope = slope;
  l.inter = inter;
  l.spacing = spacing;
  return l;
}

}  // namespace

Volume readNifti(const std::string& path, const Progress& progress, std::size_t time) {
  const std::string what = baseName(path);
  const NiftiLayout l = parseNiftiHeader(path);
  const auto steps = static_cast<std::size_t>(l.extraVolumes);
  if (time >= steps) fail(what, ": ", timeStepRange(steps, time));
  if (steps > 1 && !l.gzip) {
    // Every step must be there, not only the one asked for.
    const std::uint64_t size = fileSize(l.dataPath);
    const std::uint64_t total = l.stepBytes * steps;
    if (l.voxOffset > size || size - l.voxOffset < total)
      fail(what, ": declares ", steps, " time steps of ", l.stepBytes, " bytes at byte ",
           l.voxOffset, " but ", baseName(l.dataPath), " holds only ", size, " bytes");
  }
  // Only this step's bytes are read: a seek, or (gzip) the steps before it inflated and dropped.
  const std::uint64_t before = l.stepBytes * time;
  Volume volume = l.gzip ? loadPayload(l.dataPath, 0, l.voxOffset + before, true, l.dims, l.type,
                                       l.swap, what, progress)
                         : loadPayload(l.dataPath, l.voxOffset + before, 0, false, l.dims, l.type,
                                       l.swap, what, progress);
  if (!l.orientationNote.empty()) volume.notes().push_back(l.orientationNote);
  volume = applyScaling(std::move(volume), l.slope, l.inter);
  volume.setSpacing(l.spacing);
  // Axes reversed so that spacing stays positive and the rest is a rotation (model section 1).
  applyOrientation(volume, l.orientation);
  if (l.patient) volume.setPatientAxes(PatientAxes::RAS);
  volume.source = path;
  volume.finalize();
  return volume;
}

VolumeHeader probeNifti(const std::string& path) {
  const NiftiLayout l = parseNiftiHeader(path);
  VolumeHeader h;
  h.format = "NIfTI-1";
  h.dims = l.dims;
  h.fileType = fileTypeName(l.type);
  // Scaling other than the identity makes the voxels float32 (applyScaling).
  h.storedAs = (l.slope != 1.0 || l.inter != 0.0) ? VoxelType::Float32 : storageTypeFor(l.type);
  h.spacing = l.spacing;
  h.origin = l.orientation.origin;
  if (l.orientation.rotated()) h.direction = l.orientation.direction;
  if (l.patient) h.patientAxes = PatientAxes::RAS;
  h.compressed = l.gzip;
  h.timeSteps = static_cast<std::size_t>(l.extraVolumes);
  return h;
}

}  // namespace voxplore
