// MetaImage files as ITK writes them, read back bit for bit as the same voxels written as NRRD
// and read by the NRRD reader: every element type, both byte orders, raw and zlib, .mha with the
// data after the header and .mhd with data files (one, a LIST, a pattern, in another folder).
#include "io/metaimage.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "io/volume_io.h"
#include "metaimage_writer.h"
#include "sample_files.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::MetaType;
using test::TempDir;

/// prefix + k + suffix (appended piecewise: GCC 12 warns falsely on a + b + c here).
std::string named(const std::string& prefix, int k, const std::string& suffix = "") {
  std::string s = prefix;
  s.append(std::to_string(k)).append(suffix);
  return s;
}

const char* kGeometry = "ElementSpacing = 0.5 0.75 2\nOffset = 1 -2 3\n";

/// The same voxels as an attached NRRD.
std::string nrrdTwin(const MetaType& t, const std::string& voxels, bool bigEndian, bool gzip) {
  std::string h = std::string("NRRD0004\ntype: ") + t.nrrd +
                  "\ndimension: 3\nsizes: 5 4 3\nspacings: 0.5 0.75 2\n"
                  "space origin: (1,-2,3)\nendian: " +
                  (bigEndian ? "big" : "little") + "\nencoding: " + (gzip ? "gzip" : "raw") +
                  "\n\n";
  return h + (gzip ? test::gzipBytes(voxels) : voxels);
}

void expectSameVolume(const Volume& a, const Volume& b) {
  test::expectSameVoxels(a, b);
  EXPECT_EQ(a.minValue(), b.minValue());
  EXPECT_EQ(a.maxValue(), b.maxValue());
  EXPECT_EQ(a.notes(), b.notes());
}

std::string msb(bool bigEndian) {
  return std::string("BinaryData = True\nBinaryDataByteOrderMSB = ") +
         (bigEndian ? "True" : "False") + "\n";
}

TEST(MetaImage, EveryElementTypeByteOrderAndCompressionReadsAsTheSameNrrd) {
  TempDir dir;
  for (const MetaType& t : test::metaTypes())
    for (bool big : {false, true})
      for (bool z : {false, true}) {
        SCOPED_TRACE(std::string(t.met) + (big ? " MSB" : " LSB") + (z ? " zlib" : " raw"));
        const std::string voxels = test::typedRamp(t, 60, big);
        const std::string payload = z ? test::zlibBytes(voxels) : voxels;
        std::string extra = msb(big) + kGeometry;
        if (z)
          extra += "CompressedData = True\nCompressedDataSize = " + std::to_string(payload.size()) +
                   "\n";
        test::writeBytes(dir.file("v.nrrd"), nrrdTwin(t, voxels, big, z));
        const Volume twin = loadVolume(dir.file("v.nrrd"));
        // Attached: .mha with LOCAL data.
        test::writeBytes(dir.file("v.mha"),
                         test::metaHeader(t.met, "5 4 3", "LOCAL", extra) + payload);
        const Volume mha = loadVolume(dir.file("v.mha"));
        expectSameVolume(mha, twin);
        const VolumeHeader h = probeVolume(dir.file("v.mha"));
        test::expectProbeMatches(h, mha);
        EXPECT_EQ(h.format, "MetaImage");
        EXPECT_EQ(h.compressed, z);
        EXPECT_EQ(h.origin, mha.origin());
        // Detached: .mhd and its .raw or .zraw.
        const std::string data = z ? "v.zraw" : "v.raw";
        test::writeBytes(dir.file(data), payload);
        test::writeBytes(dir.file("v.mhd"), test::metaHeader(t.met, "5 4 3", data, extra));
        expectSameVolume(loadVolume(dir.file("v.mhd")), twin);
        EXPECT_EQ(probeVolume(dir.file("v.mhd")).dataFiles, data);
      }
}

