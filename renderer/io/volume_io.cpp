#include "io/volume_io.h"

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "io/dicom.h"
#include "io/file_util.h"
#include "io/hdf5_reader.h"
#include "io/metaimage.h"
#include "io/netcdf.h"
#include "io/nifti.h"
#include "io/nrrd.h"
#include "io/tiff_stack_reader.h"
#include "io/time_series.h"
#include "io/vtk.h"
#include "procedural/procedural.h"

namespace voxplore {

namespace fs = std::filesystem;

const char* volumeFormatName(VolumeFormat f) {
  switch (f) {
    case VolumeFormat::Raw:
      return "raw";
    case VolumeFormat::Nrrd:
      return "NRRD";
    case VolumeFormat::Nifti:
      return "NIfTI-1";
    case VolumeFormat::Hdf5:
      return "HDF5";
    case VolumeFormat::TiffStack:
      return "TIFF stack";
    case VolumeFormat::VtkLegacy:
      return "VTK legacy";
    case VolumeFormat::VtkImageData:
      return "VTK ImageData";
    case VolumeFormat::MetaImage:
      return "MetaImage";
    case VolumeFormat::Netcdf:
      return "NetCDF";
    case VolumeFormat::Dicom:
      return "DICOM";
  }
  return "?";
}

std::vector<std::string> supportedVolumeExtensions() {
  std::vector<std::string> e = {".nrrd", ".nhdr", ".nii", ".nii.gz", ".hdr", ".h5",
                                ".hdf5", ".he5",  ".tif", ".tiff",   ".raw"};
  e.insert(e.end(), {".vtk", ".vti"});         // VTK legacy and XML ImageData
  e.insert(e.end(), {".mhd", ".mha"});         // MetaImage
  e.insert(e.end(), {".nc", ".nc4", ".cdf"});  // NetCDF
  e.insert(e.end(), {".dcm", "DICOMDIR"});     // DICOM (series also open as their folder)
  return e;
}

namespace {
std::string lowerName(const std::string& path) {
  std::string n = fs::path(path).filename().string();
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  return n;
}
}  // namespace

VolumeFormat detectVolumeFormat(const std::string& path, bool rawGiven) {
  if (rawGiven) return VolumeFormat::Raw;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (isDicomFolder(path)) return VolumeFormat::Dicom;
    if (isImageStackFolder(path)) return VolumeFormat::TiffStack;
    if (const auto series = findNumberedSeries(path))
      return detectVolumeFormat(series->files.front(), false);
    fail(baseName(path),
         ": folder holds no DICOM series, no .tif, .tiff or .png slices and no numbered volume "
         "files");
  }
  const std::string n = lowerName(path);
  if (n.ends_with(".nrrd") || n.ends_with(".nhdr")) return VolumeFormat::Nrrd;
  if (n.ends_with(".nii") || n.ends_with(".nii.gz") || n.ends_with(".hdr"))
    return VolumeFormat::Nifti;
  if (n.ends_with(".h5") || n.ends_with(".hdf5") || n.ends_with(".he5") || n.ends_with(".hdf"))
    return VolumeFormat::Hdf5;
  if (n.ends_with(".tif") || n.ends_with(".tiff")) return VolumeFormat::TiffStack;
  if (n.ends_with(".vtk")) return VolumeFormat::VtkLegacy;
  if (n.ends_with(".vti")) return VolumeFormat::VtkImageData;
  if (n.ends_with(".mhd") || n.ends_with(".mha")) return VolumeFormat::MetaImage;
  if (n.ends_with(".nc") || n.ends_with(".nc4") || n.ends_with(".cdf")) return VolumeFormat::Netcdf;
  if (n.ends_with(".dcm") || n.ends_with(".dicom") || n == "dicomdir") return VolumeFormat::Dicom;
  fileSize(path);  // a clear sentence when the file does not exist
  // No telling extension: look at the magic bytes.
  const auto head = readHead(path, 352);
  if (head.size() >= 4 && std::equal(head.begin(), head.begin() + 4, "NRRD"))
    return VolumeFormat::Nrrd;
  if (isClassicNetcdfFile(path)) return VolumeFormat::Netcdf;
  if (isHdf5File(path)) return VolumeFormat::Hdf5;
  if (isDicomFile(path)) return VolumeFormat::Dicom;
  if (isVtkLegacyFile(path)) return VolumeFormat::VtkLegacy;
  if (isVtiFile(path)) return VolumeFormat::VtkImageData;
  if (isNiftiFile(path)) return VolumeFormat::Nifti;
  if (looksLikeMetaImage(std::string(head.begin(), head.end()))) return VolumeFormat::MetaImage;
  // Raw has no header to recognise: it opens only with a layout the user gives, so it is not
  // listed with the formats that open by themselves.
  constexpr const char* kRawLayout =
      "a headerless raw file opens only with its layout, given by --raw DIMS:TYPE[:SPACING]";
  constexpr const char* kRawWhere = " on the command line or in the import dialog of the window";
  if (n.ends_with(".raw") || n.ends_with(".dat") || n.ends_with(".bin"))
    fail(baseName(path), ": ", kRawLayout, " (e.g. --raw 256x256x108:int16le:1,1,1)", kRawWhere);
  fail(baseName(path),
       ": not a format Voxplore opens by itself (NRRD, NIfTI-1, HDF5, NetCDF, VTK, MetaImage, "
       "DICOM, a TIFF stack or a folder of TIFF or PNG slices); ",
       kRawLayout, kRawWhere);
}

