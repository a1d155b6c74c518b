// Volumes stored as they are in their files are mapped, not copied: the same voxels, range and
// notes as a read load for raw, NRRD, NIfTI and MetaImage files; zero padding after the voxels
// even where the file goes on; writes (replaced NaN voxels) stay the program's; and a file cut
// short or changed while open is one sentence, never a SIGBUS.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>

#include "core/error.h"
#include "core/mapped_file.h"
#include "io/hdf5_writer.h"
#include "io/nifti_writer.h"
#include "io/nrrd.h"
#include "io/raw.h"
#include "io/volume_io.h"
#include "render/fast_renderer.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::TempDir;

/// A uint16 volume of distinct values, large enough to span many pages.
Volume pattern(Dims d = {64, 48, 40}) {
  Volume v(d, VoxelType::UInt16, {0.5, 0.75, 2.0}, {1, -2, 3});
  auto* p = v.as<std::uint16_t>();
  for (std::int64_t i = 0; i < v.voxelCount(); ++i)
    p[i] = static_cast<std::uint16_t>((i * 2654435761u) >> 7);
  v.finalize();
  return v;
}

std::string bytesOf(const Volume& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.bytes());
}

/// Loads `path` with file mapping on or off.
Volume load(const std::string& path, bool map, const LoadOptions& options = {}) {
  setFileMappingEnabled(map);
  Volume v = loadVolume(path, options);
  setFileMappingEnabled(true);
  return v;
}

void expectPaddingZero(const Volume& v) {
  for (std::size_t i = 0; i < Volume::kPaddingBytes; ++i)
    ASSERT_EQ(v.data()[v.bytes() + i], 0) << "padding byte " << i;
}

TEST(MappedLoad, UncompressedFilesAreMappedAndGiveTheVoxelsOfARead) {
  TempDir dir;
  const Volume src = pattern();
  const std::string payload = bytesOf(src);
  writeNrrd(src, dir.file("v.nrrd"));
  test::writeBytes(dir.file("v.raw"), payload);
  test::NiftiHeader n;
  n.dim[1] = 64, n.dim[2] = 48, n.dim[3] = 40;
  n.datatype = 512;  // uint16
  n.bitpix = 16;
  test::writeNifti(dir.file("v.nii"), n, payload);
  test::writeBytes(dir.file("v.mhd"),
                   "ObjectType = Image\nNDims = 3\nDimSize = 64 48 40\nElementType = MET_USHORT\n"
                   "ElementDataFile = v.raw\n");
  LoadOptions raw;
  raw.raw = parseRawDescriptor("64x48x40:uint16");
  for (const auto& [file, options] : std::vector<std::pair<std::string, LoadOptions>>{
           {"v.nrrd", {}}, {"v.raw", raw}, {"v.nii", {}}, {"v.mhd", {}}}) {
    SCOPED_TRACE(file);
    const Volume mapped = load(dir.file(file), true, options);
    const Volume read = load(dir.file(file), false, options);
    EXPECT_TRUE(mapped.mapped());
    EXPECT_FALSE(read.mapped());
    test::expectSameVoxels(mapped, read);
    EXPECT_EQ(bytesOf(mapped), payload);
    EXPECT_EQ(mapped.minValue(), read.minValue());
    EXPECT_EQ(mapped.maxValue(), read.maxValue());
    EXPECT_EQ(mapped.notes(), read.notes());
    EXPECT_EQ(mapped.histogram().counts, read.histogram().counts);
    expectPaddingZero(mapped);
    EXPECT_EQ(mapped.fileProblem(), "");
  }
  // Voxplore's own NRRDs start their voxels on a 64-byte boundary, so they map whatever the
  // header's length; a file whose voxels start off their alignment is read.
  for (const Dims& d : {Dims{3, 5, 7}, Dims{1000, 1, 1}, Dims{12345, 2, 1}}) {
    writeNrrd(pattern(d), dir.file("d.nrrd"));
    EXPECT_EQ((std::filesystem::file_size(dir.file("d.nrrd")) - pattern(d).bytes()) % 64, 0u);
    EXPECT_TRUE(loadVolume(dir.file("d.nrrd")).mapped());
  }
  test::writeBytes(dir.file("odd.raw"), "x" + payload);
  LoadOptions odd = raw;
  odd.raw->headerBytes = 1;
  const Volume oddRead = loadVolume(dir.file("odd.raw"), odd);
  EXPECT_FALSE(oddRead.mapped());
  EXPECT_EQ(bytesOf(oddRead), payload);
  // Byte-swapped and compressed files are read, not mapped.
  writeNrrd(src, dir.file("z.nrrd"), true);
  EXPECT_FALSE(loadVolume(dir.file("z.nrrd")).mapped());
  LoadOptions big;
  big.raw = parseRawDescriptor("64x48x40:uint16be");
  EXPECT_FALSE(loadVolume(dir.file("v.raw"), big).mapped());
}

