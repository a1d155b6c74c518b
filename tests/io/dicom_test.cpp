// DICOM series written by GDCM's own writer, read back: slices ordered by position (file names
// shuffled, InstanceNumbers in another order), spacing from the positions, rescale to data units
// in the narrowest type, orientations, the compressed transfer syntaxes, enhanced multi-frame,
// several series in one folder, a DICOMDIR; the same voxels as an NRRD bit for bit.
#include "io/dicom.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "dicom_writer.h"
#include "io/nrrd.h"
#include "io/spatial_unit.h"
#include "io/time_series.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::DicomSpec;
using test::TempDir;

/// An NRRD of the voxels writeDicomSeries writes, mapped by slope and intercept, as `type`.
std::string nrrdTwin(const DicomSpec& s, int slices, int base, double slope, double intercept,
                     const char* type, glm::dvec3 spacing, glm::dvec3 origin) {
  std::string voxels;
  for (int k = 0; k < slices; ++k)
    for (int j = 0; j < s.rows; ++j)
      for (int i = 0; i < s.columns; ++i) {
        const double v = slope * test::seriesValue(base, i, j, k) + intercept;
        if (std::string(type) == "float") {
          const float f = static_cast<float>(v);
          voxels.append(reinterpret_cast<const char*>(&f), 4);
        } else if (std::string(type) == "uint8") {
          voxels += static_cast<char>(static_cast<std::uint8_t>(v));
        } else {
          const auto x = static_cast<std::uint16_t>(static_cast<std::int32_t>(v));
          voxels.append(reinterpret_cast<const char*>(&x), 2);
        }
      }
  return format("NRRD0004\ntype: ", type, "\ndimension: 3\nsizes: ", s.columns, " ", s.rows, " ",
                slices, "\nspacings: ", spacing.x, " ", spacing.y, " ", spacing.z,
                "\nspace origin: (", origin.x, ",", origin.y, ",", origin.z,
                ")\nendian: little\nencoding: raw\n\n") +
         voxels;
}

/// A CT series: 12-bit unsigned stored values, intercept -1024 (Hounsfield units).
DicomSpec ctSpec() {
  DicomSpec s;
  s.isSigned = false;
  s.bitsStored = 12;
  s.slope = 1.0;
  s.intercept = -1024.0;
  return s;
}

TEST(Dicom, CtSeriesIsOrderedByPositionWithSpacingFromPositionsAndHounsfieldUnits) {
  TempDir dir;
  const DicomSpec s = ctSpec();
  test::writeDicomSeries(dir.path().string(), s, 6, 1.25, {-10, 20, -30});
  const Volume v = loadVolume(dir.path().string());
  EXPECT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(v.dims(), (Dims{5, 4, 6}));
  // PixelSpacing is row spacing then column spacing; SliceThickness (9) is not the spacing.
  EXPECT_DOUBLE_EQ(v.spacing().x, 0.5);
  EXPECT_DOUBLE_EQ(v.spacing().y, 0.7);
  EXPECT_NEAR(v.spacing().z, 1.25, 1e-12);
  EXPECT_EQ(v.origin(), glm::dvec3(-10, 20, -30));
  for (int k = 0; k < 6; ++k) EXPECT_EQ(v.at(3, 2, k), test::seriesValue(0, 3, 2, k) - 1024);
  const std::string twin = dir.file("twin.nrrd");
  test::writeBytes(twin, nrrdTwin(s, 6, 0, 1, -1024, "int16", v.spacing(), v.origin()));
  test::expectSameVoxels(v, readNrrd(twin));
  // One file of the series opens the whole series.
  test::expectSameVoxels(v, loadVolume(dir.file("IM3")));
  test::expectProbeMatches(probeVolume(dir.path().string()), v);
  for (const auto& n : v.notes()) EXPECT_EQ(n.find("Doe"), std::string::npos) << n;
}

