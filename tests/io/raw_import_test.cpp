#include "io/raw_import.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

struct NameCase {
  const char* name;
  std::optional<Dims> dims;
  std::optional<FileType> type;
  std::optional<bool> bigEndian;
};

TEST(RawImport, NamesSayDimsTypeAndByteOrder) {
  using T = FileType;
  const Dims cranium{256, 256, 108};
  const NameCase cases[] = {
      {"cranium_256x256x108_int16.raw", cranium, T::Int16, {}},
      {"vol_512x512x300_uint16_be.raw", Dims{512, 512, 300}, T::UInt16, true},
      {"vol_512x512x300_uint16_le.raw", Dims{512, 512, 300}, T::UInt16, false},
      {"_256x256x108.raw", cranium, {}, {}},
      {"/data/scans/CRANIUM_256X256X108_INT16.RAW", cranium, T::Int16, {}},
      {"head-256x256x108-int16be.raw", cranium, T::Int16, true},
      {"foam.64x32x16.float.raw", Dims{64, 32, 16}, T::Float32, {}},
      {"sim_128x128x64_float32.dat", Dims{128, 128, 64}, T::Float32, {}},
      {"sim_128x128x64_float64_be.bin", Dims{128, 128, 64}, T::Float64, true},
      {"sim_128x128x64_double.raw", Dims{128, 128, 64}, T::Float64, {}},
      {"a_8x9x10_uint8.raw", Dims{8, 9, 10}, T::UInt8, {}},
      {"a_8x9x10_int8.raw", Dims{8, 9, 10}, T::Int8, {}},
      {"a_8x9x10_int32.raw", Dims{8, 9, 10}, T::Int32, {}},
      {"a_8x9x10_uint32_le.raw", Dims{8, 9, 10}, T::UInt32, false},
      {"vol256x256x108.raw", cranium, {}, {}},
      {"be_int16.raw", {}, T::Int16, true},
      {"uint8be_2x2x2.raw", Dims{2, 2, 2}, T::UInt8, {}},  // a byte has no order
      {"scan.raw", {}, {}, {}},
      {"256x256.raw", {}, {}, {}},                  // two numbers are not dims
      {"256x256x108x3.raw", {}, {}, {}},            // nor four
      {"0x256x108_uint16.raw", {}, T::UInt16, {}},  // nor a zero
      {"x256x256x108_.raw", cranium, {}, {}},
      {"int16_float32.raw", {}, T::Int16, {}},  // the first type word counts
      {"v_2x3x4_2x2x2.raw", Dims{2, 3, 4}, {}, {}},
      {"uint16x.raw", {}, {}, {}},
  };
  for (const NameCase& c : cases) {
    SCOPED_TRACE(c.name);
    const RawNameHints h = rawHintsFromName(c.name);
    EXPECT_EQ(h.dims, c.dims);
    EXPECT_EQ(h.type, c.type);
    EXPECT_EQ(h.bigEndian, c.bigEndian);
  }
}

