// Time series: numbered files grouped into a series (numeric order, gaps, steps that differ),
// and 4D NRRD and NIfTI files whose steps read bit for bit as the same volumes written as 3D
// files.
#include "io/time_series.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "io/nifti_writer.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::TempDir;

/// A uint16 volume whose voxels differ with `step`.
Volume stepVolume(std::size_t step, Dims d = {5, 4, 3}, glm::dvec3 spacing = {0.5, 0.75, 2.0}) {
  Volume v(d, VoxelType::UInt16, spacing, {1, -2, 3});
  auto* p = v.as<std::uint16_t>();
  for (std::int64_t i = 0; i < v.voxelCount(); ++i)
    p[i] = static_cast<std::uint16_t>(1000 * step + 7 * static_cast<std::size_t>(i) % 997);
  v.finalize();
  return v;
}

std::string bytesOf(const Volume& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.bytes());
}

LoadOptions at(std::size_t t) {
  LoadOptions o;
  o.time = t;
  return o;
}

TEST(TimeSeries, NumberedFilesAreOrderedByNumberNotByName) {
  TempDir dir;
  const std::vector<std::size_t> numbers = {2, 10, 0, 1};
  for (std::size_t n : numbers)
    writeNrrd(stepVolume(n), dir.file("step_" + std::to_string(n) + ".nrrd"));
  writeNrrd(stepVolume(9), dir.file("other.nrrd"));  // no number: not in the series
  const auto s = findNumberedSeries(dir.file("step_2.nrrd"));
  ASSERT_TRUE(s);
  ASSERT_EQ(s->files.size(), 4u);
  EXPECT_EQ(baseName(s->files[0]), "step_0.nrrd");
  EXPECT_EQ(baseName(s->files[1]), "step_1.nrrd");
  EXPECT_EQ(baseName(s->files[2]), "step_2.nrrd");
  EXPECT_EQ(baseName(s->files[3]), "step_10.nrrd");
  EXPECT_EQ(s->pattern, "step_*.nrrd");
  EXPECT_NE(s->gapNote.find("jump from 2 to 10"), std::string::npos) << s->gapNote;
  EXPECT_EQ(stepOfFile(*s, dir.file("step_10.nrrd")), 3u);

  // A file alone reads itself; with a time, the series' step; the folder opens at step 0.
  test::expectSameVoxels(loadVolume(dir.file("step_2.nrrd")), stepVolume(2));
  test::expectSameVoxels(loadVolume(dir.file("step_2.nrrd"), at(3)), stepVolume(10));
  test::expectSameVoxels(loadVolume(dir.path().string()), stepVolume(0));
  test::expectSameVoxels(loadVolume(dir.path().string(), at(1)), stepVolume(1));
  EXPECT_EQ(probeVolume(dir.file("step_1.nrrd")).timeSteps, 4u);
  EXPECT_EQ(probeVolume(dir.file("other.nrrd")).timeSteps, 1u);
  test::expectErrorContaining([&] { loadVolume(dir.file("step_0.nrrd"), at(4)); },
                              {"step_0.nrrd", "time step 4", "holds 4 steps (0 to 3)"});

  const TimeSeriesInfo info = describeTimeSeries(dir.file("step_10.nrrd"));
  EXPECT_EQ(info.steps, 4u);
  EXPECT_EQ(info.kind, "numbered files");
  EXPECT_EQ(info.initialStep, 3u);
  EXPECT_EQ(info.firstFile, "step_0.nrrd");
  EXPECT_EQ(info.lastFile, "step_10.nrrd");
  ASSERT_EQ(info.notes.size(), 1u);
}

TEST(TimeSeries, ZeroPaddedNiftiNamesGiveAPatternAndNoGapNote) {
  TempDir dir;
  for (int t = 0; t < 3; ++t) {
    test::NiftiHeader h;
    h.dim[1] = 4;
    h.dim[2] = 3;
    h.dim[3] = 2;
    test::writeNifti(dir.file("t00" + std::to_string(t) + ".nii.gz"), h,
                     std::string(24, static_cast<char>(10 * t)), true);
  }
  const auto s = findNumberedSeries(dir.path().string());
  ASSERT_TRUE(s);
  EXPECT_EQ(s->pattern, "t###.nii.gz");
  EXPECT_TRUE(s->gapNote.empty());
  EXPECT_EQ(loadVolume(dir.file("t000.nii.gz"), at(2)).maxValue(), 20.0);
}

TEST(TimeSeries, ALonelyNumberedFileAndImageSlicesAreNoSeries) {
  TempDir dir;
  writeNrrd(stepVolume(0), dir.file("scan_1.nrrd"));
  writeNrrd(stepVolume(1), dir.file("scan_1.nii.nrrd.txt"));
  EXPECT_FALSE(findNumberedSeries(dir.file("scan_1.nrrd")));
  // .tif and .png files are slices of one volume (a TIFF stack), never steps.
  TempDir slices;
  for (int i = 0; i < 3; ++i)
    test::writeBytes(slices.file("slice_" + std::to_string(i) + ".tif"), "x");
  EXPECT_FALSE(findNumberedSeries(slices.file("slice_1.tif")));
  EXPECT_FALSE(findNumberedSeries(slices.path().string()));
  EXPECT_EQ(detectVolumeFormat(slices.path().string(), false), VolumeFormat::TiffStack);
}