TEST(Dicom, NumberedSliceFilesAreOneSeriesInMillimetresNotStepsInTime) {
  // Scanners name slices IM0001.dcm, IM0002.dcm, ...: the slices of one volume, never a
  // series of volumes over time.
  TempDir dir;
  for (const std::string& path :
       test::writeDicomSeries(dir.path().string(), ctSpec(), 6, 1.25, {0, 0, 0}, 0, "IM000"))
    std::filesystem::rename(path, path + ".dcm");
  EXPECT_FALSE(findNumberedSeries(dir.file("IM0003.dcm")));
  EXPECT_FALSE(findNumberedSeries(dir.path().string()));
  for (const std::string& path : {dir.path().string(), dir.file("IM0003.dcm")}) {
    EXPECT_EQ(describeTimeSeries(path).steps, 1u) << path;
    EXPECT_EQ(loadVolume(path).dims(), (Dims{5, 4, 6})) << path;
    EXPECT_EQ(spatialUnit(path), "mm") << path;  // the standard's unit, for the scale bar
  }
}

TEST(Dicom, IntegerStorageFollowsTheRescaleAndFloatWhereItCannot) {
  struct Case {
    bool isSigned;
    int bits;
    std::optional<double> slope, intercept;
    VoxelType expected;
    const char* nrrd;
  };
  const Case cases[] = {
      {false, 16, std::nullopt, std::nullopt, VoxelType::UInt16, "uint16"},
      {true, 16, std::nullopt, std::nullopt, VoxelType::Int16, "int16"},
      {false, 8, std::nullopt, std::nullopt, VoxelType::UInt8, "uint8"},
      {false, 8, -1.0, 255.0, VoxelType::UInt8, "uint8"},     // negative slope, still in range
      {true, 16, -1.0, 0.0, VoxelType::Float32, "float"},     // -(-32768) leaves int16
      {false, 16, 0.5, -3.25, VoxelType::Float32, "float"},   // fractional
      {false, 16, 1.0, -1024.0, VoxelType::Float32, "float"}  // 16-bit unsigned: beyond int16
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.nrrd);
    TempDir dir;
    DicomSpec s;
    s.isSigned = c.isSigned;
    s.bitsAllocated = c.bits;
    s.slope = c.slope;
    s.intercept = c.intercept;
    test::writeDicomSeries(dir.path().string(), s, 2, 2.0, {0, 0, 0}, 17);
    const Volume v = loadVolume(dir.path().string());
    EXPECT_EQ(v.type(), c.expected);
    const std::string twin = dir.file("twin.nrrd");
    test::writeBytes(twin, nrrdTwin(s, 2, 17, c.slope.value_or(1), c.intercept.value_or(0), c.nrrd,
                                    v.spacing(), v.origin()));
    test::expectSameVoxels(v, readNrrd(twin));
    test::expectProbeMatches(probeVolume(dir.path().string()), v);
  }
}

TEST(Dicom, WithoutPixelSpacingTheDetectorsSpacingOrOneMillimetreIsTakenWithANote) {
  test::TempDir dir;
  DicomSpec s;
  s.pixelSpacing.reset();
  s.imagerPixelSpacing = "0.3\\0.2";  // row spacing (y), column spacing (x)
  test::writeDicomSeries(dir.path().string(), s, 3, 2.0, glm::dvec3(0.0));
  Volume v = loadVolume(dir.path().string());
  EXPECT_EQ(v.spacing(), glm::dvec3(0.2, 0.3, 2.0));
  ASSERT_EQ(std::count_if(v.notes().begin(), v.notes().end(),
                          [](const std::string& n) {
                            return n.find("PixelSpacing (0028,0030) is missing") == 0;
                          }),
            1);  // once for the series, not per slice
  const auto note = std::find_if(v.notes().begin(), v.notes().end(), [](const std::string& n) {
    return n.find("PixelSpacing (0028,0030) is missing") == 0;
  });
  EXPECT_NE(note->find("ImagerPixelSpacing (0018,1164), the spacing at the detector"),
            std::string::npos)
      << *note;

  test::TempDir plain;
  s.imagerPixelSpacing.reset();
  test::writeDicomSeries(plain.path().string(), s, 3, 2.0, glm::dvec3(0.0));
  v = loadVolume(plain.path().string());
  EXPECT_EQ(v.spacing(), glm::dvec3(1.0, 1.0, 2.0));
  EXPECT_NE(std::find_if(v.notes().begin(), v.notes().end(),
                         [](const std::string& n) {
                           return n.find("1 mm is taken: lengths are in pixels") !=
                                  std::string::npos;
                         }),
            v.notes().end());
}