// The budget counts what Voxplore allocates: a mapped file's voxels are the page cache's, a
// read volume's are Voxplore's, and the renderer's BVH and tables are counted for both.
TEST(MappedLoad, TheBudgetCountsTheRenderersMemoryAndReadVoxelsButNotMappedOnes) {
  TempDir dir;
  const Volume src = pattern();
  writeNrrd(src, dir.file("v.nrrd"));
  const std::uint64_t renderer = rendererBytesFor(src.dims());
  EXPECT_GT(renderer, Bvh::bytesFor(src.dims(), kDefaultLeafSize));
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // Less than the voxels: a mapped file opens, a read one is refused.
  setMemoryBudget(src.bytes() / 2);
  EXPECT_TRUE(load(dir.file("v.nrrd"), true).mapped());
  EXPECT_NE(message([&] { load(dir.file("v.nrrd"), false); }).find("more than the memory budget"),
            std::string::npos);
  // Room for the renderer and not for the voxels as well: mapped renders, read is refused with
  // both sizes.
  setMemoryBudget(renderer + src.bytes() / 2);
  const Volume mapped = load(dir.file("v.nrrd"), true);
  EXPECT_EQ(message([&] { FastRenderer r(mapped); }), "");
  const Volume read = load(dir.file("v.nrrd"), false);
  EXPECT_EQ(message([&] { FastRenderer r(read); }),
            "v.nrrd: needs " + formatBytes(double(renderer + src.bytes())) + " (" +
                formatBytes(double(src.bytes())) + " of voxels and " +
                formatBytes(double(renderer)) +
                " for its BVH and tables), more than the memory budget of " +
                formatBytes(double(renderer + src.bytes() / 2)));
  // Not even room for the renderer.
  setMemoryBudget(renderer - 1);
  EXPECT_EQ(message([&] { FastRenderer r(mapped); }),
            "v.nrrd: its BVH and tables need " + formatBytes(double(renderer)) +
                ", more than the memory budget of " + formatBytes(double(renderer - 1)));
  setMemoryBudget(0);
}

// A contiguous HDF5 dataset of a native voxel type is one run of the file's bytes: mapped, one
// step of a 4D dataset at its place, and the same voxels as a read. Chunked (compressed) data
// is decoded.
TEST(MappedLoad, ContiguousHdf5DatasetsAreMappedStepByStepAndChunkedOnesRead) {
  TempDir dir;
  std::vector<Volume> steps;
  for (int k = 0; k < 3; ++k) {
    Volume v = pattern({40, 30, 20});
    auto* p = v.as<std::uint16_t>();
    for (std::int64_t i = 0; i < v.voxelCount(); ++i) p[i] = std::uint16_t(p[i] + 1000 * k);
    v.finalize();
    steps.push_back(std::move(v));
  }
  test::writeHdf5Steps(dir.file("t.h5"), "/data", steps);
  test::writeHdf5Volume(dir.file("v.h5"), "/data", steps[1]);
  test::Hdf5StepsLayout chunked;
  chunked.fourD = false;
  chunked.chunk = {10, 10, 10};
  test::writeHdf5Steps(dir.file("c.h5"), "/data", std::vector<const Volume*>{&steps[2]}, chunked);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    SCOPED_TRACE(k);
    LoadOptions o;
    o.time = k;
    const Volume mapped = load(dir.file("t.h5"), true, o);
    const Volume read = load(dir.file("t.h5"), false, o);
    EXPECT_TRUE(mapped.mapped());
    EXPECT_FALSE(read.mapped());
    EXPECT_EQ(bytesOf(mapped), bytesOf(steps[k]));
    test::expectSameVoxels(mapped, read);
    EXPECT_EQ(mapped.notes(), read.notes());
    EXPECT_EQ(mapped.minValue(), read.minValue());
    EXPECT_EQ(mapped.maxValue(), read.maxValue());
    expectPaddingZero(mapped);
  }
  const Volume one = loadVolume(dir.file("v.h5"));
  EXPECT_TRUE(one.mapped());
  EXPECT_EQ(bytesOf(one), bytesOf(steps[1]));
  const Volume decoded = loadVolume(dir.file("c.h5"));
  EXPECT_FALSE(decoded.mapped());
  EXPECT_EQ(bytesOf(decoded), bytesOf(steps[2]));
}

