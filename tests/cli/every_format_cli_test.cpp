// One volume written in every format Voxplore reads, each by the library or the layout its
// users' tools write: every file loads to the same voxels on the same grid, and `render` draws
// the same image from each. Formats that carry no origin (HDF5, TIFF, raw) or no spacing (TIFF)
// are held to a NRRD of the same voxels at the origin (and unit spacing) they imply.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdint>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/run_cli.h"
#include "io/dicom_writer.h"
#include "io/hdf5_reader.h"
#include "io/metaimage_writer.h"
#include "io/netcdf_writer.h"
#include "io/nifti_writer.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "io/vtk_writer.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::run;

constexpr int kNx = 7, kNy = 6, kNz = 5;
constexpr double kSpacing[3] = {0.5, 0.75, 1.25};
constexpr double kOrigin[3] = {10.0, -4.0, 2.5};

/// The stored value at (i, j, k): the values the DICOM series writer writes.
std::int16_t value(int i, int j, int k) {
  return static_cast<std::int16_t>(test::seriesValue(-700, i, j, k));
}

/// The volume every file holds, on the grid of `spacing` and `origin`.
Volume expected(glm::dvec3 spacing, glm::dvec3 origin) {
  Volume v({kNx, kNy, kNz}, VoxelType::Int16);
  auto* p = v.as<std::int16_t>();
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) *p++ = value(i, j, k);
  v.setSpacing(spacing);
  v.setOrigin(origin);
  v.finalize();
  return v;
}

glm::dvec3 spacing() {
  return {kSpacing[0], kSpacing[1], kSpacing[2]};
}
glm::dvec3 origin() {
  return {kOrigin[0], kOrigin[1], kOrigin[2]};
}

std::string voxelBytes() {
  std::string bytes;
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) {
        const std::int16_t v = value(i, j, k);
        bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
      }
  return bytes;
}

std::string threeNumbers(const double v[3]) {
  std::ostringstream o;
  o << v[0] << " " << v[1] << " " << v[2];
  return o.str();
}

void writeNiftis(const test::TempDir& dir) {
  test::NiftiHeader h;
  h.dim[1] = kNx;
  h.dim[2] = kNy;
  h.dim[3] = kNz;
  h.datatype = 4;  // DT_SIGNED_SHORT
  h.bitpix = 16;
  h.sformCode = 1;
  for (int a = 0; a < 3; ++a) {
    h.pixdim[a + 1] = float(kSpacing[a]);
    h.srow[a][a] = float(kSpacing[a]);
    h.srow[a][3] = float(kOrigin[a]);
  }
  test::writeNifti(dir.file("v.nii"), h, voxelBytes());
  test::writeNifti(dir.file("v.nii.gz"), h, voxelBytes(), true);
}

void writeMetaImages(const test::TempDir& dir) {
  const std::string dims =
      std::to_string(kNx) + " " + std::to_string(kNy) + " " + std::to_string(kNz);
  std::string extra = "BinaryData = True\nBinaryDataByteOrderMSB = False\nElementSpacing = ";
  extra.append(threeNumbers(kSpacing)).append("\nOffset = ").append(threeNumbers(kOrigin));
  extra += "\n";
  test::writeBytes(dir.file("v.mha"),
                   test::metaHeader("MET_SHORT", dims, "LOCAL", extra) + voxelBytes());
  test::writeBytes(dir.file("v.mhd"), test::metaHeader("MET_SHORT", dims, "v.raw", extra));
  test::writeBytes(dir.file("v.raw"), voxelBytes());
  const std::string zlib = test::zlibBytes(voxelBytes());
  std::string compressed = extra + "CompressedData = True\nCompressedDataSize = ";
  compressed.append(std::to_string(zlib.size())).append("\n");
  test::writeBytes(dir.file("z.mhd"), test::metaHeader("MET_SHORT", dims, "z.zraw", compressed));
  test::writeBytes(dir.file("z.zraw"), zlib);
}

