// Time series on the command line and in sessions: `--time` on info and render (step t renders
// as the 3D file of step t), `volume.time` kept by a session, and old sessions without it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/run_cli.h"
#include "core/image.h"
#include "io/image_io.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "session/session.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::Result;
using test::run;

/// Writes a numbered series step_0.nrrd ... of `steps` turbulence volumes (seeds 0, 1, ...),
/// and the same volumes as one 4D NRRD `four.nrrd`; returns the 3D files.
std::vector<std::string> writeSeries(const test::TempDir& dir, int steps) {
  std::vector<std::string> files;
  std::string payload;
  for (int t = 0; t < steps; ++t) {
    const std::string f = dir.file("step_" + std::to_string(t) + ".nrrd");
    const Result r =
        run({"generate", "turbulence", "--size", "12x10x8", "--seed", std::to_string(t), "-o", f});
    EXPECT_EQ(r.code, 0) << r.err;
    files.push_back(f);
    const Volume v = loadVolume(f);
    payload.append(reinterpret_cast<const char*>(v.data()), v.bytes());
  }
  test::writeBytes(dir.file("four.nrrd"), "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 12 10 8 " +
                                              std::to_string(steps) +
                                              "\nspacings: 1 1 1 nan\nencoding: raw\n\n" + payload);
  return files;
}

TEST(CliTime, InfoDescribesTheSeriesAndTheStepAsked) {
  test::TempDir dir;
  const auto files = writeSeries(dir, 3);
  Result r = run({"info", files[1], "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["time"]["steps"], 3);
  EXPECT_EQ(j["time"]["step"], 1);
  EXPECT_EQ(j["time"]["kind"], "numbered files");
  EXPECT_EQ(j["time"]["pattern"], "step_#.nrrd");
  const double step1Max = j["max"];
  r = run({"info", dir.file("four.nrrd"), "--time", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["time"]["steps"], 3);
  EXPECT_EQ(j["time"]["kind"], "4D file");
  EXPECT_EQ(j["max"].get<double>(), step1Max);
  r = run({"info", dir.path().string(), "--time", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("time      step 2 of 3 (0 to 2), numbered files step_#.nrrd: step_0.nrrd "
                       "to step_2.nrrd"),
            std::string::npos)
      << r.out;

  r = run({"info", files[0], "--time", "3"});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("time step 3 is out of range"), std::string::npos) << r.err;
  r = run({"info", files[0], "--time", "-1"});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--time = '-1'"), std::string::npos) << r.err;

  // A step that differs from step 0: one sentence naming its file.
  ASSERT_EQ(run({"generate", "sphere", "--size", "6", "-o", dir.file("step_3.nrrd")}).code, 0);
  r = run({"info", files[0]});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("step_3.nrrd: dims 6 x 6 x 6 differ from step 0's 12 x 10 x 8"),
            std::string::npos)
      << r.err;
}

TEST(CliTime, RenderOfStepTEqualsRenderOfItsFileAndTheSessionKeepsTheStep) {
  test::TempDir dir;
  const auto files = writeSeries(dir, 3);
  const std::string direct = dir.file("direct.exr"), viaSeries = dir.file("series.exr"),
                    via4d = dir.file("4d.exr"), again = dir.file("again.exr"),
                    sess = dir.file("s.voxplore");
  const std::vector<std::string> common = {"--renderer", "reference", "--size",     "20x16",
                                           "--orbit",    "20,30",     "--lighting", "diffuse"};
  auto render = [&](std::vector<std::string> args) {
    args.insert(args.begin(), "render");
    args.insert(args.end(), common.begin(), common.end());
    const Result r = run(args);
    EXPECT_EQ(r.code, 0) << r.err;
  };
  render({files[2], "-o", direct});
  render({files[0], "--time", "2", "--save-session", sess, "-o", viaSeries});
  render({dir.file("four.nrrd"), "--time", "2", "-o", via4d});
  EXPECT_EQ(compareImages(readImage(direct), readImage(viaSeries)).maxAbs, 0.0);
  EXPECT_EQ(compareImages(readImage(direct), readImage(via4d)).maxAbs, 0.0);
  render({files[0], "-o", again});  // another step: another image
  EXPECT_GT(compareImages(readImage(direct), readImage(again)).maxAbs, 0.0);

  // The session keeps the step and renders it again; --time overrides it.
  const Session s = loadSession(sess);
  ASSERT_TRUE(s.volume.time);
  EXPECT_EQ(*s.volume.time, 2u);
  Result r = run({"render", "--session", sess, "-o", again});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(compareImages(readImage(direct), readImage(again)).maxAbs, 0.0);
  r = run({"render", "--session", sess, "--time", "0", "-o", again});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(compareImages(readImage(direct), readImage(again)).maxAbs, 0.0);
}

TEST(CliTime, BenchSeriesStepsThroughTheStepsAskedFor) {
  test::TempDir dir;
  writeSeries(dir, 3);
  const std::string json = dir.file("series.json");
  const Result r = run({"bench", "--series", dir.file("four.nrrd"), "--time", "1", "--steps", "5",
                        "--size", "16", "--json", json});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("four.nrrd: 3 steps of 12 x 10 x 8 uint8"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(test::readBytes(json));
  ASSERT_EQ(j["rows"].size(), 2u);  // steps 1 and 2: the series ends there
  EXPECT_EQ(j["rows"][0]["step"], 1);
  EXPECT_EQ(j["rows"][1]["step"], 2);
  const Result bad = run({"bench", "--time", "1"});
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--time and --steps need --series"), std::string::npos) << bad.err;
}

TEST(CliTime, ASessionsTimeRoundTripsAndAnOldSessionHasNone) {
  const char* old = R"({"format": "voxplore-session", "version": 1,
    "volume": {"path": "four.nrrd"},
    "transferFunction": {"opacity": [[0, 0], [1, 1]], "color": [[0, [1, 1, 1]]]},
    "camera": {"eye": [0, 0, 5], "center": [0, 0, 0], "up": [0, 1, 0]}})";
  nlohmann::json j = nlohmann::json::parse(old);
  const Session s = sessionFromJson(j, "old.voxplore");
  EXPECT_FALSE(s.volume.time);
  EXPECT_FALSE(s.volume.loadOptions().time);
  EXPECT_FALSE(toJson(s)["volume"].contains("time"));
  j["volume"]["time"] = 7;
  const Session t = sessionFromJson(j, "t.voxplore");
  ASSERT_TRUE(t.volume.time);
  EXPECT_EQ(*t.volume.time, 7u);
  EXPECT_EQ(*t.volume.loadOptions().time, 7u);
  EXPECT_TRUE(t.warnings.empty());
  EXPECT_EQ(toJson(t)["volume"]["time"], 7);
  EXPECT_EQ(sessionFromJson(toJson(t), "again").volume.time, t.volume.time);
  for (const nlohmann::json& bad : {nlohmann::json(-1), nlohmann::json(1.5), nlohmann::json("2")}) {
    j["volume"]["time"] = bad;
    test::expectErrorContaining([&] { sessionFromJson(j, "bad.voxplore"); },
                                {"bad.voxplore: volume.time must be a whole number >= 0"});
  }
}

}  // namespace
}  // namespace voxplore
