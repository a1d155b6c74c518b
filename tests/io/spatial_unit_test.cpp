#include "io/spatial_unit.h"

#include <gtest/gtest.h>

#include "io/nifti_writer.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

/// A 4x3x2 uint8 NIfTI-1 file whose xyzt_units byte is `units`.
void writeNiftiWithUnits(const std::string& path, char units, bool gzip = false) {
  const std::string payload(24, '\1');
  if (gzip) {
    std::string bytes = test::niftiHeaderBytes(test::NiftiHeader{});
    bytes[123] = units;
    test::gzipFile(path, bytes + payload);
    return;
  }
  std::string bytes = test::niftiHeaderBytes(test::NiftiHeader{});
  bytes[123] = units;
  test::writeBytes(path, bytes + payload);
}

TEST(SpatialUnit, NiftiSaysItsUnitAndMillimetresWhenUnknown) {
  test::TempDir dir;
  writeNiftiWithUnits(dir.file("mm.nii"), 2);
  writeNiftiWithUnits(dir.file("mm-time.nii"), 2 | 8);  // seconds in the temporal bits
  writeNiftiWithUnits(dir.file("um.nii"), 3);
  writeNiftiWithUnits(dir.file("m.nii"), 1);
  writeNiftiWithUnits(dir.file("unknown.nii"), 0);
  writeNiftiWithUnits(dir.file("um.nii.gz"), 3, true);
  EXPECT_EQ(spatialUnit(dir.file("mm.nii")), "mm");
  EXPECT_EQ(spatialUnit(dir.file("mm-time.nii")), "mm");
  EXPECT_EQ(spatialUnit(dir.file("um.nii")), "\u00b5m");
  EXPECT_EQ(spatialUnit(dir.file("m.nii")), "m");
  EXPECT_EQ(spatialUnit(dir.file("unknown.nii")), "mm");
  EXPECT_EQ(spatialUnit(dir.file("um.nii.gz")), "\u00b5m");
  // The files are volumes Voxplore reads (the byte patched is the unit, nothing else).
  EXPECT_EQ(loadVolume(dir.file("um.nii")).dims(), (Dims{4, 3, 2}));
}

TEST(SpatialUnit, NrrdSaysItsSpaceUnitsOrAnAnatomicalSpace) {
  test::TempDir dir;
  const std::string head = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";
  const std::string data(8, '\1');
  test::writeBytes(dir.file("units.nrrd"), head +
                                               "space dimension: 3\nspace units: \"um\" \"um\" "
                                               "\"um\"\nspace directions: (1,0,0) (0,1,0) "
                                               "(0,0,1)\n\n" +
                                               data);
  test::writeBytes(dir.file("cm.nrrd"), head +
                                            "space dimension: 3\nspace units: \"cm\" \"cm\" "
                                            "\"cm\"\n\n" +
                                            data);
  test::writeBytes(dir.file("lps.nrrd"), head + "space: left-posterior-superior\n\n" + data);
  test::writeBytes(dir.file("ras.nrrd"), head + "space: RAS\r\n\r\n" + data);
  test::writeBytes(dir.file("plain.nrrd"), head + "spacings: 1 1 1\n\n" + data);
  // Text after the header is data, not fields.
  test::writeBytes(dir.file("late.nrrd"), head + "\nspace: RAS\n");
  EXPECT_EQ(spatialUnit(dir.file("units.nrrd")), "\u00b5m");
  EXPECT_EQ(spatialUnit(dir.file("cm.nrrd")), "cm");
  EXPECT_EQ(spatialUnit(dir.file("lps.nrrd")), "mm");
  EXPECT_EQ(spatialUnit(dir.file("ras.nrrd")), "mm");
  EXPECT_EQ(spatialUnit(dir.file("plain.nrrd")), "");
  EXPECT_EQ(spatialUnit(dir.file("late.nrrd")), "");
  // Voxplore's own NRRD writer names no space.
  writeNrrd(test::makeVolume({3, 3, 3}, [](int, int, int) { return 1.0; }), dir.file("own.nrrd"));
  EXPECT_EQ(spatialUnit(dir.file("own.nrrd")), "");
}

TEST(SpatialUnit, OtherFilesSayNothingAndNeverThrow) {
  test::TempDir dir;
  test::writeBytes(dir.file("scan.raw"), std::string(64, '\0'));
  EXPECT_EQ(spatialUnit(dir.file("scan.raw")), "");
  EXPECT_EQ(spatialUnit(dir.file("missing.nii")), "");
  test::writeBytes(dir.file("short.nii"), "abc");
  EXPECT_EQ(spatialUnit(dir.file("short.nii")), "");
  EXPECT_EQ(spatialUnit(kBuiltinSamplePath), "");
}

TEST(SpatialUnit, MetaImageWithAnAnatomicalOrientationIsInMillimetres) {
  test::TempDir dir;
  const std::string head = "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\n";
  const std::string tail =
      "ElementType = MET_UCHAR\nElementDataFile = LOCAL\n" + std::string(8, '\1');
  test::writeBytes(dir.file("rai.mha"), head + "AnatomicalOrientation = RAI\n" + tail);
  test::writeBytes(dir.file("plain.mha"), head + tail);
  EXPECT_EQ(spatialUnit(dir.file("rai.mha")), "mm");
  EXPECT_EQ(spatialUnit(dir.file("plain.mha")), "");
  EXPECT_EQ(loadVolume(dir.file("rai.mha")).dims(), (Dims{2, 2, 2}));
}

}  // namespace
}  // namespace voxplore
