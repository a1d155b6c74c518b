// VTK legacy (.vtk) and XML ImageData (.vti) files, written here as VTK writes them, read back
// bit for bit as the same values written as NRRD and read by the NRRD reader.
#include "io/vtk.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "io/volume_io.h"
#include "test_util.h"
#include "vtk_writer.h"

namespace voxplore {
namespace {

using test::TempDir;
using test::VtiOptions;
using test::VtkGrid;

/// The file loads as the NRRD of the same values does: dims, type, spacing, origin, every
/// voxel's bits and the notes; its probe agrees.
void expectSameAsNrrd(const TempDir& dir, const std::string& name, const std::string& bytes,
                      const VtkGrid& g, const test::VtkArrayData& a) {
  SCOPED_TRACE(name);
  const std::string path = dir.file(name), nrrd = dir.file("same.nrrd");
  test::writeBytes(path, bytes);
  test::writeBytes(nrrd, test::nrrdOf(g, a));
  const Volume expected = loadVolume(nrrd);
  Volume v;
  ASSERT_NO_THROW(v = loadVolume(path)) << test::errorOf([&] { loadVolume(path); });
  test::expectProbeMatches(probeVolume(path), v);
  EXPECT_EQ(probeVolume(path).origin, v.origin());
  test::expectSameVoxels(v, expected);
  EXPECT_EQ(v.notes(), expected.notes());
}

TEST(Vtk, LegacyFilesOfEveryTypeAsciiAndBinaryReadAsTheirNrrd) {
  TempDir dir;
  const VtkGrid g;
  for (const auto& t : test::vtkTypes()) {
    if (!*t.legacy) continue;
    const auto a = test::vtkRamp("density", t, 60);
    for (bool binary : {false, true})
      expectSameAsNrrd(dir, std::string(t.legacy) + (binary ? "-bin" : "-ascii") + ".vtk",
                       test::vtkLegacyFile(g, {a}, binary), g, a);
  }
}

TEST(Vtk, VtiFilesOfEveryTypeAndEncodingReadAsTheirNrrd) {
  TempDir dir;
  const VtkGrid g;
  for (const auto& t : test::vtkTypes()) {
    const auto a = test::vtkRamp("density", t, 60);
    VtiOptions ascii;
    ascii.format = "ascii";
    expectSameAsNrrd(dir, std::string(t.xml) + "-ascii.vti", test::vtiFile(g, {a}, ascii), g, a);
    for (const char* format : {"binary", "appended"})
      for (bool base64 : {false, true})
        for (bool zlib : {false, true})
          for (bool u64 : {false, true})
            for (bool big : {false, true}) {
              if (std::string(format) == "binary" && !base64) continue;
              VtiOptions o;
              o.format = format;
              o.base64 = base64;
              o.zlib = zlib;
              o.uint64Header = u64;
              o.bigEndian = big;
              o.blockSize = 7 * t.size;  // several blocks and a partial last one
              const std::string name = std::string(t.xml) + "-" + format + (base64 ? "-b64" : "") +
                                       (zlib ? "-zlib" : "") + (u64 ? "-u64" : "") +
                                       (big ? "-be" : "") + ".vti";
              expectSameAsNrrd(dir, name, test::vtiFile(g, {a}, o), g, a);
            }
  }
}

TEST(Vtk, VtiBlocksThatDivideTheDataEvenlyAndOneBase64StreamRead) {
  TempDir dir;
  const VtkGrid g;
  const auto a = test::vtkRamp("v", test::vtkTypes()[2], 60);  // 120 bytes
  VtiOptions o;
  o.zlib = true;
  o.blockSize = 40;  // three full blocks: the last block size is 0
  expectSameAsNrrd(dir, "even.vti", test::vtiFile(g, {a}, o), g, a);
  o.zlib = false;
  o.format = "binary";
  o.headerApart = false;  // the header and the data in one base64 stream
  expectSameAsNrrd(dir, "onestream.vti", test::vtiFile(g, {a}, o), g, a);
  o.format = "appended";
  o.base64 = true;
  expectSameAsNrrd(dir, "onestream-appended.vti", test::vtiFile(g, {a}, o), g, a);
}

TEST(Vtk, TheArrayIsChosenByNameOrScalarsOrFirst) {
  TempDir dir;
  const VtkGrid g;
  const auto first = test::vtkRamp("first", test::vtkTypes()[0], 60);
  const auto second = test::vtkRamp("second", test::vtkTypes()[3], 60, 5);
  for (bool binary : {false, true}) {
    const std::string path = dir.file(binary ? "two-bin.vtk" : "two.vtk");
    test::writeBytes(path, test::vtkLegacyFile(g, {first, second}, binary));
    EXPECT_EQ(loadVolume(path).type(), VoxelType::UInt8);
    LoadOptions o;
    o.dataset = "second";
    EXPECT_EQ(loadVolume(path, o).type(), VoxelType::Int16);
    EXPECT_EQ(probeVolume(path, o).storedAs, VoxelType::Int16);
    const VtkDescription d = describeVtkLegacy(path, "second");
    ASSERT_EQ(d.arrays.size(), 2u);
    EXPECT_EQ(d.arrays[1].name, "second");
    EXPECT_EQ(d.array, "second");
    EXPECT_EQ(d.encoding, binary ? "binary, big-endian" : "ascii");
    o.dataset = "third";
    EXPECT_EQ(test::errorOf([&] { loadVolume(path, o); }),
              std::string(binary ? "two-bin.vtk" : "two.vtk") +
                  ": no point array is named 'third' (the file has first, second)");
  }
  const std::string vti = dir.file("two.vti");
  VtiOptions o;
  o.scalars = "second";
  o.zlib = true;
  test::writeBytes(vti, test::vtiFile(g, {first, second}, o));
  EXPECT_EQ(loadVolume(vti).type(), VoxelType::Int16);
  LoadOptions lo;
  lo.dataset = "first";
  EXPECT_EQ(loadVolume(vti, lo).type(), VoxelType::UInt8);
  const VtkDescription d = describeVti(vti);
  EXPECT_EQ(d.array, "second");
  EXPECT_EQ(d.arrays.size(), 2u);
  EXPECT_EQ(d.encoding, "appended raw, zlib, UInt32 header, little-endian");
  EXPECT_TRUE(d.header.compressed);
}

TEST(Vtk, ExtentOffsetsPlaceTheOriginAndARotationIsApplied) {
  TempDir dir;
  const VtkGrid g;
  const auto a = test::vtkRamp("v", test::vtkTypes()[0], 60);
  VtiOptions o;
  o.extentStart[0] = 10;
  o.extentStart[2] = -4;
  expectSameAsNrrd(dir, "offset.vti", test::vtiFile(g, {a}, o), g, a);
  o.direction = "1 0 0 0 1 0 0 0 1";
  expectSameAsNrrd(dir, "identity.vti", test::vtiFile(g, {a}, o), g, a);
  // Row-major: index axis 0 runs along world y, axis 1 along -x (a rotation about z).
  o.direction = "0 -1 0 1 0 0 0 0 1";
  const std::string path = dir.file("rotated.vti");
  test::writeBytes(path, test::vtiFile(g, {a}, o));
  const Volume v = loadVolume(path);
  EXPECT_TRUE(v.notes().empty());
  ASSERT_TRUE(v.oriented());
  EXPECT_EQ(v.direction()[0], glm::dvec3(0, 1, 0));
  EXPECT_EQ(v.direction()[1], glm::dvec3(-1, 0, 0));
  // The extent's start is along the rotated axes: voxel 0 sits at Origin + D (10 sx, 0, -4 sz),
  // where the writer's Origin is the grid's origin less (10 sx, 0, -4 sz).
  const glm::dvec3 origin(g.origin[0] - 10 * g.spacing[0], g.origin[1],
                          g.origin[2] + 4 * g.spacing[2]);
  const glm::dvec3 start = v.worldPoint(v.origin());
  EXPECT_NEAR(start.x, origin.x, 1e-12);
  EXPECT_NEAR(start.y, origin.y + 10 * g.spacing[0], 1e-12);
  EXPECT_NEAR(start.z, origin.z - 4 * g.spacing[2], 1e-12);
}

TEST(Vtk, DetectionByContentWithoutTheExtension) {
  TempDir dir;
  const VtkGrid g;
  const auto a = test::vtkRamp("v", test::vtkTypes()[0], 60);
  test::writeBytes(dir.file("legacy.dat.x"), test::vtkLegacyFile(g, {a}, true));
  test::writeBytes(dir.file("xml.x"), test::vtiFile(g, {a}, {}));
  EXPECT_EQ(detectVolumeFormat(dir.file("legacy.dat.x"), false), VolumeFormat::VtkLegacy);
  EXPECT_EQ(detectVolumeFormat(dir.file("xml.x"), false), VolumeFormat::VtkImageData);
  EXPECT_EQ(loadVolume(dir.file("xml.x")).dims(), g.dims);
  const auto exts = supportedVolumeExtensions();
  EXPECT_NE(std::find(exts.begin(), exts.end(), ".vtk"), exts.end());
  EXPECT_NE(std::find(exts.begin(), exts.end(), ".vti"), exts.end());
}

TEST(Vtk, FilesWithoutAReadablePointArrayAreRefusedWithASentence) {
  TempDir dir;
  const VtkGrid g;
  const auto a = test::vtkRamp("v", test::vtkTypes()[0], 60);
  auto errorFor = [&](const std::string& name, const std::string& bytes) {
    test::writeBytes(dir.file(name), bytes);
    return test::errorOf([&] { loadVolume(dir.file(name)); });
  };
  EXPECT_EQ(errorFor("cells.vtk",
                     "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\n"
                     "DIMENSIONS 2 2 2\nCELL_DATA 1\nSCALARS c float\nLOOKUP_TABLE default\n1\n"),
            "cells.vtk: the file has CELL_DATA only; the volume's values must be on points "
            "(POINT_DATA)");
  EXPECT_EQ(errorFor("cells.vti", test::vtiFile(g, {}, {}, {a})),
            "cells.vti: the file has CellData only; the volume's values must be on points "
            "(PointData)");
  auto vec = a;
  vec.components = 3;
  vec.bytes += vec.bytes + vec.bytes;
  vec.ascii += " " + vec.ascii + " " + vec.ascii;
  EXPECT_EQ(errorFor("vec.vtk", test::vtkLegacyFile(g, {vec}, true)),
            "vec.vtk: array v has 3 components; Voxplore reads scalar arrays of 1 component");
  EXPECT_EQ(errorFor("vec.vti", test::vtiFile(g, {vec}, {})),
            "vec.vti: DataArray 'v' has 3 components; Voxplore reads scalar arrays of 1 "
            "component");
  EXPECT_EQ(errorFor("grid.vtk",
                     "# vtk DataFile Version 3.0\nt\nASCII\nDATASET "
                     "STRUCTURED_GRID\nDIMENSIONS 2 2 2\n"),
            "grid.vtk: DATASET = 'STRUCTURED_GRID'; Voxplore reads STRUCTURED_POINTS (image "
            "data) only");
  EXPECT_EQ(errorFor("bit.vtk",
                     "# vtk DataFile Version 3.0\nt\nASCII\nDATASET "
                     "STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 8\nSCALARS b "
                     "bit\nLOOKUP_TABLE default\n0 1 0 1 0 1 0 1\n"),
            "bit.vtk: array b type = 'bit' is not one Voxplore reads (unsigned_char, char, "
            "unsigned_short, short, unsigned_int, int, float, double)");
  std::string twoPieces = test::vtiFile(g, {a}, {});
  const auto piece = twoPieces.find("    <Piece");
  const auto end = twoPieces.find("</Piece>") + 9;
  twoPieces.insert(end, twoPieces.substr(piece, end - piece));
  EXPECT_EQ(errorFor("pieces.vti", twoPieces),
            "pieces.vti: ImageData has several Pieces; Voxplore reads a single Piece");
}

TEST(Vtk, LoadingReportsProgressAndCancels) {
  TempDir dir;
  VtkGrid g;
  g.dims = {64, 64, 32};
  const auto a = test::vtkRamp("v", test::vtkTypes()[8], 64 * 64 * 32);
  VtiOptions o;
  o.zlib = true;
  o.blockSize = 32768;
  for (const std::string& name : {std::string("p.vti"), std::string("p.vtk")}) {
    const std::string path = dir.file(name);
    test::writeBytes(
        path, name == "p.vti" ? test::vtiFile(g, {a}, o) : test::vtkLegacyFile(g, {a}, true));
    LoadOptions lo;
    int calls = 0;
    lo.progress = [&](double) {
      ++calls;
      return false;
    };
    EXPECT_EQ(test::errorOf([&] { loadVolume(path, lo); }), "loading cancelled") << name;
    EXPECT_EQ(calls, 1);
    calls = 0;
    lo.progress = [&](double) { return ++calls > 0; };
    EXPECT_NO_THROW(loadVolume(path, lo));
    EXPECT_GE(calls, name == "p.vti" ? 16 : 1);  // the .vti reports after each block
  }
}

}  // namespace
}  // namespace voxplore
