// The `voxplore` subcommands in-process: generate -> info -> render -> compare, session round
// trips, and one clear sentence for every bad input.
#include "cli.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "accuracy.h"
#include "cli_args.h"
#include "core/image.h"
#include "io/image_io.h"
#include "io/volume_io.h"
#include "kernels/dispatch.h"
#include "procedural/procedural.h"
#include "quadrature.h"
#include "render/reference_renderer.h"
#include "session/session.h"
#include "test_util.h"

namespace voxplore {
namespace {

struct Result {
  int code;
  std::string out, err;
};

Result run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = cli::run(args, out, err);
  return {code, out.str(), err.str()};
}

TEST(Cli, GenerateInfoRenderCompare) {
  test::TempDir dir;
  const std::string vol = dir.file("ml.nrrd");
  Result r = run({"generate", "marschner-lobb", "--size", "24", "-o", vol});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"info", vol, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["dims"], nlohmann::json({24, 24, 24}));
  EXPECT_EQ(info["type"], "uint8");
  EXPECT_GT(info["max"].get<double>(), info["min"].get<double>());
  r = run({"info", vol});
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("24 x 24 x 24"), std::string::npos);

  const std::string a = dir.file("a.exr"), b = dir.file("b.exr");
  r = run({"render", vol, "--renderer", "reference", "--size", "32x24", "--preset", "viridis",
           "--orbit", "20,10", "--step", "1", "--stats", "-o", a});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = nlohmann::json::parse(r.out);
  for (const char* key : {"load_ms", "prepare_ms", "render_ms", "rays", "samples"})
    EXPECT_TRUE(stats.contains(key)) << key;
  EXPECT_GT(stats["samples"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(readImage(a).width, 32);
  r = run({"render", vol, "--renderer", "reference", "--size", "32x24", "--preset", "viridis",
           "--orbit", "20,10", "--step", "1", "--threads", "1", "-o", b});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"compare", a, b, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["max_abs"].get<double>(), 0.0);
  // A different view differs, and --max-abs turns that into an exit status.
  r = run({"render", vol, "--renderer", "reference", "--size", "32x24", "--preset", "viridis",
           "--orbit", "80,10", "--step", "1", "-o", b});
  ASSERT_EQ(r.code, 0);
  r = run({"compare", a, b, "--max-abs", "0.001"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("PSNR"), std::string::npos);
}

TEST(Cli, SessionRoundTripRendersTheIdenticalImage) {
  test::TempDir dir;
  const std::string vol = dir.file("p.nrrd");
  ASSERT_EQ(run({"generate", "sphere", "--size", "20x18x16", "--type", "float32", "-o", vol}).code,
            0);
  const std::string first = dir.file("first.exr"), second = dir.file("second.exr"),
                    sess = dir.file("s.voxplore");
  Result r = run({"render", vol, "--renderer", "reference", "--size", "24x24", "--lighting",
                  "diffuse", "--orbit", "15,35", "--save-session", sess, "-o", first});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"render", "--session", sess, "-o", second});
  ASSERT_EQ(r.code, 0) << r.err;
  const ImageError e = compareImages(readImage(first), readImage(second));
  EXPECT_EQ(e.maxAbs, 0.0);
  // Options given with --session override the session.
  r = run({"render", "--session", sess, "--size", "12x10", "-o", second});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(readImage(second).width, 12);
}

