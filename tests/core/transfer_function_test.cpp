#include "core/transfer_function.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "test_util.h"

namespace voxplore {
namespace {

TransferFunction sample() {
  TransferFunction tf;
  tf.opacity = {{0, 0}, {10, 0.5}, {20, 1.0}};
  tf.color = {{0, {1, 0, 0}}, {20, {0, 0, 1}}};
  tf.referenceLength = 0.5;
  return tf;
}

TEST(TransferFunction, InterpolatesLinearlyAndKeepsEndValuesOutside) {
  const TransferFunction tf = sample();
  EXPECT_DOUBLE_EQ(tf.opacityAt(5), 0.25);
  EXPECT_DOUBLE_EQ(tf.opacityAt(-100), 0);
  EXPECT_DOUBLE_EQ(tf.opacityAt(100), 1.0);
  EXPECT_DOUBLE_EQ(tf.colorAt(10).r, 0.5);
  EXPECT_DOUBLE_EQ(tf.colorAt(30).b, 1.0);
}

TEST(TransferFunction, StepOfTwoPointsAtOneValueIsSharp) {
  TransferFunction tf;
  tf.opacity = {{0, 0}, {5, 0}, {5, 1}, {10, 1}};
  EXPECT_DOUBLE_EQ(tf.opacityAt(4.999), 0);
  EXPECT_DOUBLE_EQ(tf.opacityAt(5.001), 1);
  EXPECT_NO_THROW(tf.validate("step"));
}

TEST(TransferFunction, ExtinctionClampsFullOpacity) {
  EXPECT_NEAR(extinction(1.0, 1.0), -std::log(1e-6), 1e-9);
  EXPECT_EQ(extinction(1.0, 1.0), extinction(0.9999999, 1.0));
  EXPECT_DOUBLE_EQ(extinction(0.0, 2.0), 0.0);
  EXPECT_NEAR(extinction(0.5, 2.0), std::log(2.0) / 2.0, 1e-15);
}

TEST(TransferFunction, MeanExtinctionMatchesNumericalQuadrature) {
  const TransferFunction tf = sample();
  for (auto [a, b] : {std::pair{0.0, 20.0}, {3.0, 17.0}, {12.0, 8.0}, {-5.0, 25.0}, {9.9, 10.1}}) {
    const int n = 200000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double v = a + (b - a) * (i + 0.5) / n;
      sum += extinction(tf.opacityAt(v), 0.5);
    }
    EXPECT_NEAR(meanExtinction(tf, a, b, 0.5), sum / n, 1e-6 * (1 + sum / n)) << a << " " << b;
    glm::dvec3 e(0);
    for (int i = 0; i < n; ++i) {
      const double v = a + (b - a) * (i + 0.5) / n;
      e += tf.colorAt(v) * extinction(tf.opacityAt(v), 0.5);
    }
    e /= double(n);
    const glm::dvec3 m = meanEmission(tf, a, b, 0.5);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c], e[c], 1e-5 * (1 + e[c])) << a << " " << b;
  }
}

TEST(TransferFunction, JsonRoundTrips) {
  test::TempDir dir;
  const TransferFunction tf = sample();
  saveTransferFunction(tf, dir.file("tf.json"));
  const TransferFunction back = loadTransferFunction(dir.file("tf.json"));
  ASSERT_EQ(back.opacity.size(), 3u);
  EXPECT_EQ(back.opacity[1].value, 10);
  EXPECT_EQ(back.opacity[1].opacity, 0.5);
  EXPECT_EQ(back.color[1].color, tf.color[1].color);
  EXPECT_EQ(back.referenceLength, 0.5);
}

TEST(TransferFunction, SavingOnAFullDiskIsAnErrorAndKeepsTheEarlierFile) {
  test::TempDir dir;
  TransferFunction tf;  // 500 points: a file of several kilobytes
  for (int i = 0; i < 500; ++i) tf.opacity.push_back({double(i), (i % 10) / 10.0});
  test::expectFailedWriteLeavesNoTrace(dir.file("tf.json"),
                                       [&] { saveTransferFunction(tf, dir.file("tf.json")); });
}

TEST(TransferFunction, MalformedFilesAreRefusedWithTheField) {
  test::TempDir dir;
  auto refuse = [&](const std::string& text, std::initializer_list<std::string> parts) {
    test::writeBytes(dir.file("bad.json"), text);
    test::expectErrorContaining([&] { loadTransferFunction(dir.file("bad.json")); }, parts);
  };
  refuse("{", {"bad.json", "not valid JSON"});
  refuse(R"({"opacity": [[1, 0.5], [0, 0.2]]})", {"bad.json", "not sorted"});
  refuse(R"({"opacity": [[0, 1.5]]})", {"opacity[0]", "[0, 1]"});
  refuse(R"({"opacity": [[0]]})", {"opacity[0]"});
  refuse(R"({"color": [[0, [1, 2, 0]]]})", {"color[0]"});
  refuse(R"({"referenceLength": -1})", {"referenceLength"});
  refuse(R"([1, 2])", {"must be a JSON object"});
}

TEST(TransferFunction, PresetsMapOntoTheValueRangeUnlessInDataUnits) {
  for (const auto& name : presetNames()) {
    const TransferFunction tf = preset(name, 100, 300);
    EXPECT_NO_THROW(tf.validate(name));
    EXPECT_FALSE(tf.opacity.empty()) << name;
  }
  const TransferFunction g = preset("grayscale", 100, 300);
  EXPECT_EQ(g.opacity.front().value, 100);
  EXPECT_EQ(g.opacity.back().value, 300);
  const TransferFunction bone = preset("ct-bone", 0, 1);  // Hounsfield units, not mapped
  EXPECT_EQ(bone.opacity.front().value, -1024);
  EXPECT_THROW(preset("nope", 0, 1), Error);
  // mri-brain is the shared MRI's cortex TF, in its data units, per 0.5 mm.
  const TransferFunction brain = preset("mri-brain", 0, 255);
  EXPECT_NEAR(brain.opacityAt(90), 0.3, 1e-12);
  EXPECT_EQ(brain.referenceLength, 0.5);
}

}  // namespace
}  // namespace voxplore