TEST(MetaImage, ElementByteOrderMsbAndElementSizeAreReadAsTheirAliases) {
  TempDir dir;
  const MetaType& t = test::metaTypes()[3];  // MET_SHORT
  test::writeBytes(dir.file("v.nrrd"), nrrdTwin(t, test::typedRamp(t, 60, true), true, false));
  test::writeBytes(dir.file("v.mha"),
                   test::metaHeader(t.met, "5 4 3", "LOCAL",
                                    "ElementByteOrderMSB = True\nElementSize = 0.5 0.75 2\n"
                                    "Origin = 1 -2 3\n") +
                       test::typedRamp(t, 60, true));
  expectSameVolume(loadVolume(dir.file("v.mha")), loadVolume(dir.file("v.nrrd")));
  // ElementSpacing wins over ElementSize; Position is the origin too.
  test::writeBytes(dir.file("w.mha"),
                   test::metaHeader("MET_UCHAR", "5 4 3", "LOCAL",
                                    "ElementSize = 9 9 9\nElementSpacing = 1 2 3\n"
                                    "Position = 4 5 6\n") +
                       std::string(60, '\1'));
  const Volume w = loadVolume(dir.file("w.mha"));
  EXPECT_EQ(w.spacing(), glm::dvec3(1, 2, 3));
  EXPECT_EQ(w.origin(), glm::dvec3(4, 5, 6));
}

/// The voxels of a 5 x 4 x 3 MET_USHORT volume, and the NRRD reader's volume of them.
struct Slices {
  MetaType type = test::metaTypes()[2];
  std::string voxels = test::typedRamp(type, 60, false);
  std::string slice(int k) const { return voxels.substr(std::size_t(k) * 40, 40); }
};

TEST(MetaImage, ListAndPatternSliceFilesReadAsOneVolume) {
  TempDir dir;
  const Slices s;
  test::writeBytes(dir.file("v.nrrd"), nrrdTwin(s.type, s.voxels, false, false));
  const Volume twin = loadVolume(dir.file("v.nrrd"));
  for (bool z : {false, true}) {
    SCOPED_TRACE(z ? "zlib" : "raw");
    const std::string extra = std::string(kGeometry) + (z ? "CompressedData = True\n" : "");
    std::filesystem::create_directories(dir.path() / "slices");
    for (int k = 0; k < 3; ++k) {
      const std::string bytes = z ? test::zlibBytes(s.slice(k)) : s.slice(k);
      test::writeBytes(dir.file(named("slices/s", k, ".raw")), bytes);
      test::writeBytes(dir.file(named("slices/p00", 2 * k + 1, ".raw")), bytes);
    }
    // LIST: the file names follow ElementDataFile, one a line.
    for (const std::string list : {"LIST", "LIST 2D", "LIST 2"}) {
      test::writeBytes(dir.file("list.mhd"),
                       test::metaHeader(s.type.met, "5 4 3", list, extra) +
                           "slices/s0.raw\nslices/s1.raw\r\n  slices/s2.raw  \n");
      expectSameVolume(loadVolume(dir.file("list.mhd")), twin);
    }
    EXPECT_EQ(probeVolume(dir.file("list.mhd")).dataFiles,
              "LIST of 3 files: slices/s0.raw ... slices/s2.raw");
    // A printf pattern with first, last and step.
    test::writeBytes(dir.file("pattern.mhd"),
                     test::metaHeader(s.type.met, "5 4 3", "slices/p%03d.raw 1 5 2", extra));
    expectSameVolume(loadVolume(dir.file("pattern.mhd")), twin);
    EXPECT_EQ(probeVolume(dir.file("pattern.mhd")).dataFiles,
              "3 files slices/p%03d.raw, 1 to 5 step 2");
  }
  // A pattern with a first number only counts up by one.
  for (int k = 0; k < 3; ++k) test::writeBytes(dir.file(named("q", k + 7)), s.slice(k));
  test::writeBytes(dir.file("q.mhd"), test::metaHeader(s.type.met, "5 4 3", "q%d 7", kGeometry));
  expectSameVolume(loadVolume(dir.file("q.mhd")), twin);
}