TEST(RawImport, SizeCheckSaysWhatDoesNotFit) {
  RawDescriptor d;
  d.dims = {256, 256, 108};
  d.type = FileType::Int16;
  const std::uint64_t data = 256ull * 256 * 108 * 2;
  RawSizeCheck c = checkRawSize(d, data);
  EXPECT_TRUE(c.fits);
  EXPECT_EQ(c.dataBytes, data);
  EXPECT_EQ(c.neededBytes, data);
  EXPECT_TRUE(c.message.empty());
  // One byte short: refused with both sizes.
  c = checkRawSize(d, data - 1);
  EXPECT_FALSE(c.fits);
  EXPECT_NE(c.message.find("14,155,775"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("14,155,776"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("256 x 256 x 108 int16"), std::string::npos) << c.message;
  // The header counts.
  d.headerBytes = 512;
  c = checkRawSize(d, data);
  EXPECT_FALSE(c.fits);
  EXPECT_EQ(c.neededBytes, data + 512);
  EXPECT_NE(c.message.find("512-byte header"), std::string::npos) << c.message;
  c = checkRawSize(d, data + 512);
  EXPECT_TRUE(c.fits);
  // Larger than needed: allowed, and the message says what the extra bytes could be.
  d.headerBytes = 0;
  c = checkRawSize(d, data + 100);
  EXPECT_TRUE(c.fits);
  EXPECT_NE(c.message.find("100 bytes more"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("header to 100 bytes"), std::string::npos) << c.message;
  // Sizes that overflow are refused, not wrapped.
  d.dims = {std::int64_t(1) << 40, std::int64_t(1) << 40, 2};
  c = checkRawSize(d, data);
  EXPECT_FALSE(c.fits);
  EXPECT_NE(c.message.find("overflows"), std::string::npos) << c.message;
  d.dims = {256, 256, 108};
  d.headerBytes = UINT64_MAX - 10;
  c = checkRawSize(d, data);
  EXPECT_FALSE(c.fits);
  EXPECT_NE(c.message.find("overflow"), std::string::npos) << c.message;
  // Every message is one sentence.
  for (std::uint64_t size : {data - 1, data + 7})
    EXPECT_EQ(
        checkRawSize(RawDescriptor{{256, 256, 108}, FileType::Int16}, size).message.find('\n'),
        std::string::npos);
}

TEST(RawImport, HeaderIsGuessedOnlyWhenLessThanASlice) {
  const Dims d{64, 64, 10};
  const std::uint64_t data = 64 * 64 * 10 * 2;
  EXPECT_EQ(guessRawHeaderBytes(d, FileType::UInt16, data + 352), std::uint64_t(352));
  EXPECT_EQ(guessRawHeaderBytes(d, FileType::UInt16, data + 64 * 64 * 2 - 1),
            std::uint64_t(64 * 64 * 2 - 1));
  EXPECT_EQ(guessRawHeaderBytes(d, FileType::UInt16, data + 64 * 64 * 2), std::nullopt);
  EXPECT_EQ(guessRawHeaderBytes(d, FileType::UInt16, data), std::nullopt);
  EXPECT_EQ(guessRawHeaderBytes(d, FileType::UInt16, data - 1), std::nullopt);
}

TEST(RawImport, CubesThatFillTheFileAreGuessed) {
  EXPECT_EQ(guessCubeDims(FileType::UInt8, 64 * 64 * 64), (Dims{64, 64, 64}));
  EXPECT_EQ(guessCubeDims(FileType::Float32, 4ull * 1000 * 1000 * 1000), (Dims{1000, 1000, 1000}));
  EXPECT_EQ(guessCubeDims(FileType::UInt16, 2 * 27), (Dims{3, 3, 3}));
  EXPECT_EQ(guessCubeDims(FileType::UInt16, 2 * 28), std::nullopt);
  EXPECT_EQ(guessCubeDims(FileType::UInt16, 27), std::nullopt);  // not whole voxels
  EXPECT_EQ(guessCubeDims(FileType::UInt8, 0), std::nullopt);
}

TEST(RawImport, SuggestedLayoutsFillTheFile) {
  const std::uint64_t cranium = 256ull * 256 * 108 * 2;
  RawDescriptor d = suggestRawLayout("cranium_256x256x108_int16.raw", cranium);
  EXPECT_EQ(d.dims, (Dims{256, 256, 108}));
  EXPECT_EQ(d.type, FileType::Int16);
  EXPECT_FALSE(d.bigEndian);
  EXPECT_EQ(d.headerBytes, 0u);
  EXPECT_EQ(d.spacing, glm::dvec3(1));
  // A small header in front of the data is found.
  d = suggestRawLayout("vol_512x512x300_uint16_be.raw", 512ull * 512 * 300 * 2 + 1024);
  EXPECT_EQ(d.type, FileType::UInt16);
  EXPECT_TRUE(d.bigEndian);
  EXPECT_EQ(d.headerBytes, 1024u);
  // Dims without a type: the type size that fills the file.
  EXPECT_EQ(suggestRawLayout("_256x256x108.raw", cranium).type, FileType::UInt16);
  EXPECT_EQ(suggestRawLayout("_256x256x108.raw", cranium * 2).type, FileType::Float32);
  EXPECT_EQ(suggestRawLayout("_256x256x108.raw", cranium / 2).type, FileType::UInt8);
  // A type without dims, or nothing at all: a cube that fills the file.
  EXPECT_EQ(suggestRawLayout("head_float.raw", 4 * 32 * 32 * 32).dims, (Dims{32, 32, 32}));
  d = suggestRawLayout("scan.raw", 64 * 64 * 64);
  EXPECT_EQ(d.dims, (Dims{64, 64, 64}));
  EXPECT_EQ(d.type, FileType::UInt8);
  d = suggestRawLayout("scan.raw", 2 * 100 * 100 * 100);  // 2e6 bytes is no uint8 cube
  EXPECT_EQ(d.dims, (Dims{100, 100, 100}));
  EXPECT_EQ(d.type, FileType::UInt16);
  // Nothing fits: one voxel of uint8, for the user to fill in.
  d = suggestRawLayout("scan.raw", 7 * 11);
  EXPECT_EQ(d.dims, (Dims{1, 1, 1}));
  EXPECT_EQ(d.type, FileType::UInt8);
}

TEST(RawImport, DescriptorTextParsesBack) {
  RawDescriptor d;
  d.dims = {256, 256, 108};
  d.type = FileType::Int16;
  d.spacing = {0.957, 0.957, 1.5};
  EXPECT_EQ(rawDescriptorText(d), "256x256x108:int16le:0.957,0.957,1.5");
  const RawDescriptor back = parseRawDescriptor(rawDescriptorText(d));
  EXPECT_EQ(back.dims, d.dims);
  EXPECT_EQ(back.type, d.type);
  EXPECT_EQ(back.spacing, d.spacing);
  d.spacing = {1, 1, 1};
  d.type = FileType::Float64;
  d.bigEndian = true;
  EXPECT_EQ(rawDescriptorText(d), "256x256x108:float64be");
  d.spacing = {0.1, 1.0 / 3.0, 2};
  EXPECT_EQ(parseRawDescriptor(rawDescriptorText(d)).spacing, d.spacing);  // exact
}

TEST(RawImport, OnlyFilesWithoutAHeaderFormatNeedALayout) {
  test::TempDir dir;
  test::writeBytes(dir.file("scan.raw"), std::string(64, '\1'));
  test::writeBytes(dir.file("scan.dat"), std::string(64, '\1'));
  test::writeBytes(dir.file("noext"), std::string(64, '\1'));
  EXPECT_TRUE(needsRawLayout(dir.file("scan.raw")));
  EXPECT_TRUE(needsRawLayout(dir.file("scan.dat")));
  EXPECT_TRUE(needsRawLayout(dir.file("noext")));
  // Too small to be a volume, or text: the load says what it is not, no dialog is offered.
  test::writeBytes(dir.file("tiny.raw"), std::string(7, '\1'));
  EXPECT_FALSE(needsRawLayout(dir.file("tiny.raw")));
  test::writeBytes(dir.file("notes.txt"), "x,y,z\n1,2,3\n\tcaf\xc3\xa9\r\n");
  EXPECT_FALSE(needsRawLayout(dir.file("notes.txt")));
  test::expectErrorContaining([&] { loadVolume(dir.file("notes.txt")); },
                              {"notes.txt: not a format Voxplore opens by itself"});
  // Voxels of printable values after a background of zeros are still voxels.
  test::writeBytes(dir.file("mostly.dat"), std::string(100, '\0') + std::string(4000, 'A'));
  EXPECT_TRUE(needsRawLayout(dir.file("mostly.dat")));
  // A header format by extension or by magic bytes, whatever the name.
  const Volume v = test::makeVolume({4, 4, 4}, [](int i, int, int) { return i; });
  writeNrrd(v, dir.file("a.nrrd"));
  writeNrrd(v, dir.file("nrrd-named.raw"));
  EXPECT_FALSE(needsRawLayout(dir.file("a.nrrd")));
  EXPECT_FALSE(needsRawLayout(dir.file("nrrd-named.raw")));
  EXPECT_FALSE(needsRawLayout(kBuiltinSamplePath));
  EXPECT_FALSE(needsRawLayout(dir.path().string()));  // a folder (of slices, or refused later)
  test::expectErrorContaining([&] { needsRawLayout(dir.file("missing.raw")); }, {"missing.raw"});
}

}  // namespace
}  // namespace voxplore
