#include "io/raw.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "core/mapped_file.h"
#include "io/volume_io.h"
#include "render/fast_renderer.h"
#include "test_util.h"

namespace voxplore {
namespace {

TEST(Raw, DescriptorParsesDimsTypeAndSpacing) {
  const RawDescriptor d = parseRawDescriptor("256x256x108:int16le:0.957,0.957,1.5");
  EXPECT_EQ(d.dims, (Dims{256, 256, 108}));
  EXPECT_EQ(d.type, FileType::Int16);
  EXPECT_FALSE(d.bigEndian);
  EXPECT_EQ(d.spacing, glm::dvec3(0.957, 0.957, 1.5));
  EXPECT_TRUE(parseRawDescriptor("2x2x2:float32be").bigEndian);
  EXPECT_EQ(parseRawDescriptor("2x2x2:uint8").spacing, glm::dvec3(1));
  // Found by fuzz_raw: a byte has no order, so uint8be is uint8 (and prints back as uint8).
  EXPECT_FALSE(parseRawDescriptor("2x2x2:uint8be").bigEndian);
}

TEST(Raw, BadDescriptorsAreRefusedNamingThePart) {
  test::expectErrorContaining([] { parseRawDescriptor("256x256:uint8"); }, {"NXxNYxNZ"});
  test::expectErrorContaining([] { parseRawDescriptor("0x2x2:uint8"); }, {"dims[0] = 0"});
  test::expectErrorContaining([] { parseRawDescriptor("2x-2x2:uint8"); }, {"dims[1] = -2"});
  test::expectErrorContaining([] { parseRawDescriptor("2x2x2:complex"); }, {"complex"});
  test::expectErrorContaining([] { parseRawDescriptor("2x2x2:uint8:1,0,1"); }, {"spacing[1]"});
  test::expectErrorContaining([] { parseRawDescriptor("2x2x2:uint8:1,nan,1"); }, {"spacing[1]"});
  test::expectErrorContaining([] { parseRawDescriptor("2x2x2"); }, {"DIMS:TYPE"});
  test::expectErrorContaining(
      [] { parseRawDescriptor("99999999999x99999999999x99999999999:uint8"); }, {"overflow"});
  test::expectErrorContaining([] { parseRawDescriptor("2x2xabc:uint8"); }, {"dims[2]"});
}

TEST(Raw, ReadsBothEndians) {
  test::TempDir dir;
  std::string le, be;
  for (int i = 0; i < 8; ++i) {
    const std::uint16_t v = static_cast<std::uint16_t>(i * 300);
    le += static_cast<char>(v & 0xff);
    le += static_cast<char>(v >> 8);
    be += static_cast<char>(v >> 8);
    be += static_cast<char>(v & 0xff);
  }
  test::writeBytes(dir.file("le.raw"), le);
  test::writeBytes(dir.file("be.raw"), be);
  LoadOptions o;
  o.raw = parseRawDescriptor("2x2x2:uint16le:1,2,3");
  const Volume a = loadVolume(dir.file("le.raw"), o);
  o.raw = parseRawDescriptor("2x2x2:uint16be:1,2,3");
  const Volume b = loadVolume(dir.file("be.raw"), o);
  EXPECT_EQ(a.at(1, 1, 1), 2100);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.bytes()), 0);
  EXPECT_EQ(b.spacing(), glm::dvec3(1, 2, 3));
}

TEST(Raw, FileShorterThanDeclaredIsRefusedBeforeAllocating) {
  test::TempDir dir;
  test::writeBytes(dir.file("short.raw"), std::string(7, 'x'));
  LoadOptions o;
  o.raw = parseRawDescriptor("2x2x2:uint8");
  test::expectErrorContaining([&] { loadVolume(dir.file("short.raw"), o); },
                              {"short.raw", "8 bytes", "holds only 7"});
  // A declared size of terabytes is refused from the file size alone, with no allocation.
  o.raw = parseRawDescriptor("100000x100000x100000:uint8");
  test::expectErrorContaining([&] { loadVolume(dir.file("short.raw"), o); },
                              {"short.raw", "holds only 7"});
}