TEST(Dicom, CopiesOfOneImageInAFolderAreReadOnceWithANote) {
  test::TempDir dir;
  const auto files = test::writeDicomSeries(dir.path().string(), ctSpec(), 4, 2.0, {});
  test::TempDir plain;
  test::writeDicomSeries(plain.path().string(), ctSpec(), 4, 2.0, {});
  // The same image twice more: a plain copy and one in another transfer syntax.
  std::filesystem::copy_file(files[1], dir.file("copy.dcm"));
  std::filesystem::copy_file(files[2], dir.file("rle.dcm"));
  test::recompressDicom(dir.file("rle.dcm"), "1.2.840.10008.1.2.5");
  const Volume v = loadVolume(dir.path().string());
  test::expectSameVoxels(v, loadVolume(plain.path().string()));
  const auto note = std::find_if(v.notes().begin(), v.notes().end(), [](const std::string& n) {
    return n.find("an image another file holds (the same SOPInstanceUID") != std::string::npos;
  });
  ASSERT_NE(note, v.notes().end());
  EXPECT_EQ(note->rfind("2 files hold", 0), 0u) << *note;
  // Opening the copy itself keeps the copy (the file named) and leaves out its original.
  const Volume one = loadVolume(dir.file("copy.dcm"));
  test::expectSameVoxels(one, v);
  EXPECT_NE(std::find_if(one.notes().begin(), one.notes().end(),
                         [&](const std::string& n) {
                           return n.find(std::filesystem::path(files[1]).filename().string() +
                                         " repeats copy.dcm") != std::string::npos;
                         }),
            one.notes().end());
}

TEST(Dicom, SignedValuesBelowZeroAndBitsAboveBitsStoredMasked) {
  TempDir dir;
  DicomSpec s;
  s.bitsStored = 12;
  s.values = {-2048, -1, 0, 2047, 4096 + 5, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  test::writeDicom(dir.file("a.dcm"), s);
  const Volume v = loadVolume(dir.file("a.dcm"));
  EXPECT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(v.at(0, 0, 0), -2048);
  EXPECT_EQ(v.at(1, 0, 0), -1);
  EXPECT_EQ(v.at(3, 0, 0), 2047);
  EXPECT_EQ(v.at(4, 0, 0), 5);  // bit 12 is not part of the value
}

TEST(Dicom, ObliqueOrientationIsAppliedAsARotation) {
  TempDir dir;
  DicomSpec s = ctSpec();
  const double c = std::sqrt(0.75), h = 0.5;                 // 30 degrees about z
  s.orientation = std::array<double, 6>{c, h, 0, 0, 0, -1};  // normal (-h, c, 0)
  test::writeDicomSeries(dir.path().string(), s, 3, 2.0, {5, 6, 7});
  const Volume v = loadVolume(dir.path().string());
  // Row, column and normal already make a rotation: no axis is reversed (model section 1).
  EXPECT_EQ(v.origin(), glm::dvec3(5, 6, 7));
  EXPECT_NEAR(v.spacing().z, 2.0, 1e-9);
  EXPECT_EQ(v.at(1, 2, 2), test::seriesValue(0, 1, 2, 2) - 1024);
  ASSERT_TRUE(v.oriented());
  EXPECT_EQ(v.patientAxes(), PatientAxes::LPS);
  const glm::dvec3 row(c, h, 0), column(0, 0, -1), normal(-h, c, 0);
  EXPECT_LT(glm::length(v.direction()[0] - row), 1e-9);
  EXPECT_LT(glm::length(v.direction()[1] - column), 1e-9);
  EXPECT_LT(glm::length(v.direction()[2] - normal), 1e-9);
  // Voxel (1, 2, 2) lies where the third slice's position and the pixel spacing put it.
  const glm::dvec3 expected =
      glm::dvec3(5, 6, 7) + 2 * 2.0 * normal + 1 * v.spacing().x * row + 2 * v.spacing().y * column;
  EXPECT_LT(glm::length(v.worldPoint(v.origin() + glm::dvec3(1, 2, 2) * v.spacing()) - expected),
            1e-9);
  for (const auto& n : v.notes()) EXPECT_EQ(n.find("not applied"), std::string::npos) << n;
  const VolumeHeader header = probeVolume(dir.path().string());
  ASSERT_TRUE(header.direction.has_value());
  EXPECT_EQ(*header.direction, v.direction());
  EXPECT_EQ(header.origin, v.origin());
  const auto list = listDicomSeries(dir.path().string());
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].orientation, "oblique (closest to coronal)");
}