namespace {
/// A grid whose world box cannot be computed in float precision with room to spare is refused
/// (the renderers work in world units, docs/rendering-model.md, section 1).
void checkGeometry(const std::string& path, const Dims& dims, glm::dvec3 spacing,
                   glm::dvec3 origin) {
  constexpr double kMaxCoordinate = 1e30;
  for (int a = 0; a < 3; ++a) {
    const double extent = double(dims[static_cast<std::size_t>(a)] - 1) * spacing[a];
    if (!(std::abs(origin[a]) + extent <= kMaxCoordinate))
      fail(baseName(path), ": the volume's world box along ", "xyz"[a], " (origin ", origin[a],
           ", extent ", extent, ") reaches beyond 1e30");
  }
}

VolumeHeader probeFile(const std::string& path, const LoadOptions& o) {
  if (path == kBuiltinSamplePath) {
    VolumeHeader h;
    h.format = "built-in sample";
    h.dims = {128, 128, 128};
    h.fileType = "float32";
    h.storedAs = VoxelType::Float32;
    return h;
  }
  switch (detectVolumeFormat(path, o.raw.has_value())) {
    case VolumeFormat::Raw: {
      const RawDescriptor& d = *o.raw;
      VolumeHeader h;
      h.format = "raw";
      h.dims = d.dims;
      h.fileType = rawTypeName(d.type, d.bigEndian);
      h.storedAs = storageTypeFor(d.type);
      h.spacing = d.spacing;
      return h;
    }
    case VolumeFormat::Nrrd:
      return probeNrrd(path);
    case VolumeFormat::Nifti:
      return probeNifti(path);
    case VolumeFormat::Hdf5:
      return probeHdf5(path, o.dataset);
    case VolumeFormat::TiffStack:
      return probeTiffStack(path, o.channel);
    case VolumeFormat::VtkLegacy:
      return describeVtkLegacy(path, o.dataset).header;
    case VolumeFormat::VtkImageData:
      return describeVti(path, o.dataset).header;
    case VolumeFormat::MetaImage:
      return probeMetaImage(path);
    case VolumeFormat::Netcdf:
      return probeNetcdf(path, o.dataset, o.time);
    case VolumeFormat::Dicom:
      return probeDicom(path, o.series);
  }
  fail(baseName(path), ": unknown volume format");
}
}  // namespace