TEST(MetaImage, HeaderSizeSkipsBytesOrTakesTheEndOfEachFile) {
  TempDir dir;
  const Slices s;
  test::writeBytes(dir.file("v.nrrd"), nrrdTwin(s.type, s.voxels, false, false));
  const Volume twin = loadVolume(dir.file("v.nrrd"));
  test::writeBytes(dir.file("v.raw"), "sixteen bytes!!!" + s.voxels + "trailing");
  test::writeBytes(
      dir.file("a.mhd"),
      test::metaHeader(s.type.met, "5 4 3", "v.raw", "HeaderSize = 16\n" + std::string(kGeometry)));
  expectSameVolume(loadVolume(dir.file("a.mhd")), twin);
  test::writeBytes(dir.file("e.raw"), "a header of any length" + s.voxels);
  test::writeBytes(
      dir.file("b.mhd"),
      test::metaHeader(s.type.met, "5 4 3", "e.raw", "HeaderSize = -1\n" + std::string(kGeometry)));
  expectSameVolume(loadVolume(dir.file("b.mhd")), twin);
  // In a .mha, HeaderSize counts from the start of the file.
  std::string mha = test::metaHeader(s.type.met, "5 4 3", "LOCAL",
                                     "HeaderSize = 0400\n" + std::string(kGeometry));
  mha.resize(400, '\n');
  test::writeBytes(dir.file("c.mha"), mha + s.voxels);
  expectSameVolume(loadVolume(dir.file("c.mha")), twin);
  // Per slice file with a pattern: each file's own end.
  for (int k = 0; k < 3; ++k) test::writeBytes(dir.file(named("t", k, ".raw")), "hdr" + s.slice(k));
  test::writeBytes(dir.file("d.mhd"),
                   test::metaHeader(s.type.met, "5 4 3", "t%d.raw 0 2 1",
                                    "HeaderSize = -1\n" + std::string(kGeometry)));
  expectSameVolume(loadVolume(dir.file("d.mhd")), twin);
}

TEST(MetaImage, DataFilesInAnotherFolderAbsoluteOrGzippedBesideTheirName) {
  TempDir dir;
  const Slices s;
  test::writeBytes(dir.file("v.nrrd"), nrrdTwin(s.type, s.voxels, false, false));
  const Volume twin = loadVolume(dir.file("v.nrrd"));
  std::filesystem::create_directories(dir.path() / "headers");
  std::filesystem::create_directories(dir.path() / "data");
  test::writeBytes(dir.file("data/scan.raw"), s.voxels);
  test::writeBytes(dir.file("headers/rel.mhd"),
                   test::metaHeader(s.type.met, "5 4 3", "../data/scan.raw", kGeometry));
  expectSameVolume(loadVolume(dir.file("headers/rel.mhd")), twin);
  test::writeBytes(dir.file("headers/abs.mhd"),
                   test::metaHeader(s.type.met, "5 4 3", dir.file("data/scan.raw"), kGeometry));
  expectSameVolume(loadVolume(dir.file("headers/abs.mhd")), twin);
  // MetaIO reads name.gz when the data file itself is missing.
  test::writeBytes(dir.file("data/gz.raw.gz"), test::gzipBytes(s.voxels));
  test::writeBytes(dir.file("gz.mhd"),
                   test::metaHeader(s.type.met, "5 4 3", "data/gz.raw", kGeometry));
  expectSameVolume(loadVolume(dir.file("gz.mhd")), twin);
  EXPECT_TRUE(probeVolume(dir.file("gz.mhd")).compressed);
}

TEST(MetaImage, TwoDImagesAreOneSliceAndFourDOfOneFrameAreVolumes) {
  TempDir dir;
  test::writeBytes(dir.file("flat.mha"),
                   test::metaHeader("MET_UCHAR", "5 4", "LOCAL",
                                    "ElementSpacing = 0.5 0.25\nOffset = 1 2\n", 2) +
                       std::string(20, '\7'));
  const Volume flat = loadVolume(dir.file("flat.mha"));
  EXPECT_EQ(flat.dims(), (Dims{5, 4, 1}));
  EXPECT_EQ(flat.spacing(), glm::dvec3(0.5, 0.25, 1));
  EXPECT_EQ(flat.origin(), glm::dvec3(1, 2, 0));
  test::expectProbeMatches(probeVolume(dir.file("flat.mha")), flat);
  test::writeBytes(dir.file("frame.mha"),
                   test::metaHeader("MET_UCHAR", "5 4 3 1", "LOCAL",
                                    "ElementSpacing = 1 2 3 0.1\nOffset = 0 0 0 7\n"
                                    "TransformMatrix = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n",
                                    4) +
                       std::string(60, '\7'));
  const Volume frame = loadVolume(dir.file("frame.mha"));
  EXPECT_EQ(frame.dims(), (Dims{5, 4, 3}));
  EXPECT_EQ(frame.spacing(), glm::dvec3(1, 2, 3));
  EXPECT_TRUE(frame.notes().empty());
}

