// The histogram and value range over all steps of a series (io/series_range.h): equal to those
// of all the steps' voxels together, one step in memory at a time.
#include "io/series_range.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "io/hdf5_writer.h"
#include "io/nrrd.h"
#include "io/time_series.h"
#include "test_util.h"

namespace voxplore {
namespace {

/// The steps stacked along z into one volume: the brute-force answer.
Volume stacked(const std::vector<Volume>& steps) {
  const Dims d = steps.front().dims();
  Volume all({d[0], d[1], d[2] * std::int64_t(steps.size())}, steps.front().type(), {1, 1, 1},
             {0, 0, 0});
  std::uint8_t* out = all.data();
  for (const Volume& v : steps) {
    std::memcpy(out, v.data(), v.bytes());
    out += v.bytes();
  }
  all.finalize();
  return all;
}

void expectBruteForce(const SeriesRange& r, const std::vector<Volume>& steps) {
  const Volume all = stacked(steps);
  EXPECT_EQ(r.steps, steps.size());
  EXPECT_EQ(r.lo, all.minValue());
  EXPECT_EQ(r.hi, all.maxValue());
  const Histogram h = all.histogram(histogramBins(all.type(), all.minValue(), all.maxValue()));
  EXPECT_EQ(r.histogram.lo, h.lo);
  EXPECT_EQ(r.histogram.hi, h.hi);
  EXPECT_EQ(r.histogram.counts, h.counts);
}

TEST(SeriesRange, FloatStepsOfDifferentRangesMergeAsTheirVoxelsTogether) {
  test::TempDir dir;
  std::vector<Volume> steps;
  for (int t = 0; t < 4; ++t) {
    // Ranges that overlap only partly and grow with the step, so no step's range is the series'.
    steps.push_back(test::makeVolume({9, 7, 5}, [t](int i, int j, int k) {
      return (i * 0.37 + j * 1.9 - k * 0.6) * (t + 1) + 3.0 * t;
    }));
    writeNrrd(steps.back(), dir.file("step_" + std::to_string(t) + ".nrrd"));
  }
  const std::string first = dir.file("step_0.nrrd");
  const SeriesRange r = seriesRange(first, {}, 4);
  expectBruteForce(r, steps);
  EXPECT_LT(r.lo, steps[3].minValue());
  EXPECT_GT(r.hi, steps[0].maxValue());
  EXPECT_EQ(r.histogram.counts.size(), 256u);
}

TEST(SeriesRange, IntegerStepsOfAFourDFileGetABinALevel) {
  test::TempDir dir;
  std::vector<Volume> steps;
  for (int t = 0; t < 3; ++t) {
    const Volume f = test::makeVolume({6, 5, 4}, [t](int i, int j, int k) {
      return (i + j * 3 + k * 7 + 11 * t) % (40 + 30 * t);
    });
    Volume u8(f.dims(), VoxelType::UInt8, {1, 1, 1}, {0, 0, 0});
    for (std::int64_t n = 0; n < f.voxelCount(); ++n) u8.data()[n] = std::uint8_t(f.as<float>()[n]);
    u8.finalize();
    steps.push_back(std::move(u8));
  }
  const std::string path = dir.file("run.h5");
  test::writeHdf5Steps(path, "/v", steps);
  const SeriesRange r = seriesRange(path, {}, 3);
  expectBruteForce(r, steps);
  EXPECT_EQ(r.histogram.counts.size(), std::size_t(r.hi - r.lo + 1));  // under 256 levels
}

TEST(SeriesRange, ProgressRisesToOneAndCancelStops) {
  test::TempDir dir;
  std::vector<Volume> steps;
  for (int t = 0; t < 3; ++t)
    steps.push_back(test::makeVolume({4, 4, 4}, [t](int i, int, int) { return i + t; }));
  const std::string path = dir.file("run.h5");
  test::writeHdf5Steps(path, "/v", steps);
  double last = 0;
  bool rising = true;
  seriesRange(path, {}, 3, [&](double f) {
    rising = rising && f >= last;
    last = f;
    return true;
  });
  EXPECT_TRUE(rising);
  EXPECT_DOUBLE_EQ(last, 1.0);
  int reports = 0;
  EXPECT_EQ(test::errorOf([&] { seriesRange(path, {}, 3, [&](double) { return ++reports < 3; }); }),
            "loading cancelled");
}

}  // namespace
}  // namespace voxplore
