// DICOM series over time: temporal positions (TemporalPositionIdentifier, or each slice position
// repeated as 4D CT gives) become the steps of a time series, read one at a time; steps whose
// grids differ are refused in one sentence. Files written here by GDCM (dicom_writer.h).
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/file_info.h"
#include "dicom_writer.h"
#include "io/dicom.h"
#include "io/time_series.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::DicomSpec;

/// Three steps of four slices, step t holding values seriesValue(1000 t, ...); the steps are
/// written with their identifiers in the order 3, 1, 2 (the file names never tell the step).
void writeSteps(const std::string& dir, bool identified, glm::dvec3 lastOrigin = {-10, 20, -30}) {
  const int order[3] = {2, 0, 1};
  for (int n = 0; n < 3; ++n) {
    const int t = order[n];
    DicomSpec s;
    if (identified) {
      s.temporalPosition = t + 1;
      s.temporalPositions = 3;
    }
    test::writeDicomSeries(dir, s, 4, 1.5, t == 2 ? lastOrigin : glm::dvec3(-10, 20, -30), 1000 * t,
                           identified ? format("S", n, "_") : format("T", t, "_"));
  }
}

void expectSteps(const std::string& dir) {
  const VolumeHeader h = probeVolume(dir);
  EXPECT_EQ(h.timeSteps, 3u);
  EXPECT_EQ(h.dims, (Dims{5, 4, 4}));
  const TimeSeriesInfo info = describeTimeSeries(dir);
  EXPECT_EQ(info.steps, 3u);
  EXPECT_EQ(info.kind, "DICOM temporal positions");
  const auto list = listDicomSeries(dir);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].timeSteps, 3u);
  EXPECT_EQ(list[0].dims, (Dims{5, 4, 4}));
  EXPECT_EQ(list[0].slices, 12);
  for (std::size_t t = 0; t < 3; ++t) {
    LoadOptions o;
    o.time = t;
    const Volume v = loadVolume(dir, o);
    ASSERT_EQ(v.dims(), (Dims{5, 4, 4}));
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(v.at(3, 2, k), test::seriesValue(1000 * int(t), 3, 2, k)) << "step " << t;
  }
  LoadOptions o;
  o.time = 3;
  EXPECT_EQ(test::errorOf([&] { loadVolume(dir, o); }),
            baseName(dir) + ": time step 3 is out of range: the series holds 3 steps (0 to 2)");
}

TEST(DicomTime, TemporalPositionIdentifiersAreTheStepsInTheirOrder) {
  test::TempDir dir;
  writeSteps(dir.path().string(), true);
  expectSteps(dir.path().string());
}

TEST(DicomTime, RepeatedSlicePositionsAreTheStepsInInstanceOrder) {
  test::TempDir dir;
  writeSteps(dir.path().string(), false);
  expectSteps(dir.path().string());
}

TEST(DicomTime, StepsOfAnotherGridAreRefusedInOneSentence) {
  test::TempDir dir;
  writeSteps(dir.path().string(), true, {-10, 20, -20});
  const std::string msg = test::errorOf([&] { loadVolume(dir.path().string()); });
  EXPECT_NE(msg.find(": time step 2 ("), std::string::npos) << msg;
  EXPECT_NE(msg.find("differs in geometry from step 0"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  // A series where only some files carry the identifier.
  test::TempDir mixed;
  DicomSpec s;
  test::writeDicomSeries(mixed.path().string(), s, 3, 1.5, {0, 0, 0}, 0, "A");
  s.temporalPosition = 2;
  test::writeDicomSeries(mixed.path().string(), s, 3, 1.5, {0, 0, 0}, 0, "B");
  const std::string m = test::errorOf([&] { loadVolume(mixed.path().string()); });
  EXPECT_NE(m.find("some files carry TemporalPositionIdentifier (0020,0100) and others"),
            std::string::npos)
      << m;
}

}  // namespace
}  // namespace voxplore
