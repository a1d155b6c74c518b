// The research tools in-process: `voxplore bench` (the paper's table, the accuracy report and
// its Pareto front, the quadrature study).
#include "bench/bench.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/accuracy.h"
#include "bench/quadrature.h"
#include "cli/run_cli.h"
#include "cli_args.h"
#include "core/image.h"
#include "io/image_io.h"
#include "io/volume_io.h"
#include "kernels/dispatch.h"
#include "procedural/procedural.h"
#include "render/reference_renderer.h"
#include "session/session.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::Result;
using test::run;

TEST(Bench, ParetoFrontAndDistanceFromIt) {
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

TEST(Bench, WritesThePapersTablePerInstructionSet) {
  test::TempDir dir;
  const std::string json = dir.file("bench.json");
  const Result r = run({"bench", "--scene", "turbulence-256", "--size", "64", "--views", "1",
                        "--no-leaf-sizes", "--no-accuracy", "--json", json, "--crop",
                        "0,0,0,100,100,255", "--clip-plane", "0,1,0,128"});
  ASSERT_EQ(r.code, 0) << r.err;
  // The cutting table: the whole frame, the octant, the plane and the cut given.
  EXPECT_NE(r.out.find("| crop box: one octant | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| --crop / --clip-plane | "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| renderer | ISA | ms | speed-up | BVH's speed-up |"), std::string::npos)
      << r.out;
  const nlohmann::json j = nlohmann::json::parse(test::readBytes(json));
  const nlohmann::json& cuts = j.at("scenes").at("turbulence-256").at("cuts");
  ASSERT_EQ(cuts.size(), 4u) << cuts.dump();
  EXPECT_EQ(cuts[0].at("of_whole").get<double>(), 1.0);
  // An octant's frame marches fewer samples than the whole one (its time is the benchmark's).
  EXPECT_LT(cuts[1].at("samples").get<double>(), cuts[0].at("samples").get<double>());
  const nlohmann::json& modes = j.at("scenes").at("turbulence-256").at("modes");
  ASSERT_EQ(modes.size(), 5u) << modes.dump();
  EXPECT_EQ(modes[4].at("mode"), "iso");
  EXPECT_EQ(modes[1].at("mode"), "mip");
  EXPECT_GT(modes[1].at("median_ms").get<double>(), 0.0);
  EXPECT_NE(r.out.find("| minip | "), std::string::npos) << r.out;
  const nlohmann::json& slices = j.at("scenes").at("turbulence-256").at("slices");
  ASSERT_EQ(slices.size(), 3u) << slices.dump();
  EXPECT_EQ(slices[2].at("width").get<int>(), 256);
  EXPECT_NE(r.out.find("| z | 256 x 256 | "), std::string::npos) << r.out;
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

TEST(Bench, AccuracyReportWritesTableCsvAndPlotWithTheParetoFront) {
  test::TempDir dir;
  const std::string vol = dir.file("ml.nrrd"), sess = dir.file("small.voxplore"),
                    png = dir.file("x.png");
  ASSERT_EQ(run({"generate", "marschner-lobb", "--size", "20", "-o", vol}).code, 0);
  ASSERT_EQ(run({"render", vol, "--size", "32x32", "--preset", "viridis", "--save-session", sess,
                 "-o", png})
                .code,
            0);
  const std::string out = dir.file("report");
  Result r = run({"bench", "--accuracy", "--session", sess, "--out", out, "--threads", "2",
                  "--reference-step", "0.03125"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("The converged reference: the reference renderer at step 0.03125, as "
                       "--reference-step gives it (not checked)."),
            std::string::npos)
      << r.out;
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

// `bench --clean` deletes the scenes the bench generated into its cache folder (and only
// those), and says so; with nothing there it says that.
// The converged reference's step is shown converged: the reference renderer at it and at its
// half agree within the tolerance, and at twice it they did not (or it is where the search
// began).
TEST(Bench, TheConvergedReferencesStepAgreesWithItsHalfAndTwiceItDidNot) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {20, 20, 20}, VoxelType::UInt8);
  FrameParams f;
  f.width = f.height = 24;
  f.tf = preset("viridis", v.minValue(), v.maxValue());
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  f.lighting.mode = LightingMode::Phong;
  auto at = [&](double step) { return renderReference(v, cli::referenceFrame(f, step)); };
  std::ostringstream err;
  for (double tolerance : {0.25 / 255, 0.02 / 255}) {
    const cli::ConvergedStep c = cli::findConvergedStep(v, f, 0.25, err, tolerance, 1.0 / 64);
    SCOPED_TRACE(cli::describeConvergedStep(c));
    const double half = compareImages(at(c.step), at(c.step / 2)).maxAbs;
    EXPECT_EQ(c.maxAbs, half);
    EXPECT_EQ(c.converged, half <= tolerance);
    if (c.step < 0.25) {
      EXPECT_GT(compareImages(at(2 * c.step), at(c.step)).maxAbs, tolerance);
    }
    if (!c.converged) {
      EXPECT_LT(c.step / 4, 1.0 / 64) << "stopped at the finest step only";
    }
  }
  // A coarse start on a lit scene is not converged at once: the search halves.
  EXPECT_LT(cli::findConvergedStep(v, f, 0.25, err, 0.25 / 255, 1.0 / 64).step, 0.25);
}

TEST(Bench, CleanDeletesTheGeneratedScenesOfTheCacheFolder) {
  test::TempDir dir;
  const std::string cache = dir.file("cache");
  std::filesystem::create_directories(cache);
  const std::string scene = cache + "/turbulence-1024-u16.nrrd";
  const std::string other = cache + "/mine.txt";
  std::ofstream(scene) << "stand-in";
  std::ofstream(other) << "not the bench's";
  Result r = run({"bench", "--clean", "--cache", cache});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("removed " + scene), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(scene));
  EXPECT_TRUE(std::filesystem::exists(other));
  r = run({"bench", "--clean", "--cache", cache});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("nothing to remove in " + cache), std::string::npos) << r.out;
  r = run({"bench", "--clean", "--scene", "turbulence-256"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--clean deletes the cached scenes only; drop --scene"), std::string::npos)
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

TEST(Quadrature, AStepBelowTheVolumesFloorIsRefusedInOneSentenceNotLoopedOn) {
  const Volume v = generateVolume(ProceduralKind::Sphere, {16, 16, 16}, VoxelType::UInt8, 0);
  FrameParams f;
  f.width = f.height = 4;
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
  for (double step : {1e-300, 1e-9}) {
    try {
      cli::renderQuadrature(v, f, step, cli::Quadrature::Midpoint);
      ADD_FAILURE() << "step " << step << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("the quadrature study takes steps of at least"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(Bench, QuadratureStudyTablesEveryQuadratureAtEveryStep) {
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

}  // namespace
}  // namespace voxplore