void writeVtks(const test::TempDir& dir) {
  test::VtkGrid g;
  g.dims = {kNx, kNy, kNz};
  for (int a = 0; a < 3; ++a) {
    g.spacing[a] = kSpacing[a];
    g.origin[a] = kOrigin[a];
  }
  test::VtkArrayData a;
  for (const auto& t : test::vtkTypes())
    if (std::string(t.xml) == "Int16") a.type = t;
  ASSERT_EQ(std::string(a.type.xml), "Int16");
  a.name = "density";
  a.bytes = voxelBytes();
  std::ostringstream text;
  for (std::size_t n = 0; n * 2 < a.bytes.size(); ++n) {
    std::int16_t v;
    std::memcpy(&v, a.bytes.data() + 2 * n, 2);
    text << (n ? " " : "") << v;
  }
  a.ascii = text.str();
  test::writeBytes(dir.file("binary.vtk"), test::vtkLegacyFile(g, {a}, true));
  test::writeBytes(dir.file("ascii.vtk"), test::vtkLegacyFile(g, {a}, false));
  test::VtiOptions o;
  test::writeBytes(dir.file("raw.vti"), test::vtiFile(g, {a}, o));
  o.base64 = true;
  o.zlib = true;
  test::writeBytes(dir.file("zlib.vti"), test::vtiFile(g, {a}, o));
}

void writeNetcdfs(const test::TempDir& dir) {
  test::NcSpec s;
  s.dims = {{"z", kNz}, {"y", kNy}, {"x", kNx}};
  test::NcVarSpec density;
  density.name = "density";
  density.type = NC_SHORT;
  density.dims = {"z", "y", "x"};
  for (int k = 0; k < kNz; ++k)
    for (int j = 0; j < kNy; ++j)
      for (int i = 0; i < kNx; ++i) density.values.push_back(value(i, j, k));
  s.vars.push_back(density);
  const char* names[3] = {"x", "y", "z"};
  const int sizes[3] = {kNx, kNy, kNz};
  for (int a = 0; a < 3; ++a) {
    test::NcVarSpec c;
    c.name = names[a];
    c.type = NC_DOUBLE;
    c.dims = {names[a]};
    for (int n = 0; n < sizes[a]; ++n) c.values.push_back(kOrigin[a] + n * kSpacing[a]);
    s.vars.push_back(c);
  }
  test::writeNetcdf(dir.file("classic.nc"), s, NC_CLOBBER);
  test::writeNetcdf(dir.file("netcdf4.nc"), s, NC_NETCDF4);
}

/// HDF5 through its C API: the dataset in C order (z, y, x) with a `spacing` attribute (z, y, x).
void writeHdf5(const test::TempDir& dir) {
  const std::lock_guard<std::mutex> lock(hdf5Mutex());
  const hid_t file = H5Fcreate(dir.file("v.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hsize_t shape[3] = {kNz, kNy, kNx};
  const hid_t space = H5Screate_simple(3, shape, nullptr);
  const hid_t ds =
      H5Dcreate2(file, "volume", H5T_STD_I16LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const std::string bytes = voxelBytes();
  EXPECT_GE(H5Dwrite(ds, H5T_NATIVE_INT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()), 0);
  const hsize_t three = 3;
  const hid_t attrSpace = H5Screate_simple(1, &three, nullptr);
  const hid_t attr = H5Acreate2(ds, "spacing", H5T_IEEE_F64LE, attrSpace, H5P_DEFAULT, H5P_DEFAULT);
  const double zyx[3] = {kSpacing[2], kSpacing[1], kSpacing[0]};
  EXPECT_GE(H5Awrite(attr, H5T_NATIVE_DOUBLE, zyx), 0);
  H5Aclose(attr);
  H5Sclose(attrSpace);
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(file);
}

/// A multi-page TIFF through OpenImageIO, a page per slice.
void writeTiff(const test::TempDir& dir) {
  const std::string path = dir.file("v.tif");
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out);
  const OIIO::ImageSpec spec(kNx, kNy, 1, OIIO::TypeDesc::INT16);
  const std::string bytes = voxelBytes();
  const std::size_t slice = std::size_t(kNx) * kNy * 2;
  for (int k = 0; k < kNz; ++k) {
    const auto mode = k == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendSubimage;
    ASSERT_TRUE(out->open(path, spec, mode)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::INT16, bytes.data() + std::size_t(k) * slice));
  }
  ASSERT_TRUE(out->close());
}

/// A DICOM series through GDCM's writer, slices in shuffled file names; axial (the patient's
/// x and y along the rows and columns), so the volume's frame is LPS unrotated.
void writeDicom(const test::TempDir& dir) {
  std::filesystem::create_directories(dir.path() / "dicom");
  test::DicomSpec spec;
  spec.columns = kNx;
  spec.rows = kNy;
  spec.pixelSpacing = "0.75\\0.5";  // row spacing (y), then column spacing (x)
  test::writeDicomSeries((dir.path() / "dicom").string(), spec, kNz, kSpacing[2], origin(), -700);
}

/// Renders `file` (with `extra` options) to `image` at one fixed view.
void render(const std::string& file, const std::string& image,
            std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"render", file,      "-o",    image,      "--size",
                                   "48x36",  "--orbit", "30,20", "--preset", "viridis"};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = run(args);
  ASSERT_EQ(r.code, 0) << file << ": " << r.err;
}