TEST(TimeSeries, AStepThatDiffersFromStepZeroIsOneSentenceNamingItsFile) {
  TempDir dir;
  writeNrrd(stepVolume(0), dir.file("run_000.nrrd"));
  writeNrrd(stepVolume(1), dir.file("run_001.nrrd"));
  writeNrrd(stepVolume(2, {5, 4, 2}), dir.file("run_002.nrrd"));
  writeNrrd(stepVolume(3, {5, 4, 3}, {1, 1, 1}), dir.file("run_003.nrrd"));
  test::expectSameVoxels(loadVolume(dir.file("run_000.nrrd"), at(1)), stepVolume(1));
  test::expectErrorContaining(
      [&] { loadVolume(dir.file("run_000.nrrd"), at(2)); },
      {"run_002.nrrd: dims 5 x 4 x 2 differ from step 0's 5 x 4 x 3", "run_000.nrrd"});
  test::expectErrorContaining([&] { loadVolume(dir.file("run_000.nrrd"), at(3)); },
                              {"run_003.nrrd: spacing 1, 1, 1 differs from step 0's"});
  test::expectErrorContaining([&] { checkTimeSeriesSteps(dir.file("run_001.nrrd")); },
                              {"run_002.nrrd", "dims"});
  // The file itself still opens alone, as before series existed.
  test::expectSameVoxels(loadVolume(dir.file("run_002.nrrd")), stepVolume(2, {5, 4, 2}));
}

TEST(TimeSeries, TwoFilesOfOneNumberOrTwoSeriesInAFolderAreRefused) {
  TempDir dir;
  writeNrrd(stepVolume(0), dir.file("a_1.nrrd"));
  writeNrrd(stepVolume(1), dir.file("a_01.nrrd"));
  test::expectErrorContaining([&] { findNumberedSeries(dir.file("a_1.nrrd")); },
                              {"a_01.nrrd and a_1.nrrd both have the number 1"});
  TempDir two;
  for (const char* n : {"a_1.nrrd", "a_2.nrrd", "b_1.nrrd", "b_2.nrrd"})
    writeNrrd(stepVolume(0), two.file(n));
  test::expectErrorContaining([&] { findNumberedSeries(two.path().string()); },
                              {"several numbered series", "a_*.nrrd", "b_*.nrrd"});
  test::expectSameVoxels(loadVolume(two.file("b_2.nrrd"), at(0)), stepVolume(0));
}

std::string nrrd4dHeader(const Volume& v, std::size_t steps, const std::string& encoding,
                         const std::string& extra = "") {
  const Dims& d = v.dims();
  return "NRRD0005\ntype: uint16\ndimension: 4\nsizes: " + std::to_string(d[0]) + " " +
         std::to_string(d[1]) + " " + std::to_string(d[2]) + " " + std::to_string(steps) +
         "\nspace dimension: 3\nspace directions: (0.5,0,0) (0,0.75,0) (0,0,2) none\n"
         "space origin: (1,-2,3)\nkinds: domain domain domain time\nendian: little\n"
         "encoding: " +
         encoding + "\n" + extra + "\n";
}

TEST(TimeSeries, FourDNrrdStepsEqualTheVolumesWrittenAs3D) {
  TempDir dir;
  constexpr std::size_t kSteps = 4;
  std::string payload;
  for (std::size_t t = 0; t < kSteps; ++t) payload += bytesOf(stepVolume(t));
  const std::string raw = dir.file("raw4d.nrrd"), gz = dir.file("gz4d.nrrd");
  test::writeBytes(raw, nrrd4dHeader(stepVolume(0), kSteps, "raw") + payload);
  {
    std::string gzBytes;
    test::gzipFile(dir.file("payload.gz"), payload);
    test::writeBytes(
        gz, nrrd4dHeader(stepVolume(0), kSteps, "gzip") + test::readBytes(dir.file("payload.gz")));
  }
  for (const std::string& path : {raw, gz}) {
    SCOPED_TRACE(path);
    const VolumeHeader h = probeVolume(path);
    EXPECT_EQ(h.timeSteps, kSteps);
    EXPECT_EQ(h.dims, (Dims{5, 4, 3}));
    for (std::size_t t = 0; t < kSteps; ++t) {
      const std::string as3d = dir.file("step" + std::to_string(t) + ".nrrd.3d");
      writeNrrd(stepVolume(t), as3d);
      test::expectSameVoxels(loadVolume(path, at(t)), loadVolume(as3d));
    }
    test::expectSameVoxels(loadVolume(path), stepVolume(0));  // no time: step 0
    test::expectErrorContaining([&] { loadVolume(path, at(kSteps)); },
                                {"time step 4 is out of range", "holds 4 steps (0 to 3)"});
  }
  EXPECT_EQ(describeTimeSeries(raw).kind, "4D file");
  // A 3D file has one step.
  writeNrrd(stepVolume(0), dir.file("three.nrrd"));
  test::expectErrorContaining([&] { loadVolume(dir.file("three.nrrd"), at(1)); },
                              {"three.nrrd: time step 1 is out of range", "holds one step"});
}

