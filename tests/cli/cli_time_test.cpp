// Time series on the command line and in sessions: `--time` on info and render (step t renders
// as the 3D file of step t), `volume.time` kept by a session, and old sessions without it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/run_cli.h"
#include "core/image.h"
#include "core/transfer_function.h"
#include "io/hdf5_writer.h"
#include "io/image_io.h"
#include "io/nrrd.h"
#include "io/series_range.h"
#include "io/volume_io.h"
#include "sample_files.h"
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

/// `voxplore render ARGS` at one small fixed view (reference renderer, diffuse), expected to
/// succeed.
void renderSmall(std::vector<std::string> args) {
  args.insert(args.begin(), "render");
  for (const char* a :
       {"--renderer", "reference", "--size", "20x16", "--orbit", "20,30", "--lighting", "diffuse"})
    args.push_back(a);
  const Result r = run(args);
  EXPECT_EQ(r.code, 0) << r.err;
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
  renderSmall({files[2], "-o", direct});
  renderSmall({files[0], "--time", "2", "--save-session", sess, "-o", viaSeries});
  renderSmall({dir.file("four.nrrd"), "--time", "2", "-o", via4d});
  EXPECT_EQ(compareImages(readImage(direct), readImage(viaSeries)).maxAbs, 0.0);
  EXPECT_EQ(compareImages(readImage(direct), readImage(via4d)).maxAbs, 0.0);
  renderSmall({files[0], "-o", again});  // another step: another image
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

TEST(CliTime, AFourDHdf5DatasetIsListedRenderedByStepAndBenchedAsTheNrrdSeries) {
  test::TempDir dir;
  const auto files = writeSeries(dir, 3);
  std::vector<Volume> steps;
  for (const auto& f : files) steps.push_back(loadVolume(f));
  const std::string h5 = dir.file("run.h5");
  test::Hdf5StepsLayout chunked;
  chunked.chunk = {1, 4, 10, 12};
  test::writeHdf5Steps(h5, "/series/density", steps, chunked);
  test::writeHdf5Volume(h5, "/mask", steps[0], true);

  Result r = run({"info", h5});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "run.h5: HDF5 file with 2 volume datasets (choose one with --dataset)\n"
            "  /mask  12 x 10 x 8  uint8\n"
            "  /series/density  12 x 10 x 8  uint8  (time, z, y, x)  3 time steps  chunked  "
            "deflate\n");
  r = run({"info", h5, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["datasets"][0]["time_steps"], 1);
  EXPECT_EQ(j["datasets"][1]["time_steps"], 3);
  r = run({"info", h5, "--dataset", "/series/density", "--time", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["time"]["steps"], 3);
  EXPECT_EQ(j["time"]["step"], 1);
  EXPECT_EQ(j["time"]["kind"], "4D file");
  EXPECT_EQ(j["time_steps"], 3);
  EXPECT_EQ(j["max"].get<double>(), steps[1].maxValue());
  r = run({"info", h5, "--dataset", "/series/density", "--time", "3"});
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.err,
            "voxplore: run.h5: time step 3 is out of range: the file holds 3 steps (0 to 2)\n");

  // Step 2 renders as its NRRD, and the session keeps the dataset and the step.
  const std::string direct = dir.file("direct.exr"), viaH5 = dir.file("h5.exr"),
                    again = dir.file("again.exr"), sess = dir.file("s.voxplore");
  renderSmall({files[2], "-o", direct});
  renderSmall(
      {h5, "--dataset", "/series/density", "--time", "2", "--save-session", sess, "-o", viaH5});
  EXPECT_EQ(compareImages(readImage(direct), readImage(viaH5)).maxAbs, 0.0);
  const Session s = loadSession(sess);
  EXPECT_EQ(s.volume.dataset, "/series/density");
  EXPECT_EQ(s.volume.time, std::optional<std::size_t>(2));
  r = run({"render", "--session", sess, "-o", again});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(compareImages(readImage(direct), readImage(again)).maxAbs, 0.0);

  const std::string json = dir.file("bench.json");
  r = run({"bench", "--series", h5, "--dataset", "/series/density", "--time", "1", "--size", "16",
           "--json", json});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("run.h5: 3 steps of 12 x 10 x 8 uint8"), std::string::npos) << r.out;
  j = nlohmann::json::parse(test::readBytes(json));
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_EQ(j["rows"][1]["step"], 2);
  r = run({"bench", "--dataset", "/series/density"});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--dataset and --channel need --series"), std::string::npos) << r.err;
}

