// The `voxplore` subcommands in-process: generate -> info -> render -> compare, session round
// trips, and one clear sentence for every bad input.
#include "cli.h"

#include <gtest/gtest.h>

#include <filesystem>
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
#include "render/fast_renderer.h"
#include "render/reference_renderer.h"
#include "session/session.h"
#include "test_util.h"
#include "turntable.h"

namespace voxplore {
namespace {

using test::Result;
using test::run;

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
  // What it will take: the voxels (mapped: not Voxplore's memory), the BVH and the tables.
  EXPECT_TRUE(info["mapped"].get<bool>());
  const std::uint64_t renderer = rendererBytesFor({24, 24, 24});
  EXPECT_EQ(info["bvh_bytes"].get<std::uint64_t>() + info["tables_bytes"].get<std::uint64_t>(),
            renderer);
  EXPECT_EQ(info["allocated_bytes"].get<std::uint64_t>(), renderer);
  EXPECT_EQ(info["memory_budget_bytes"].get<std::uint64_t>(), memoryBudget());
  r = run({"info", vol});
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("24 x 24 x 24"), std::string::npos);
  EXPECT_NE(r.out.find("13.5 KiB of voxels mapped from the file + "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" tables (" + formatBytes(double(renderer)) + " of the "), std::string::npos)
      << r.out;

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

TEST(Cli, AMetaImageRendersAsItsNrrdAndOpensFromASession) {
  test::TempDir dir;
  const std::string nrrd = dir.file("ml.nrrd");
  Result r = run({"generate", "marschner-lobb", "--size", "20", "-o", nrrd});
  ASSERT_EQ(r.code, 0) << r.err;
  const Volume v = loadVolume(nrrd);
  // The same voxels as ITK writes them: a .mhd header and its .raw data in another folder.
  std::filesystem::create_directories(dir.path() / "data");
  test::writeBytes(dir.file("data/ml.raw"),
                   std::string(reinterpret_cast<const char*>(v.data()), v.bytes()));
  std::ostringstream header;
  header.precision(17);
  header << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
         << "CompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n"
         << "Offset = " << v.origin().x << " " << v.origin().y << " " << v.origin().z << "\n"
         << "ElementSpacing = " << v.spacing().x << " " << v.spacing().y << " " << v.spacing().z
         << "\nDimSize = 20 20 20\nElementType = MET_UCHAR\nElementDataFile = data/ml.raw\n";
  const std::string mhd = dir.file("ml.mhd");
  test::writeBytes(mhd, header.str());
  r = run({"info", mhd});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* part : {"ml.mhd (MetaImage)", "20 x 20 x 20", "data      data/ml.raw"})
    EXPECT_NE(r.out.find(part), std::string::npos) << r.out << " lacks " << part;
  r = run({"info", mhd, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto info = nlohmann::json::parse(r.out);
  EXPECT_EQ(info["format"], "MetaImage");
  EXPECT_EQ(info["data_files"], "data/ml.raw");
  EXPECT_EQ(info["compressed"], false);
  const std::string a = dir.file("a.png"), b = dir.file("b.png"), c = dir.file("c.png");
  const std::string session = dir.file("s.voxplore");
  r = run({"render", nrrd, "--size", "32x24", "--preset", "viridis", "-o", a});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"render", mhd, "--size", "32x24", "--preset", "viridis", "--save-session", session, "-o",
           b});
  ASSERT_EQ(r.code, 0) << r.err;
  // The images' metadata name their volumes: the pixels are compared.
  r = run({"compare", a, b, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["max_abs"].get<double>(), 0.0);
  r = run({"render", "--session", session, "-o", c});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"compare", b, c, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["max_abs"].get<double>(), 0.0);
  EXPECT_NE(test::readBytes(session).find("ml.mhd"), std::string::npos);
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

TEST(Cli, ASessionsRulersDoNotChangeItsImage) {
  test::TempDir dir;
  const std::string vol = dir.file("p.nrrd");
  ASSERT_EQ(run({"generate", "sphere", "--size", "20", "-o", vol}).code, 0);
  const std::string plain = dir.file("plain.exr"), measured = dir.file("measured.exr"),
                    sess = dir.file("s.voxplore"), withRulers = dir.file("r.voxplore");
  Result r = run(
      {"render", vol, "--size", "24x20", "--orbit", "25,15", "--save-session", sess, "-o", plain});
  ASSERT_EQ(r.code, 0) << r.err;
  Session s = loadSession(sess);
  s.rulers = {{{0, 0, 0}, {10, 10, 10}}, {{2, 3, 4}, {2, 3, 19}}};
  saveSession(s, withRulers);
  r = run({"render", "--session", withRulers, "-o", measured});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("unknown key"), std::string::npos) << r.err;  // a known key: no note
  EXPECT_EQ(compareImages(readImage(plain), readImage(measured)).maxAbs, 0.0);
}