TEST(Dicom, AxisAlignedNegativeAxesAreFlippedSoSpacingStaysPositive) {
  TempDir dir;
  DicomSpec s = ctSpec();
  s.orientation = std::array<double, 6>{-1, 0, 0, 0, 1, 0};  // normal (0, 0, -1)
  test::writeDicomSeries(dir.path().string(), s, 3, 2.0, {100, 0, 50});
  const Volume v = loadVolume(dir.path().string());
  // x runs from 100 down to 98 in the file: flipped, the origin is at 98; z likewise.
  EXPECT_DOUBLE_EQ(v.origin().x, 100 - 4 * 0.5);
  EXPECT_NEAR(v.origin().z, 50 - 2 * 2.0, 1e-9);
  EXPECT_EQ(v.at(0, 1, 0), test::seriesValue(0, 4, 1, 2) - 1024);
  EXPECT_FALSE(probeVolume(dir.path().string()).direction.has_value());
  test::expectProbeMatches(probeVolume(dir.path().string()), v);
}

TEST(Dicom, CompressedTransferSyntaxesDecodeToTheSameVoxels) {
  // Every lossless syntax GDCM encodes in this build; JPEG 2000 needs at least 32 x 32 pixels
  // (GDCM's encoder fails on smaller images).
  const char* syntaxes[] = {"1.2.840.10008.1.2.4.70", "1.2.840.10008.1.2.4.57",
                            "1.2.840.10008.1.2.4.80", "1.2.840.10008.1.2.4.90",
                            "1.2.840.10008.1.2.5",    "1.2.840.10008.1.2.1.99"};
  for (const bool isSigned : {false, true}) {
    DicomSpec s = ctSpec();
    s.isSigned = isSigned;
    s.columns = 40;
    s.rows = 33;
    TempDir plain;
    test::writeDicomSeries(plain.path().string(), s, 3, 1.0, {0, 0, 0}, isSigned ? -600 : 0);
    const Volume reference = loadVolume(plain.path().string());
    EXPECT_FALSE(probeVolume(plain.path().string()).compressed);
    for (const char* ts : syntaxes) {
      SCOPED_TRACE(ts);
      TempDir dir;
      for (const auto& f :
           test::writeDicomSeries(dir.path().string(), s, 3, 1.0, {0, 0, 0}, isSigned ? -600 : 0))
        test::recompressDicom(f, ts);
      const Volume v = loadVolume(dir.path().string());
      test::expectSameVoxels(v, reference);
      EXPECT_TRUE(probeVolume(dir.path().string()).compressed);
    }
  }
}