TEST(MetaImage, ADiagonalMatrixFlipsAxesAndLeavesNoRotation) {
  TempDir dir;
  std::string voxels(60, '\3');
  voxels[0] = 7;  // voxel (0, 0, 0) of the file
  test::writeBytes(dir.file("id.mha"),
                   test::metaHeader("MET_UCHAR", "5 4 3", "LOCAL",
                                    "TransformMatrix = 1 0 0 0 1 0 0 0 1\n"
                                    "CenterOfRotation = 0 0 0\nAnatomicalOrientation = RAI\n") +
                       voxels);
  EXPECT_TRUE(loadVolume(dir.file("id.mha")).notes().empty());
  EXPECT_FALSE(probeVolume(dir.file("id.mha")).direction.has_value());
  EXPECT_EQ(probeVolume(dir.file("id.mha")).patientAxes, PatientAxes::LPS);
  test::writeBytes(
      dir.file("lps.mha"),
      test::metaHeader("MET_UCHAR", "5 4 3", "LOCAL", "TransformMatrix = -1 0 0 0 -1 0 0 0 1\n") +
          voxels);
  const Volume v = loadVolume(dir.file("lps.mha"));
  EXPECT_TRUE(v.notes().empty());
  EXPECT_FALSE(v.oriented());
  EXPECT_EQ(v.origin(), glm::dvec3(-4, -3, 0));
  EXPECT_EQ(v.at(4, 3, 0), 7);
  const VolumeHeader h = probeVolume(dir.file("lps.mha"));
  EXPECT_FALSE(h.direction.has_value());
  EXPECT_EQ(h.origin, v.origin());
  EXPECT_EQ(h.patientAxes, PatientAxes::None);
}

TEST(MetaImage, HeadersAreReadLeniently) {
  TempDir dir;
  // Spaces around keys and values, ':' for '=', CRLF line ends, unknown keys, and a file with
  // no telling extension found by its content.
  const std::string header =
      "  ObjectType=Image\r\nNDims :3\r\nComment = made by hand\r\nMyOwnKey = 12\r\n"
      "DimSize =   5 4 3  \r\nElementType\t=\tMET_UCHAR\r\nElementDataFile = LOCAL\r\n";
  test::writeBytes(dir.file("scan.mha"), header + std::string(60, '\5'));
  EXPECT_EQ(loadVolume(dir.file("scan.mha")).at(4, 3, 2), 5);
  test::writeBytes(dir.file("scan.img"), header + std::string(60, '\5'));
  EXPECT_EQ(detectVolumeFormat(dir.file("scan.img"), false), VolumeFormat::MetaImage);
  EXPECT_EQ(loadVolume(dir.file("scan.img")).at(4, 3, 2), 5);
}

TEST(MetaImage, ProgressReachesOneAndCancelStopsTheLoad) {
  TempDir dir;
  const Slices s;
  for (int k = 0; k < 3; ++k) test::writeBytes(dir.file(named("s", k)), s.slice(k));
  test::writeBytes(dir.file("v.mhd"), test::metaHeader(s.type.met, "5 4 3", "s%d 0"));
  std::vector<double> seen;
  readMetaImage(dir.file("v.mhd"), [&](double f) {
    seen.push_back(f);
    return true;
  });
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_NEAR(seen[0], 1.0 / 3, 1e-12);
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_EQ(test::errorOf([&] { readMetaImage(dir.file("v.mhd"), [](double) { return false; }); }),
            "loading cancelled");
}

}  // namespace
}  // namespace voxplore