TEST(Cli, CropAndRepeatedClipPlanesRenderAsTheSessionsClipDoes) {
  test::TempDir dir;
  const std::string vol = dir.file("ml.nrrd");
  ASSERT_EQ(run({"generate", "marschner-lobb", "--size", "24", "-o", vol}).code, 0);
  const std::string whole = dir.file("whole.exr"), cut = dir.file("cut.exr"),
                    again = dir.file("again.exr"), sess = dir.file("cut.voxplore");
  const std::vector<std::string> common = {"--size", "32x32", "--orbit", "30,20", "--step", "1"};
  auto render = [&](std::vector<std::string> args) {
    args.insert(args.end(), common.begin(), common.end());
    return run(args);
  };
  ASSERT_EQ(render({"render", vol, "-o", whole}).code, 0);
  Result r = render({"render", vol, "--crop", "2,0,0,20,23,23", "--clip-plane", "0,0,1,15",
                     "--clip-plane=1,1,0,30", "--save-session", sess, "-o", cut});
  ASSERT_EQ(r.code, 0) << r.err;
  const Session s = loadSession(sess);
  ASSERT_TRUE(s.frame.clip.box.has_value());
  EXPECT_EQ(s.frame.clip.box->lo, glm::dvec3(2, 0, 0));
  ASSERT_EQ(s.frame.clip.planes.size(), 2u);  // both planes, in order
  EXPECT_EQ(s.frame.clip.planes[1], glm::dvec4(1, 1, 0, 30));
  EXPECT_GT(compareImages(readImage(whole), readImage(cut)).maxAbs, 0.05);
  r = render({"render", vol, "--mode", "mip", "--clip-plane", "0,0,1,15", "--stats", "-o", again});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = nlohmann::json::parse(r.out);
  EXPECT_EQ(stats["mode"], "mip");
  EXPECT_TRUE(stats["clipped"].get<bool>());
  ASSERT_EQ(run({"render", "--session", sess, "-o", again}).code, 0);
  EXPECT_EQ(compareImages(readImage(cut), readImage(again)).maxAbs, 0.0);
  // Given with --session, planes replace the session's; the reference renderer agrees.
  r = run({"render", "--session", sess, "--clip-plane", "-1,0,0,-4", "--renderer", "reference",
           "-o", again});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(compareImages(readImage(cut), readImage(again)).maxAbs, 0.01);
}

TEST(Cli, ATurntableWritesItsFramesTurningAboutTheUpAxis) {
  test::TempDir dir;
  const std::string vol = dir.file("t.nrrd");  // (no symmetry under a quarter turn)
  ASSERT_EQ(run({"generate", "turbulence", "--size", "20", "-o", vol}).code, 0);
  const std::string pattern = dir.file("frame_%03d.png");
  const std::vector<std::string> view = {"--size", "24x24", "--orbit", "10,20", "--step", "1"};
  std::vector<std::string> args = {"render", vol, "--turntable", "4", "-o", pattern};
  args.insert(args.end(), view.begin(), view.end());
  Result r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::filesystem::exists(frameFileName(pattern, i))) << i;
  EXPECT_FALSE(std::filesystem::exists(frameFileName(pattern, 4)));
  // Frame 0 is the view itself; frame 1 the view turned a quarter about the up axis (+z):
  // the orbit's azimuth 100.
  const std::string still = dir.file("still.png"), turned = dir.file("turned.png");
  args = {"render", vol, "-o", still};
  args.insert(args.end(), view.begin(), view.end());
  ASSERT_EQ(run(args).code, 0);
  EXPECT_EQ(compareImages(readImage(still), readImage(frameFileName(pattern, 0))).maxAbs, 0.0);
  ASSERT_EQ(
      run({"render", vol, "--size", "24x24", "--orbit", "100,20", "--step", "1", "-o", turned})
          .code,
      0);
  EXPECT_LT(compareImages(readImage(turned), readImage(frameFileName(pattern, 1))).maxAbs,
            2.0 / 255);
  EXPECT_GT(compareImages(readImage(still), readImage(frameFileName(pattern, 1))).maxAbs, 0.02);
  if (findOnPath("ffmpeg").empty())
    EXPECT_NE(r.err.find("ffmpeg is not on the PATH"), std::string::npos) << r.err;
  else
    EXPECT_TRUE(std::filesystem::exists(dir.file("frame.mp4"))) << r.err;
  // A name without a frame number, or with two, is refused before anything is loaded.
  r = run({"render", vol, "--turntable", "4", "-o", dir.file("still.png")});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("needs a frame number"), std::string::npos) << r.err;
  r = run({"render", vol, "--turntable", "4", "-o", dir.file("a%d_%d.png")});
  EXPECT_NE(r.err.find("more than one frame number"), std::string::npos) << r.err;
}

TEST(Cli, TurntableNamesAndVideoNames) {
  EXPECT_EQ(frameFileName("out/frame_%04d.png", 7), "out/frame_0007.png");
  EXPECT_EQ(frameFileName("f%d-100%%.png", 12), "f12-100%.png");
  EXPECT_EQ(turntableVideoName("out/frame_%04d.png"), "out/frame.mp4");
  EXPECT_EQ(turntableVideoName("%04d.png"), "turntable.mp4");
  EXPECT_THROW(checkFramePattern("frame_%s.png"), Error);
  EXPECT_THROW(checkFramePattern("frame_%12345d.png"), Error);
}

TEST(Cli, AStepFarBelowTheFloorIsRaisedWithANoteAndTheStatsSaySo) {
  // A session may say anything: a step of 1e-300 renders at the floor of docs/rendering-model.md,
  // section 8.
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
      {"render", vol, "--crop", "0,0,0,1,1", "-o", dir.file("x.png")},
      {"render", vol, "--crop", "0,5,0,1,1,1", "-o", dir.file("x.png")},
      {"render", vol, "--clip-plane", "0,0,0,1", "-o", dir.file("x.png")},
      {"render", vol, "--clip-plane", "1,0,0,x", "-o", dir.file("x.png")},
      {"render", vol, "--mode", "xray", "-o", dir.file("x.png")},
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