VolumeHeader probeVolumeFile(const std::string& path, const LoadOptions& o) {
  VolumeHeader h = probeFile(path, o);
  if (o.time && *o.time >= h.timeSteps)
    fail(baseName(path), ": ", timeStepRange(h.timeSteps, *o.time));
  checkGeometry(path, h.dims, h.spacing, o.origin.value_or(h.origin));
  return h;
}

Volume loadVolumeFile(const std::string& path, const LoadOptions& o) {
  Volume v;
  if (path == kBuiltinSamplePath) {
    if (o.time && *o.time > 0) fail(path, ": ", timeStepRange(1, *o.time));
    v = builtinSampleVolume();
    if (o.origin) v.setOrigin(*o.origin);
    return v;
  }
  const VolumeFormat format = detectVolumeFormat(path, o.raw.has_value());
  const std::size_t time = o.time.value_or(0);
  // Readers of files with time steps check the step; a volume has one.
  if (time > 0 && format != VolumeFormat::Nrrd && format != VolumeFormat::Nifti &&
      format != VolumeFormat::Hdf5 && format != VolumeFormat::Netcdf &&
      format != VolumeFormat::Dicom)
    fail(baseName(path), ": ", timeStepRange(1, time));
  switch (format) {
    case VolumeFormat::Raw:
      v = readRaw(path, *o.raw, o.progress);
      break;
    case VolumeFormat::Nrrd:
      v = readNrrd(path, o.progress, time);
      break;
    case VolumeFormat::Nifti:
      v = readNifti(path, o.progress, time);
      break;
    case VolumeFormat::Hdf5:
      v = readHdf5(path, o.dataset, o.progress, time);
      break;
    case VolumeFormat::TiffStack:
      v = readTiffStack(path, o.progress, o.channel);
      break;
    case VolumeFormat::VtkLegacy:
      v = readVtkLegacy(path, o.dataset, o.progress);
      break;
    case VolumeFormat::VtkImageData:
      v = readVti(path, o.dataset, o.progress);
      break;
    case VolumeFormat::MetaImage:
      v = readMetaImage(path, o.progress);
      break;
    case VolumeFormat::Netcdf:
      v = readNetcdf(path, o.dataset, o.time, o.progress);
      break;
    case VolumeFormat::Dicom:
      v = readDicom(path, o.series, o.progress, time);
      break;
  }
  if (o.origin) v.setOrigin(*o.origin);
  checkGeometry(path, v.dims(), v.spacing(), v.origin());
  return v;
}

namespace {
/// The file of a numbered series that `o.time` (or the path itself) asks for; checked against
/// step 0 when it is another.
std::string seriesStepFile(const NumberedSeries& s, const std::string& path, const LoadOptions& o) {
  std::error_code ec;
  const std::size_t own = fs::is_directory(path, ec) ? 0 : stepOfFile(s, path);
  const std::size_t t = o.time.value_or(own);
  if (t >= s.files.size())
    fail(baseName(path), ": ", timeStepRange(s.files.size(), t, format("the series ", s.pattern)));
  LoadOptions one = o;
  one.time.reset();
  if (t != 0 && t != own)
    checkSameLayout(probeVolumeFile(s.files.front(), one), s.files.front(),
                    probeVolumeFile(s.files[t], one), s.files[t]);
  return s.files[t];
}
}  // namespace

VolumeHeader probeVolume(const std::string& path, const LoadOptions& o) {
  if (!o.raw)
    if (const auto s = findNumberedSeries(path)) {
      LoadOptions one = o;
      one.time.reset();
      VolumeHeader h = probeVolumeFile(seriesStepFile(*s, path, o), one);
      h.timeSteps = s->files.size();
      return h;
    }
  return probeVolumeFile(path, o);
}

Volume loadVolume(const std::string& path, const LoadOptions& o) {
  if (!o.raw)
    if (const auto s = findNumberedSeries(path)) {
      LoadOptions one = o;
      one.time.reset();
      return loadVolumeFile(seriesStepFile(*s, path, o), one);
    }
  return loadVolumeFile(path, o);
}

}  // namespace voxplore