TEST(TimeSeries, MalformedFourDNrrdIsOneSentence) {
  TempDir dir;
  const Volume v = stepVolume(0);
  const std::string path = dir.file("bad.nrrd");
  // Too short: three of the four steps.
  test::writeBytes(path, nrrd4dHeader(v, 4, "raw") + bytesOf(v) + bytesOf(v) + bytesOf(v));
  test::expectErrorContaining([&] { loadVolume(path); },
                              {"bad.nrrd: declares 4 time steps of 120 bytes", "holds only"});
  // A step count whose bytes overflow.
  test::writeBytes(path, nrrd4dHeader(v, std::size_t{1} << 60, "raw") + bytesOf(v));
  test::expectErrorContaining([&] { probeVolume(path); }, {"bad.nrrd: sizes[3]", "overflow"});
  // The time axis must be the fourth, after three space directions.
  std::string h = nrrd4dHeader(v, 1, "raw");
  h.replace(h.find("domain domain domain time"), 25, "vector domain domain domain");
  test::writeBytes(path, h + bytesOf(v));
  test::expectErrorContaining([&] { probeVolume(path); }, {"bad.nrrd: kinds[0] = 'vector'"});
  h = nrrd4dHeader(v, 1, "raw");
  h.replace(h.find("(0.5,0,0) (0,0.75,0) (0,0,2) none"), 33, "none (0.5,0,0) (0,0.75,0) (0,0,2)");
  test::writeBytes(path, h + bytesOf(v));
  test::expectErrorContaining([&] { probeVolume(path); }, {"bad.nrrd: space directions", "none"});
  h = nrrd4dHeader(v, 2, "raw");
  h.replace(h.find("dimension: 4"), 12, "dimension: 5");
  test::writeBytes(path, h + bytesOf(v));
  test::expectErrorContaining([&] { probeVolume(path); }, {"bad.nrrd: dimension = 5"});
}

test::NiftiHeader nifti4d(std::size_t steps) {
  test::NiftiHeader h;
  h.dim[0] = 4;
  h.dim[1] = 5;
  h.dim[2] = 4;
  h.dim[3] = 3;
  h.dim[4] = static_cast<std::int16_t>(steps);
  h.datatype = 512;  // uint16
  h.bitpix = 16;
  h.pixdim[1] = 0.5f;
  h.pixdim[2] = 0.75f;
  h.pixdim[3] = 2.0f;
  return h;
}

TEST(TimeSeries, FourDNiftiStepsEqualTheVolumesWrittenAs3D) {
  TempDir dir;
  constexpr std::size_t kSteps = 3;
  std::string payload;
  for (std::size_t t = 0; t < kSteps; ++t) payload += bytesOf(stepVolume(t));
  for (bool gzip : {false, true}) {
    SCOPED_TRACE(gzip);
    const std::string path = dir.file(gzip ? "4d.nii.gz" : "4d.nii");
    test::writeNifti(path, nifti4d(kSteps), payload, gzip);
    EXPECT_EQ(probeVolume(path).timeSteps, kSteps);
    for (std::size_t t = 0; t < kSteps; ++t) {
      const std::string as3d = dir.file("step" + std::to_string(t) + (gzip ? ".nii.gz" : ".nii"));
      test::NiftiHeader h3 = nifti4d(1);
      h3.dim[0] = 3;
      test::writeNifti(as3d, h3, bytesOf(stepVolume(t)), gzip);
      test::expectSameVoxels(loadVolume(path, at(t)), loadVolume(as3d));
      EXPECT_TRUE(loadVolume(path, at(t)).notes().empty());
    }
    test::expectErrorContaining([&] { loadVolume(path, at(3)); }, {"time step 3", "(0 to 2)"});
  }
}

TEST(TimeSeries, MalformedFourDNiftiIsOneSentence) {
  TempDir dir;
  const std::string path = dir.file("bad.nii");
  test::writeNifti(path, nifti4d(3), bytesOf(stepVolume(0)) + bytesOf(stepVolume(1)));
  test::expectErrorContaining([&] { loadVolume(path); },
                              {"bad.nii: declares 3 time steps of 120 bytes", "holds only"});
  test::NiftiHeader h = nifti4d(32767);
  h.dim[0] = 5;
  h.dim[1] = h.dim[2] = h.dim[3] = h.dim[5] = 32767;
  h.datatype = 64;  // float64
  h.bitpix = 64;
  test::writeNifti(path, h, "");
  test::expectErrorContaining([&] { probeVolume(path); }, {"bad.nii", "overflow"});
}

}  // namespace
}  // namespace voxplore
