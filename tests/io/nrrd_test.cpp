#include "io/nrrd.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "io/nifti_writer.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::TempDir;

Volume ramp(VoxelType t, Dims d = {5, 4, 3}) {
  Volume v(d, t, {0.5, 0.75, 2.0}, {1, -2, 3});
  dispatchVoxelType(t, [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    T* p = v.as<T>();
    for (std::int64_t i = 0; i < v.voxelCount(); ++i)
      p[i] = static_cast<T>(std::is_signed_v<T> ? i * 3 - 20 : i * 3);
  });
  v.finalize();
  return v;
}

TEST(Nrrd, RoundTripsEveryVoxelTypeRawAndGzip) {
  TempDir dir;
  for (VoxelType t : {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    for (bool gz : {false, true}) {
      const Volume v = ramp(t);
      const std::string path = dir.file("v.nrrd");
      writeNrrd(v, path, gz);
      const Volume back = loadVolume(path);
      SCOPED_TRACE(voxelTypeName(t));
      test::expectProbeMatches(probeVolume(path), back);
      EXPECT_EQ(probeVolume(path).compressed, gz);
      EXPECT_EQ(back.type(), t);
      EXPECT_EQ(back.dims(), v.dims());
      EXPECT_EQ(back.spacing(), v.spacing());
      EXPECT_EQ(back.origin(), v.origin());
      EXPECT_EQ(std::memcmp(back.data(), v.data(), v.bytes()), 0);
      EXPECT_EQ(back.minValue(), v.minValue());
    }
  }
}

std::string header(const std::string& type, const std::string& extra,
                   const std::string& enc = "raw", const std::string& endian = "little",
                   const std::string& sizes = "2 3 4") {
  return "NRRD0004\n# comment\ntype: " + type + "\ndimension: 3\nsizes: " + sizes +
         "\nendian: " + endian + "\nencoding: " + enc + "\n" + extra + (extra.empty() ? "" : "\n") +
         "\n";
}

TEST(Nrrd, BigEndianAndForeignTypesAreConvertedWithANote) {
  TempDir dir;
  {
    std::string payload;
    for (int i = 0; i < 24; ++i) {
      payload += static_cast<char>(0);
      payload += static_cast<char>(i);  // big-endian uint16 i
    }
    test::writeBytes(dir.file("be.nrrd"), header("ushort", "", "raw", "big") + payload);
    const Volume v = loadVolume(dir.file("be.nrrd"));
    EXPECT_EQ(v.type(), VoxelType::UInt16);
    EXPECT_EQ(v.at(1, 0, 0), 1);
    EXPECT_EQ(v.at(1, 2, 3), 23);
  }
  {
    std::string payload(24 * 8, '\0');
    for (int i = 0; i < 24; ++i) {
      const double d = i * 0.5 - 3;
      std::memcpy(payload.data() + 8 * i, &d, 8);
    }
    std::string all = header("double", "spacings: 1 2 3") + payload;
    test::writeBytes(dir.file("d.nrrd"), all);
    const Volume v = loadVolume(dir.file("d.nrrd"));
    EXPECT_EQ(v.type(), VoxelType::Float32);
    EXPECT_EQ(v.at(1, 0, 0), -2.5);
    EXPECT_EQ(v.spacing(), glm::dvec3(1, 2, 3));
    ASSERT_FALSE(v.notes().empty());
    EXPECT_NE(v.notes()[0].find("float64"), std::string::npos);
  }
  {
    std::string payload;
    for (int i = 0; i < 24; ++i) payload += static_cast<char>(i - 12);
    test::writeBytes(dir.file("s.nrrd"), header("signed char", "") + payload);
    const Volume v = loadVolume(dir.file("s.nrrd"));
    EXPECT_EQ(v.type(), VoxelType::Int16);
    EXPECT_EQ(v.minValue(), -12);
  }
}

TEST(Nrrd, DetachedHeaderReadsItsDataFileWithSkips) {
  TempDir dir;
  std::string data = "junk line\n";
  data += std::string("\x07\x07\x07", 3);
  for (int i = 0; i < 24; ++i) data += static_cast<char>(i);
  test::writeBytes(dir.file("v.raw"), data);
  test::writeBytes(dir.file("v.nhdr"),
                   header("uint8", "data file: v.raw\nline skip: 1\nbyte skip: 3"));
  const Volume v = loadVolume(dir.file("v.nhdr"));
  test::expectProbeMatches(probeVolume(dir.file("v.nhdr")), v);
  EXPECT_EQ(v.at(0, 0, 0), 0);
  EXPECT_EQ(v.at(1, 2, 3), 23);
  // byte skip -1: the data are the last bytes of the file.
  test::writeBytes(dir.file("w.nhdr"), header("uint8", "data file: v.raw\nbyte skip: -1"));
  EXPECT_EQ(loadVolume(dir.file("w.nhdr")).at(1, 2, 3), 23);
}

TEST(Nrrd, NegativeSpaceDirectionsAreFlippedIntoPlace) {
  TempDir dir;
  std::string payload;
  for (int i = 0; i < 24; ++i) payload += static_cast<char>(i);
  test::writeBytes(
      dir.file("f.nrrd"),
      header("uint8", "space directions: (-2,0,0) (0,1,0) (0,0,1)\nspace origin: (10,0,0)") +
          payload);
  const Volume v = loadVolume(dir.file("f.nrrd"));
  EXPECT_EQ(v.spacing().x, 2);
  EXPECT_EQ(v.origin().x, 8);  // voxel 1 of the file sat at x = 8
  EXPECT_EQ(v.at(0, 0, 0), 1);
  EXPECT_EQ(v.at(1, 0, 0), 0);
}

TEST(Nrrd, GzipStreamLongerThanDeclaredIsStoppedAtTheDeclaredSize) {
  TempDir dir;
  std::string compressedPath = dir.file("z.gz");
  test::gzipFile(compressedPath, std::string(24 + 1000000, '\x05'));
  const std::string gz = test::readBytes(compressedPath);
  test::writeBytes(dir.file("z.nrrd"), header("uint8", "", "gzip") + gz);
  const Volume v = loadVolume(dir.file("z.nrrd"));
  EXPECT_EQ(v.maxValue(), 5);
}

TEST(Nrrd, AStreamedVolumeInRunsOfAnySizeReadsBackWhole) {
  TempDir dir;
  const Volume v = ramp(VoxelType::UInt16, {7, 5, 3});
  const std::string path = dir.file("s.nrrd");
  writeNrrdStreamed(path, v.dims(), v.type(), v.spacing(), v.origin(), [&](const VoxelSink& sink) {
    // Runs of 1, 2, 3, ... bytes, splitting voxels: the writer only counts bytes.
    std::size_t at = 0;
    for (std::size_t n = 1; at < v.bytes(); ++n) {
      const std::size_t run = std::min(n, v.bytes() - at);
      sink(v.data() + at, run);
      at += run;
    }
  });
  const Volume back = loadVolume(path);
  EXPECT_EQ(back.dims(), v.dims());
  EXPECT_EQ(back.spacing(), v.spacing());
  EXPECT_EQ(back.origin(), v.origin());
  EXPECT_EQ(std::memcmp(back.data(), v.data(), v.bytes()), 0);
  EXPECT_EQ(test::folderEntries(dir.path()), std::vector<std::string>{"s.nrrd"});
}

TEST(Nrrd, AStreamedVolumeThatFallsShortOrIsCancelledLeavesTheEarlierFile) {
  TempDir dir;
  const std::string path = dir.file("s.nrrd");
  const Dims dims{4, 3, 5};  // 60 bytes of uint8
  const std::string ten(10, 'v');
  EXPECT_EQ(test::errorOf([&] {
              writeNrrdStreamed(path, dims, VoxelType::UInt8, {1, 1, 1}, {0, 0, 0},
                                [&](const VoxelSink& sink) { sink(ten.data(), ten.size()); });
            }),
            "s.nrrd: 10 voxel bytes instead of the 60 of the volume");
  EXPECT_TRUE(test::folderEntries(dir.path()).empty());
  EXPECT_EQ(test::errorOf([&] {
              writeNrrdStreamed(path, dims, VoxelType::UInt8, {1, 1, 1}, {0, 0, 0},
                                [&](const VoxelSink& sink) {
                                  for (int i = 0; i < 7; ++i) sink(ten.data(), ten.size());
                                });
            }),
            "s.nrrd: more voxel bytes than the 60 of the volume");
  test::writeBytes(path, "earlier");
  EXPECT_EQ(test::errorOf([&] {
              writeNrrdStreamed(path, dims, VoxelType::UInt8, {1, 1, 1}, {0, 0, 0},
                                [&](const VoxelSink& sink) {
                                  sink(ten.data(), ten.size());
                                  fail("generation cancelled");
                                });
            }),
            "generation cancelled");
  EXPECT_EQ(test::readBytes(path), "earlier");
  EXPECT_EQ(test::folderEntries(dir.path()), std::vector<std::string>{"s.nrrd"});
}

}  // namespace
}  // namespace voxplore
