// 4D HDF5 datasets (time, z, y, x): listed with their steps, probed, and read one step at a time
// through loadVolume's time option; written here with the HDF5 C API.
#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "io/hdf5_reader.h"
#include "io/hdf5_writer.h"
#include "io/time_series.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

/// Step t of a series: a ramp whose values move with the step, distinct in every step.
Volume step(int t) {
  return test::makeVolume(
      {7, 6, 5}, [t](int i, int j, int k) { return i + 10 * j + 100 * k + 1000 * t; }, {1, 1, 1});
}

std::vector<Volume> steps(int n) {
  std::vector<Volume> out;
  for (int t = 0; t < n; ++t) out.push_back(step(t));
  return out;
}

void expectSameVoxels(const Volume& a, const Volume& b) {
  ASSERT_EQ(a.dims(), b.dims());
  ASSERT_EQ(a.type(), b.type());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.bytes()), 0);
}

TEST(Hdf5Series, AFourDDatasetIsListedWithItsStepsBesideTheThreeDOnes) {
  test::TempDir dir;
  const std::string path = dir.file("run.h5");
  test::writeHdf5Steps(path, "/fields/temp", steps(4));
  test::writeHdf5Volume(path, "/mask", step(0), true);
  const auto list = listHdf5Datasets(path);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].path, "/fields/temp");
  EXPECT_EQ(list[0].rank, 4);
  EXPECT_EQ(list[0].timeSteps, 4u);
  EXPECT_EQ(list[0].dims, (Dims{7, 6, 5}));
  EXPECT_EQ(list[1].path, "/mask");
  EXPECT_EQ(list[1].rank, 3);
  EXPECT_EQ(list[1].timeSteps, 1u);
  LoadOptions o;
  o.dataset = "/fields/temp";
  const VolumeHeader h = probeVolume(path, o);
  EXPECT_EQ(h.timeSteps, 4u);
  EXPECT_EQ(h.dims, (Dims{7, 6, 5}));
  const TimeSeriesInfo info = describeTimeSeries(path, o);
  EXPECT_EQ(info.steps, 4u);
  EXPECT_EQ(info.kind, "4D file");
  o.dataset = "/mask";
  EXPECT_EQ(probeVolume(path, o).timeSteps, 1u);
}

TEST(Hdf5Series, EachStepReadsItsOwnVoxelsContiguousOrChunkedAcrossSteps) {
  test::TempDir dir;
  const auto series = steps(5);
  const std::string contiguous = dir.file("contiguous.h5"), chunked = dir.file("chunked.h5");
  test::writeHdf5Steps(contiguous, "/v", series);
  test::Hdf5StepsLayout layout;
  layout.chunk = {2, 2, 4, 3};  // chunks spanning two steps and cut across every axis
  test::writeHdf5Steps(chunked, "/v", series, layout);
  for (const std::string& path : {contiguous, chunked})
    for (std::size_t t = 0; t < series.size(); ++t) {
      SCOPED_TRACE(path + " step " + std::to_string(t));
      LoadOptions o;
      o.time = t;
      const Volume v = loadVolume(path, o);  // the only dataset: no name needed
      expectSameVoxels(v, series[t]);
      // One step in memory: the volume is one step's size.
      EXPECT_EQ(v.bytes(), series[t].bytes());
      EXPECT_EQ(v.maxValue(), series[t].maxValue());
      bool noted = false;
      for (const auto& n : v.notes()) noted = noted || n == format("time step ", t, " of 5 read");
      EXPECT_TRUE(noted);
    }
  // Without a time, step 0.
  expectSameVoxels(loadVolume(chunked), series[0]);
}

TEST(Hdf5Series, AStepPastTheLastIsRefusedInOneSentence) {
  test::TempDir dir;
  const std::string path = dir.file("three.h5");
  test::writeHdf5Steps(path, "/v", steps(3));
  LoadOptions o;
  o.time = 3;
  const std::string expected =
      "three.h5: time step 3 is out of range: the file holds 3 steps (0 to 2)";
  EXPECT_EQ(test::errorOf([&] { loadVolume(path, o); }), expected);
  EXPECT_EQ(test::errorOf([&] { probeVolume(path, o); }), expected);
  EXPECT_EQ(test::errorOf([&] { readHdf5(path, "/v", {}, 3); }), expected);
  // A 3D dataset has one step.
  const std::string flat = dir.file("flat.h5");
  test::writeHdf5Volume(flat, "/v", step(0));
  o.time = 1;
  EXPECT_EQ(test::errorOf([&] { loadVolume(flat, o); }),
            "flat.h5: time step 1 is out of range: the file holds one step (0)");
}

}  // namespace
}  // namespace voxplore