TEST(Cli, AStepFarBelowTheFloorIsRaisedWithANoteAndTheStatsSaySo) {
  // A session may say anything: a step of 1e-300 renders at the floor of model section 8.
  test::TempDir dir;
  const std::string vol = dir.file("ml.nrrd");
  ASSERT_EQ(run({"generate", "marschner-lobb", "--size", "24", "-o", vol}).code, 0);
  const std::string sess = dir.file("tiny.voxplore"), img = dir.file("t.exr");
  Result r = run({"render", vol, "--size", "16x16", "--save-session", sess, "-o", img});
  ASSERT_EQ(r.code, 0) << r.err;
  Session s = loadSession(sess);
  s.frame.sampling.step = 1e-300;
  saveSession(s, sess);
  r = run({"render", "--session", sess, "--stats", "-o", img});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("note: step 1e-300 is finer than this volume allows"), std::string::npos)
      << r.err;
  const auto stats = nlohmann::json::parse(r.out);
  EXPECT_TRUE(stats["step_raised"].get<bool>());
  EXPECT_EQ(stats["step"].get<double>(), 1e-300);
  const double used = stats["step_used"].get<double>();
  EXPECT_GT(used, 1e-4);
  EXPECT_LE(stats["samples"].get<std::uint64_t>(),
            stats["rays"].get<std::uint64_t>() * ((1u << 17) + 1));
  // An ordinary step is taken as given, and said so.
  r = run({"render", vol, "--size", "16x16", "--step", "0.5", "--stats", "-o", img});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("note: step"), std::string::npos) << r.err;
  EXPECT_FALSE(nlohmann::json::parse(r.out)["step_raised"].get<bool>());
  EXPECT_EQ(nlohmann::json::parse(r.out)["step_used"].get<double>(), 0.5);
}

TEST(Cli, AVolumeTheSimdKernelsCannotMarchSaysItRendersWithTheScalarKernel) {
  test::TempDir dir;
  const std::string vol = dir.file("thin.nrrd"), img = dir.file("t.exr");
  ASSERT_EQ(run({"generate", "sphere", "--size", "1x20x20", "-o", vol}).code, 0);
  Result r = run({"render", vol, "--size", "16x16", "--stats", "-o", img});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("note: a volume one voxel wide in x renders with the scalar kernel"),
            std::string::npos)
      << r.err;
  auto stats = nlohmann::json::parse(r.out);
  EXPECT_TRUE(stats["scalar_fallback"].get<bool>());
  EXPECT_EQ(stats["simd"].get<std::string>(), "scalar");
  ASSERT_EQ(run({"generate", "sphere", "--size", "8x20x20", "-o", vol}).code, 0);
  r = run({"render", vol, "--size", "16x16", "--stats", "-o", img});
  ASSERT_EQ(r.code, 0) << r.err;
  stats = nlohmann::json::parse(r.out);
  EXPECT_FALSE(stats["scalar_fallback"].get<bool>());
  EXPECT_EQ(stats["simd"].get<std::string>(), simdTargetName());
  EXPECT_EQ(r.err.find("scalar kernel"), std::string::npos) << r.err;
}

TEST(Cli, ParetoFrontAndDistanceFromIt) {
  std::vector<cli::AccuracyPoint> p = {{"a", "fast", 10, 0.01},
                                       {"a", "slow", 100, 0.001},
                                       {"b", "worse", 20, 0.02},
                                       {"b", "near", 10.4, 0.0104},
                                       {"b", "tie", 10, 0.01}};
  cli::markParetoFront(p);
  EXPECT_TRUE(p[0].pareto);
  EXPECT_TRUE(p[1].pareto);
  EXPECT_FALSE(p[2].pareto);  // slower and worse than "fast"
  EXPECT_FALSE(p[3].pareto);
  EXPECT_TRUE(p[4].pareto);  // an equal point does not dominate
  EXPECT_EQ(cli::distanceFromFront(p[0], p), 0.0);
  EXPECT_NEAR(cli::distanceFromFront(p[2], p), 1.0, 1e-12);  // 2x slower and 2x worse than "fast"
  EXPECT_NEAR(cli::distanceFromFront(p[3], p), 0.04, 1e-9);  // within 5%
}