TEST(MappedLoad, PaddingIsZeroWhereTheFileGoesOnAndWritesStayInMemory) {
  TempDir dir;
  // Float voxels with a NaN (replaced at load, a write to the mapping), then bytes of NaNs
  // after the voxels in the same page: the gathers' padding must still read zero.
  std::string bytes(std::size_t(10 * 7 * 3) * 4, '\0');
  for (std::size_t i = 0; i < 210; ++i) {
    const float f = i == 17 ? NAN : float(i) * 0.5f;
    std::memcpy(&bytes[i * 4], &f, 4);
  }
  const std::string file = bytes + std::string(256, '\xff');
  test::writeBytes(dir.file("f.raw"), file);
  LoadOptions o;
  o.raw = parseRawDescriptor("10x7x3:float32");
  const Volume v = loadVolume(dir.file("f.raw"), o);
  ASSERT_TRUE(v.mapped());
  EXPECT_EQ(v.nonFiniteCount(), 1);
  EXPECT_TRUE(std::isfinite(v.as<float>()[17]));
  expectPaddingZero(v);
  EXPECT_EQ(test::readBytes(dir.file("f.raw")), file) << "the file is never written";
  test::expectSameVoxels(v, load(dir.file("f.raw"), false, o));
}

TEST(MappedLoad, AFileCutShortWhileOpenReadsZerosAndIsOneSentence) {
  TempDir dir;
  const Volume src = pattern();
  test::writeBytes(dir.file("cut.raw"), bytesOf(src));
  LoadOptions o;
  o.raw = parseRawDescriptor("64x48x40:uint16");
  const Volume v = loadVolume(dir.file("cut.raw"), o);
  ASSERT_TRUE(v.mapped());
  ASSERT_EQ(::truncate(dir.file("cut.raw").c_str(), 4096), 0);
  // Every voxel is read: those past the new end read as zero instead of ending the program.
  std::uint64_t sum = 0, zeros = 0;
  for (std::int64_t i = 0; i < v.voxelCount(); ++i) {
    sum += v.as<std::uint16_t>()[i];
    zeros += v.as<std::uint16_t>()[i] == 0;
  }
  EXPECT_GT(sum, 0u);
  EXPECT_GE(zeros, std::uint64_t(v.voxelCount()) - 2048);
  EXPECT_EQ(v.fileProblem(),
            "cut.raw: the file was cut short while open (its missing voxels read as zero); "
            "reopen it to see what it holds now");
}

TEST(MappedLoad, AFileChangedInPlaceIsSaidButOneReplacedUnderItsNameIsNot) {
  TempDir dir;
  const Volume src = pattern({16, 16, 16});
  writeNrrd(src, dir.file("a.nrrd"));
  const Volume replaced = loadVolume(dir.file("a.nrrd"));
  ASSERT_TRUE(replaced.mapped());
  // A writer that saves to a new file and renames it over the old: the mapping keeps the file
  // opened, unchanged.
  writeNrrd(pattern({16, 16, 17}), dir.file("new.nrrd"));
  std::filesystem::rename(dir.file("new.nrrd"), dir.file("a.nrrd"));
  EXPECT_EQ(replaced.fileProblem(), "");
  EXPECT_EQ(bytesOf(replaced), bytesOf(src));
  // A writer that rewrites the file in place: said.
  const Volume inPlace = loadVolume(dir.file("a.nrrd"));
  ASSERT_TRUE(inPlace.mapped());
  const std::string before = test::readBytes(dir.file("a.nrrd"));
  {
    std::FILE* f = std::fopen(dir.file("a.nrrd").c_str(), "r+b");
    ASSERT_TRUE(f);
    std::fseek(f, long(before.size()) - 2, SEEK_SET);
    std::fputc('x', f);
    std::fclose(f);
  }
  // (the same mtime tick is possible on a coarse clock: the size changes too)
  {
    std::FILE* f = std::fopen(dir.file("a.nrrd").c_str(), "ab");
    ASSERT_TRUE(f);
    std::fputc('\n', f);
    std::fclose(f);
  }
  EXPECT_EQ(inPlace.fileProblem(),
            "a.nrrd: the file changed on disk while open (the view may mix old and new voxels); "
            "reopen it to see what it holds now");
}

}  // namespace
}  // namespace voxplore