TEST(Dicom, EnhancedMultiFrameUsesPerFramePositions) {
  TempDir dir;
  DicomSpec s = ctSpec();
  s.frames = 4;
  // Frames stored in the order 2, 0, 3, 1 along z.
  const int order[] = {2, 0, 3, 1};
  for (int f = 0; f < 4; ++f) {
    s.framePositions.push_back({1, 2, 3 + 1.5 * order[f]});
    for (int j = 0; j < s.rows; ++j)
      for (int i = 0; i < s.columns; ++i) s.values.push_back(test::seriesValue(0, i, j, order[f]));
  }
  test::writeDicom(dir.file("enhanced.dcm"), s);
  const Volume v = loadVolume(dir.file("enhanced.dcm"));
  EXPECT_EQ(v.dims(), (Dims{5, 4, 4}));
  EXPECT_NEAR(v.spacing().z, 1.5, 1e-12);
  EXPECT_EQ(v.origin(), glm::dvec3(1, 2, 3));
  for (int k = 0; k < 4; ++k) EXPECT_EQ(v.at(2, 3, k), test::seriesValue(0, 2, 3, k) - 1024);
}

TEST(Dicom, TwoSeriesInOneFolderAreListedAndChosenByUidOrIndex) {
  TempDir dir;
  DicomSpec a = ctSpec();
  a.seriesNumber = 2;
  a.seriesDescription = "soft tissue";
  DicomSpec b;
  b.seriesUid = "1.2.826.0.1.3680043.2.1125.1.2";
  b.seriesNumber = 1;
  b.modality = "MR";
  b.seriesDescription = "T1";
  test::writeDicomSeries(dir.path().string(), a, 3, 1.0, {0, 0, 0}, 0, "A");
  test::writeDicomSeries(dir.path().string(), b, 5, 2.0, {0, 0, 0}, 7, "B");
  const auto list = listDicomSeries(dir.path().string());
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].description, "T1");  // SeriesNumber order
  EXPECT_EQ(list[0].modality, "MR");
  EXPECT_EQ(list[0].slices, 5);
  EXPECT_EQ(list[0].dims, (Dims{5, 4, 5}));
  EXPECT_EQ(list[0].patientName, "Doe^Jane");
  EXPECT_EQ(list[1].uid, a.seriesUid);
  EXPECT_EQ(list[1].orientation, "axial");
  EXPECT_TRUE(list[1].problem.empty()) << list[1].problem;
  const std::string message = test::errorOf([&] { loadVolume(dir.path().string()); });
  EXPECT_NE(message.find("holds 2 DICOM series; choose one with --series"), std::string::npos)
      << message;
  LoadOptions o;
  o.series = a.seriesUid;
  const Volume va = loadVolume(dir.path().string(), o);
  EXPECT_EQ(va.dims()[2], 3);
  o.series = "1";
  const Volume vb = loadVolume(dir.path().string(), o);
  EXPECT_EQ(vb.dims()[2], 5);
  EXPECT_EQ(vb.at(1, 1, 4), test::seriesValue(7, 1, 1, 4));
  o.series = "3";
  EXPECT_NE(test::errorOf([&] { loadVolume(dir.path().string(), o); }).find("[1, 2]"),
            std::string::npos);
  // One file opens its own series only.
  EXPECT_EQ(loadVolume(dir.file("B0")).dims()[2], 5);
}

TEST(Dicom, DicomdirListsTheSeriesFiles) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "S1");
  const auto files =
      test::writeDicomSeries((dir.path() / "S1").string(), ctSpec(), 3, 1.0, {0, 0, 0}, 0, "IM");
  std::vector<std::string> rel;
  for (const auto& f : files) rel.push_back(std::filesystem::relative(f, dir.path()).string());
  test::writeDicomdir(dir.path().string(), rel);
  const Volume v = loadVolume(dir.file("DICOMDIR"));
  EXPECT_EQ(v.dims(), (Dims{5, 4, 3}));
  EXPECT_EQ(v.at(4, 3, 2), test::seriesValue(0, 4, 3, 2) - 1024);
  test::expectSameVoxels(v, loadVolume(dir.path().string()));
}

}  // namespace
}  // namespace voxplore