TEST(Cli, BenchWritesThePapersTablePerInstructionSet) {
  test::TempDir dir;
  const std::string json = dir.file("bench.json");
  const Result r = run({"bench", "--scene", "turbulence-256", "--size", "64", "--views", "1",
                        "--no-leaf-sizes", "--no-accuracy", "--json", json});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("| renderer | ISA | ms | speed-up | BVH's speed-up |"), std::string::npos)
      << r.out;
  const nlohmann::json j = nlohmann::json::parse(test::readBytes(json));
  const nlohmann::json& paper = j.at("scenes").at("turbulence-256").at("paper");
  EXPECT_GT(paper.at("reference_ms").get<double>(), 0.0);
  int isas = 0;
  for (const auto& [isa, row] : paper.items()) {
    if (isa == "reference_ms") continue;
    ++isas;
    const double simd = row.at("simd_ms"), bvh = row.at("bvh_ms");
    EXPECT_GT(simd, 0.0) << isa;
    EXPECT_GT(bvh, 0.0) << isa;
    EXPECT_DOUBLE_EQ(row.at("bvh_speedup").get<double>(), simd / bvh) << isa;
    EXPECT_NE(r.out.find("| SIMD with BVH | " + isa + " |"), std::string::npos) << isa;
  }
  EXPECT_GE(isas, 1) << "every machine this runs on has SSE4 at least";
  // The targets the run can check, each with its verdict from the figures above (a 256³
  // scene: the TF tables' target only; the frame and speed-up targets are the MRI's).
  const nlohmann::json& targets = j.at("scenes").at("turbulence-256").at("targets");
  ASSERT_EQ(targets.size(), 1u) << targets.dump();
  EXPECT_EQ(targets[0].at("target"), "TF tables rebuilt in ≤ 5 ms");
  const double tables = j.at("scenes").at("turbulence-256").at("tf_tables_ms");
  EXPECT_EQ(targets[0].at("status"), tables <= 5.0 ? "met" : "not met");
  EXPECT_NE(r.out.find("| TF tables rebuilt in ≤ 5 ms | "), std::string::npos) << r.out;
}

TEST(Cli, AccuracyReportWritesTableCsvAndPlotWithTheParetoFront) {
  test::TempDir dir;
  const std::string vol = dir.file("ml.nrrd"), sess = dir.file("small.voxplore"),
                    png = dir.file("x.png");
  ASSERT_EQ(run({"generate", "marschner-lobb", "--size", "20", "-o", vol}).code, 0);
  ASSERT_EQ(run({"render", vol, "--size", "32x32", "--preset", "viridis", "--save-session", sess,
                 "-o", png})
                .code,
            0);
  const std::string out = dir.file("report");
  Result r = run({"bench", "--accuracy", "--session", sess, "--out", out, "--threads", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  // Every family, each with its error columns and front mark.
  for (const char* family :
       {"| step |", "| pre-integration |", "| early termination |", "| delta_p |",
        "| differential |", "| preset | default |", "| progressive | pass 1/8 |",
        "| progressive | refined x4 |", "| reference lattice | step 0.03125 |",
        "The default preset:",
        "The reference renderer itself at step 1/16 against the converged reference: RMSE"})
    EXPECT_NE(r.out.find(family), std::string::npos) << family;
  EXPECT_EQ(test::readBytes(out + "/accuracy.md"), r.out);
  const std::string csv = test::readBytes(out + "/accuracy.csv");
  EXPECT_EQ(csv.rfind("scene,family,setting,ms,rmse,psnr,max_abs,pareto,distance_from_front\n", 0),
            0u);
  std::size_t rows = 0, onFront = 0, references = 0;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_EQ(line.rfind("small,", 0), 0u) << line;
    std::vector<std::string> cells;
    std::istringstream cs(line);
    for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
    ASSERT_EQ(cells.size(), 9u) << line;
    if (cells[1] == "reference") {
      // The reference's self-check: step 1/16 against 1/32, off the front and the plot.
      ++references;
      EXPECT_EQ(cells[2], "step 1/16");
      EXPECT_GT(std::stod(cells[4]), 0.0);
      EXPECT_EQ(cells[7], "0");
      continue;
    }
    EXPECT_GE(std::stod(cells[4]), 0.0);  // RMSE
    EXPECT_LE(std::stod(cells[6]), 1.0);  // max abs
    if (cells[1] == "reference lattice") {
      // The fast renderer on the reference's own lattice and options: its precision floor.
      EXPECT_EQ(cells[2], "step 0.03125");
      EXPECT_LE(std::stod(cells[6]), 1.0 / 255.0) << line;
    }
    if (cells[7] == "1") {
      ++onFront;
      EXPECT_EQ(std::stod(cells[8]), 0.0) << "a front point has no distance from the front";
    }
  }
  // 10 steps, 5 terminations, 5 delta_p, 4 differential, the reference's lattice, 4 presets,
  // 8 passes
  EXPECT_EQ(rows, 38u);
  // The default preset samples the reference's lattice: within 1/255 of it.
  EXPECT_NE(r.out.find("/255 (target 1/255: met)"), std::string::npos) << r.out;
  EXPECT_EQ(references, 1u);  // and the reference's self-check
  EXPECT_GE(onFront, 1u);
  const Image plot = readImage(out + "/small.png");
  EXPECT_EQ(plot.width, 1400);
  EXPECT_EQ(plot.height, 900);
  // Bad combinations are one sentence.
  r = run({"bench", "--session", sess});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--session needs --accuracy"), std::string::npos);
  r = run({"bench", "--accuracy", "--session", sess, "--reference-step", "0.1"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--reference-step = 0.1, must be above 0 and at most 1/32"),
            std::string::npos)
      << r.err;
  r = run({"bench", "--scene", "mri", "--leaf-sizes", "8,0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--leaf-sizes entries must be whole numbers from 1 to 64"),
            std::string::npos)
      << r.err;
}

// The study's segment-start quadrature is the reference renderer's own (so the study measures
// the model's discretisation), and respecting cell faces lowers the lit error at equal step.
TEST(Quadrature, SegmentStartIsTheReferenceRendererAndFacesLowerTheLitError) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {24, 24, 24}, VoxelType::UInt8, 0);
  FrameParams f;
  f.width = f.height = 40;
  f.tf = preset("ct-bone", v.minValue(), v.maxValue());
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  f.sampling.earlyTermination = 0;
  f.sampling.step = 0.25;
  const Image reference = renderReference(v, f);
  const Image start = cli::renderQuadrature(v, f, 0.25, cli::Quadrature::SegmentStart);
  EXPECT_LE(compareImages(start, reference).maxAbs, 1e-6);

  const Image fine = cli::renderQuadrature(v, f, 1.0 / 64, cli::Quadrature::Midpoint);
  const double plain = compareImages(start, fine).rmse;
  const double split =
      compareImages(cli::renderQuadrature(v, f, 0.25, cli::Quadrature::FaceSplit), fine).rmse;
  EXPECT_GT(plain, 0.0);
  EXPECT_LT(split, 0.7 * plain) << "segment start " << plain << ", split at faces " << split;
}