double maxAbs(const std::string& a, const std::string& b) {
  const auto r = run({"compare", a, b, "--json"});
  EXPECT_EQ(r.code, 0) << r.err;
  return r.code == 0 ? nlohmann::json::parse(r.out)["max_abs"].get<double>() : -1.0;
}

TEST(EveryFormat, OneVolumeInEveryFormatLoadsToTheSameVoxelsAndRendersTheSameImage) {
  test::TempDir dir;
  const Volume full = expected(spacing(), origin());
  writeNrrd(full, dir.file("v.nrrd"));
  writeNrrd(full, dir.file("gz.nrrd"), true);
  writeNiftis(dir);
  writeMetaImages(dir);
  writeVtks(dir);
  writeNetcdfs(dir);
  writeDicom(dir);
  render(dir.file("v.nrrd"), dir.file("v.nrrd.exr"));
  for (const char* name :
       {"gz.nrrd", "v.nii", "v.nii.gz", "v.mha", "v.mhd", "z.mhd", "binary.vtk", "ascii.vtk",
        "raw.vti", "zlib.vti", "classic.nc", "netcdf4.nc", "dicom"}) {
    SCOPED_TRACE(name);
    const Volume v = loadVolume(dir.file(name));
    test::expectSameVoxels(v, full);
    EXPECT_EQ(v.minValue(), full.minValue());
    EXPECT_EQ(v.maxValue(), full.maxValue());
    render(dir.file(name), dir.file(std::string(name) + ".exr"));
    EXPECT_EQ(maxAbs(dir.file("v.nrrd.exr"), dir.file(std::string(name) + ".exr")), 0.0);
  }

  // No origin in the file: HDF5 (spacing from its attribute) and raw (spacing in the layout).
  writeNrrd(expected(spacing(), glm::dvec3(0.0)), dir.file("at0.nrrd"));
  render(dir.file("at0.nrrd"), dir.file("at0.exr"));
  writeHdf5(dir);
  test::writeBytes(dir.file("v.bin"), voxelBytes());
  const std::string layout = "7x6x5:int16:0.5,0.75,1.25";
  LoadOptions raw;
  raw.raw = parseRawDescriptor(layout);
  test::expectSameVoxels(loadVolume(dir.file("v.h5")), expected(spacing(), glm::dvec3(0.0)));
  test::expectSameVoxels(loadVolume(dir.file("v.bin"), raw), expected(spacing(), glm::dvec3(0.0)));
  render(dir.file("v.h5"), dir.file("h5.exr"));
  render(dir.file("v.bin"), dir.file("bin.exr"), {"--raw", layout});
  EXPECT_EQ(maxAbs(dir.file("at0.exr"), dir.file("h5.exr")), 0.0);
  EXPECT_EQ(maxAbs(dir.file("at0.exr"), dir.file("bin.exr")), 0.0);

  // Neither origin nor spacing: a TIFF stack.
  writeNrrd(expected(glm::dvec3(1.0), glm::dvec3(0.0)), dir.file("unit.nrrd"));
  writeTiff(dir);
  test::expectSameVoxels(loadVolume(dir.file("v.tif")), expected(glm::dvec3(1.0), glm::dvec3(0.0)));
  render(dir.file("unit.nrrd"), dir.file("unit.exr"));
  render(dir.file("v.tif"), dir.file("tif.exr"));
  EXPECT_EQ(maxAbs(dir.file("unit.exr"), dir.file("tif.exr")), 0.0);
}

}  // namespace
}  // namespace voxplore