TEST(CliTime, BenchSeriesReadsTheChannelAsked) {
  test::TempDir dir;
  const std::string tif = dir.file("cells.ome.tif");
  test::writeChannelTiff(tif, 2);
  const std::string json = dir.file("bench.json");
  Result r = run(
      {"bench", "--series", tif, "--channel", "1", "--steps", "1", "--size", "16", "--json", json});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cells.ome.tif: 1 steps of 5 x 4 x 3 uint16"), std::string::npos) << r.out;
  // The channel reaches the reader: one it does not have is refused as info refuses it.
  const Result info = run({"info", tif, "--channel", "2"});
  ASSERT_NE(info.code, 0);
  r = run({"bench", "--series", tif, "--channel", "2", "--steps", "1", "--size", "16"});
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.err, info.err);
}

TEST(CliTime, RangeOverAllStepsMapsPresetsOntoEveryStepsValuesAlsoFromASession) {
  test::TempDir dir;
  std::vector<std::string> files;  // ramps whose range grows with the step
  for (int t = 0; t < 3; ++t) {
    files.push_back(dir.file("ramp_" + std::to_string(t) + ".nrrd"));
    writeNrrd(
        test::makeVolume({12, 10, 8}, [t](int i, int j, int k) { return (i + j + k) * (t + 1); }),
        files.back());
  }
  const SeriesRange all = seriesRange(files[0], {}, 3);
  ASSERT_NE(all.hi, loadVolume(files[0]).maxValue());  // the steps' ranges differ
  saveTransferFunction(preset("viridis", all.lo, all.hi), dir.file("all.json"));
  const std::vector<std::string> common = {"--renderer", "reference", "--size",
                                           "20x16",      "--orbit",   "20,30"};
  auto render = [&](std::vector<std::string> args, const std::string& out) {
    args.insert(args.begin(), "render");
    args.insert(args.end(), common.begin(), common.end());
    args.insert(args.end(), {"-o", out});
    const Result r = run(args);
    EXPECT_EQ(r.code, 0) << r.err;
    return readImage(out);
  };
  const std::string sess = dir.file("s.voxplore");
  const Image expected = render({files[0], "--tf", dir.file("all.json")}, dir.file("e.exr"));
  const Image viaFlag = render(
      {files[0], "--preset", "viridis", "--value-range", "all-steps", "--save-session", sess},
      dir.file("f.exr"));
  EXPECT_EQ(compareImages(expected, viaFlag).maxAbs, 0.0);
  const Image perStep = render({files[0], "--preset", "viridis"}, dir.file("p.exr"));
  EXPECT_GT(compareImages(expected, perStep).maxAbs, 0.0);
  // The session keeps the choice; a preset given with it spans all steps again.
  const auto j = nlohmann::json::parse(test::readBytes(sess));
  EXPECT_EQ(j["volume"]["valueRange"], "allSteps");
  EXPECT_EQ(
      compareImages(expected, render({"--session", sess, "--preset", "viridis"}, dir.file("s.exr")))
          .maxAbs,
      0.0);
  const Result bad = run({"render", files[0], "--value-range", "every", "-o", dir.file("x.png")});
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--value-range = 'every', must be step or all-steps"), std::string::npos)
      << bad.err;
}

TEST(CliTime, ASessionsValueRangeRoundTripsAndAnOldSessionHasTheStepsOwn) {
  const char* old = R"({"format": "voxplore-session", "version": 1,
    "volume": {"path": "four.nrrd"},
    "transferFunction": {"opacity": [[0, 0], [1, 1]], "color": [[0, [1, 1, 1]]]},
    "camera": {"eye": [0, 0, 5], "center": [0, 0, 0], "up": [0, 1, 0]}})";
  nlohmann::json j = nlohmann::json::parse(old);
  const Session s = sessionFromJson(j, "old.voxplore");
  EXPECT_EQ(s.volume.valueRange, ValueRange::Step);
  EXPECT_FALSE(toJson(s)["volume"].contains("valueRange"));
  j["volume"]["valueRange"] = "allSteps";
  const Session a = sessionFromJson(j, "a.voxplore");
  EXPECT_EQ(a.volume.valueRange, ValueRange::AllSteps);
  EXPECT_TRUE(a.warnings.empty());
  EXPECT_EQ(toJson(a)["volume"]["valueRange"], "allSteps");
  EXPECT_EQ(sessionFromJson(toJson(a), "again").volume.valueRange, ValueRange::AllSteps);
  j["volume"]["valueRange"] = "step";
  EXPECT_EQ(sessionFromJson(j, "s.voxplore").volume.valueRange, ValueRange::Step);
  for (const nlohmann::json& bad : {nlohmann::json("all"), nlohmann::json(true)}) {
    j["volume"]["valueRange"] = bad;
    test::expectErrorContaining(
        [&] { sessionFromJson(j, "bad.voxplore"); },
        {"bad.voxplore: volume.valueRange must be \"step\" or \"allSteps\""});
  }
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