TEST(Cli, QuadratureStudyTablesEveryQuadratureAtEveryStep) {
  test::TempDir dir;
  const std::string vol = dir.file("ml.nrrd"), sess = dir.file("q.voxplore"),
                    png = dir.file("x.png");
  ASSERT_EQ(run({"generate", "marschner-lobb", "--size", "16", "-o", vol}).code, 0);
  ASSERT_EQ(run({"render", vol, "--size", "24x24", "--preset", "ct-bone", "--save-session", sess,
                 "-o", png})
                .code,
            0);
  Result r = run({"bench", "--quadrature", "--session", sess, "--reference-step", "0.03125"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (cli::Quadrature q : cli::allQuadratures())
    for (const char* step : {" | 0.5 |", " | 0.25 |", " | 0.125 |"})
      EXPECT_NE(r.out.find(std::string("| ") + cli::quadratureName(q) + step), std::string::npos)
          << cli::quadratureName(q) << step;
  r = run({"bench", "--quadrature", "--accuracy", "--session", sess});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("separate reports"), std::string::npos);
}

TEST(Cli, ErrorsAreOneSentenceAndNonZero) {
  test::TempDir dir;
  const std::string vol = dir.file("v.nrrd");
  ASSERT_EQ(run({"generate", "shells", "--size", "8", "-o", vol}).code, 0);
  const std::vector<std::vector<std::string>> bad = {
      {"frobnicate"},
      {"info"},
      {"info", dir.file("nope.nrrd")},
      {"render", vol},
      {"render", vol, "-o", dir.file("x.bmp")},
      {"render", vol, "--size", "0x5", "-o", dir.file("x.png")},
      {"render", vol, "--size", "abc", "-o", dir.file("x.png")},
      {"render", vol, "--step", "-1", "-o", dir.file("x.png")},
      {"render", vol, "--step", "nan", "-o", dir.file("x.png")},
      {"render", vol, "--orbit", "1", "-o", dir.file("x.png")},
      {"render", vol, "--lighting", "toon", "-o", dir.file("x.png")},
      {"render", vol, "--renderer", "gpu", "-o", dir.file("x.png")},
      {"render", vol, "--preset", "nope", "-o", dir.file("x.png")},
      {"render", vol, "--threads", "-2", "-o", dir.file("x.png")},
      {"render", vol, "--bogus", "-o", dir.file("x.png")},
      {"render", "--session", dir.file("none.voxplore"), "-o", dir.file("x.png")},
      {"render", vol, "--raw", "2x2:uint8", "-o", dir.file("x.png")},
      {"generate", "blob", "--size", "8", "-o", vol},
      {"generate", "sphere", "--size", "0", "-o", vol},
      {"generate", "sphere", "--size", "8", "--type", "int64", "-o", vol},
      {"compare", vol},
      {"compare", dir.file("a.png"), dir.file("b.png")},
      {"info", vol, "--memory-budget", "100"},
      {"info", vol, "--memory-budget", "lots"},
      {"info", vol, "--memory-budget", "1e70M"},  // found by fuzz_cli: overflowed the conversion
  };
  for (const auto& args : bad) {
    const Result r = run(args);
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_NE(r.code, 0) << joined;
    ASSERT_NE(r.err.rfind("voxplore: "), std::string::npos) << joined << " -> " << r.err;
    const std::string last = r.err.substr(r.err.rfind("voxplore: "));
    EXPECT_EQ(std::count(last.begin(), last.end(), '\n'), 1) << joined << " -> " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << joined << " -> " << r.err;
  }
}

TEST(Cli, RenderingToAFullDiskFailsWithOneSentenceAndKeepsTheEarlierImage) {
  test::TempDir dir;
  const std::string out = dir.file("out.png");
  for (bool earlier : {false, true}) {
    SCOPED_TRACE(earlier ? "over an earlier file" : "no earlier file");
    if (earlier) test::writeBytes(out, std::string(10000, 'e'));
    Result r;
    {
      test::FileSizeLimit full(4096);  // the 256 x 256 PNG takes more
      r = run({"render", kBuiltinSamplePath, "--size", "256x256", "-o", out});
    }
    EXPECT_NE(r.code, 0);
    EXPECT_EQ(r.err, std::string("voxplore: out.png: cannot write (File too large); ") +
                         (earlier ? "the earlier file is unchanged" : "the file was not created") +
                         "\n");
    EXPECT_EQ((r.out + r.err).find("wrote"), std::string::npos) << r.out << r.err;
    if (earlier)
      EXPECT_TRUE(test::readBytes(out) == std::string(10000, 'e')) << "the earlier file changed";
    else
      EXPECT_FALSE(std::filesystem::exists(out));
    EXPECT_EQ(test::folderEntries(dir.path()).size(), earlier ? 1u : 0u);
  }
}

TEST(Cli, HelpIsPrintedForEveryCommand) {
  for (const char* cmd : {"info", "render", "compare", "generate"}) {
    const Result r = run({cmd, "--help"});
    EXPECT_EQ(r.code, 0);
    EXPECT_NE(r.out.find("Usage: voxplore"), std::string::npos) << cmd;
  }
  EXPECT_NE(run({"--help"}).out.find("Commands:"), std::string::npos);
  EXPECT_NE(run({"--version"}).out.find("voxplore "), std::string::npos);
}

TEST(Cli, ThreadsBoundsEveryParallelStageOfTheCommand) {
  using tbb::global_control;
  const std::size_t before = global_control::active_value(global_control::max_allowed_parallelism);
  {
    const cli::Args args({"--threads", "1"}, "render", {"--threads"}, {});
    const auto limit = cli::threadLimit(args);
    ASSERT_NE(limit, nullptr);
    EXPECT_EQ(global_control::active_value(global_control::max_allowed_parallelism), 1u);
  }
  EXPECT_EQ(global_control::active_value(global_control::max_allowed_parallelism), before);
  for (const std::vector<std::string>& argv :
       {std::vector<std::string>{}, std::vector<std::string>{"--threads", "0"}}) {
    const cli::Args args(argv, "render", {"--threads"}, {});
    EXPECT_EQ(cli::threadLimit(args), nullptr);
  }
}

}  // namespace
}  // namespace voxplore