TEST(Raw, RawFileWithoutDescriptorAsksForOne) {
  test::TempDir dir;
  test::writeBytes(dir.file("x.raw"), std::string(8, 'x'));
  test::expectErrorContaining([&] { loadVolume(dir.file("x.raw")); }, {"x.raw", "--raw"});
}

TEST(Raw, AFileOfNoKnownFormatSaysWhatOpensByItselfAndWhatRawNeeds) {
  test::TempDir dir;
  test::writeBytes(dir.file("notes.xyz"), "hello, no volume here");
  const std::string message = test::errorOf([&] { loadVolume(dir.file("notes.xyz")); });
  EXPECT_EQ(message,
            "notes.xyz: not a format Voxplore opens by itself (NRRD, NIfTI-1, HDF5, NetCDF, VTK, "
            "MetaImage, DICOM, a TIFF stack or a folder of TIFF or PNG slices); a headerless raw "
            "file opens only with its layout, given by --raw DIMS:TYPE[:SPACING] on the command "
            "line or in the import dialog of the window");
  // Raw is not listed as if it opened like the others.
  EXPECT_EQ(message.find(", raw)"), std::string::npos);
  EXPECT_EQ(test::errorOf([&] { probeVolume(dir.file("notes.xyz")); }), message);
  // A name that says raw gets the same advice, with an example.
  test::writeBytes(dir.file("scan.dat"), std::string(8, 'x'));
  EXPECT_EQ(test::errorOf([&] { loadVolume(dir.file("scan.dat")); }),
            "scan.dat: a headerless raw file opens only with its layout, given by --raw "
            "DIMS:TYPE[:SPACING] (e.g. --raw 256x256x108:int16le:1,1,1) on the command line or "
            "in the import dialog of the window");
}

TEST(MemoryBudget, AVolumeAboveTheBudgetIsRefusedBeforeAllocationSayingWhatItNeeds) {
  test::TempDir dir;
  test::writeBytes(dir.file("big.raw"), std::string(64 * 64 * 64 * 2, '\1'));
  LoadOptions o;
  o.raw = parseRawDescriptor("64x64x64:uint16le");
  setMemoryBudget(100000);  // 100 kB, less than the 512 KiB the volume needs
  // Read into memory, the voxels count; mapped from the file they do not (they are the page
  // cache's), but the renderer's BVH and tables always do.
  setFileMappingEnabled(false);
  test::expectErrorContaining([&] { loadVolume(dir.file("big.raw"), o); },
                              {"big.raw", "needs 512.0 KiB", "memory budget of 97.7 KiB"});
  setFileMappingEnabled(true);
  const Volume mapped = loadVolume(dir.file("big.raw"), o);
  EXPECT_TRUE(mapped.mapped());
  test::expectErrorContaining([&] { checkRendererBudget(mapped); },
                              {"big.raw", "its BVH and tables need", "memory budget of 97.7 KiB"});
  // A float64 file also needs its staging copy.
  test::writeBytes(dir.file("d.raw"), std::string(32 * 32 * 16 * 8, '\0'));
  o.raw = parseRawDescriptor("32x32x16:float64le");
  setMemoryBudget(128 * 1024 + 1024);  // the float32 volume fits, volume + staging does not
  test::expectErrorContaining([&] { loadVolume(dir.file("d.raw"), o); },
                              {"d.raw", "needs 192.0 KiB"});
  setMemoryBudget(0);  // the default again
  EXPECT_GT(memoryBudget(), 1u << 30);
  o.raw = parseRawDescriptor("64x64x64:uint16le");
  EXPECT_EQ(loadVolume(dir.file("big.raw"), o).dims()[0], 64);
}

}  // namespace
}  // namespace voxplore
