// VTK files through the command line: info names the encoding and the arrays, --dataset picks
// an array, and a .vtk, a .vti and the NRRD of the same values render the same image, also from
// a session naming the .vti.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/run_cli.h"
#include "io/vtk_writer.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::run;

TEST(CliVtk, InfoListsTheEncodingAndArraysAndDatasetPicksOne) {
  test::TempDir dir;
  test::VtkGrid g;
  const auto density = test::vtkRamp("density", test::vtkTypes()[9], 60);
  const auto label = test::vtkRamp("label", test::vtkTypes()[0], 60, 3);
  test::VtiOptions o;
  o.zlib = true;
  o.uint64Header = true;
  const std::string vti = dir.file("two.vti");
  test::writeBytes(vti, test::vtiFile(g, {density, label}, o));
  auto r = run({"info", vti});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("two.vti (VTK ImageData)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  encoding  appended raw, zlib, UInt64 header, little-endian\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  arrays    density (Float64, read), label (UInt8)\n"), std::string::npos)
      << r.out;
  r = run({"info", vti, "--dataset", "label", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "VTK ImageData");
  EXPECT_EQ(j["type"], "uint8");
  EXPECT_EQ(j["array"], "label");
  EXPECT_EQ(j["arrays"].size(), 2u);
  EXPECT_EQ(j["dims"], nlohmann::json({5, 4, 3}));

  const std::string vtk = dir.file("two.vtk");
  test::writeBytes(vtk, test::vtkLegacyFile(g, {density, label}, true));
  r = run({"info", vtk});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("  encoding  binary, big-endian\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  arrays    density (double, read), label (unsigned_char)\n"),
            std::string::npos)
      << r.out;
  r = run({"info", vtk, "--dataset", "nothing"});
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.err,
            "voxplore: two.vtk: no point array is named 'nothing' (the file has density, "
            "label)\n");
}

TEST(CliVtk, AVtkAVtiAndTheirNrrdRenderTheSameImageAlsoFromASession) {
  test::TempDir dir;
  test::VtkGrid g;
  g.dims = {12, 10, 8};
  const auto a = test::vtkRamp("v", test::vtkTypes()[3], 12 * 10 * 8);
  test::VtiOptions o;
  o.base64 = true;
  o.zlib = true;
  o.blockSize = 100;
  test::writeBytes(dir.file("v.vti"), test::vtiFile(g, {a}, o));
  test::writeBytes(dir.file("v.vtk"), test::vtkLegacyFile(g, {a}, true));
  test::writeBytes(dir.file("v.nrrd"), test::nrrdOf(g, a));
  const std::vector<std::string> view = {"--size", "40x30",    "--orbit",
                                         "30,20",  "--preset", "viridis"};
  for (const char* name : {"v.nrrd", "v.vtk", "v.vti"}) {
    std::vector<std::string> args = {"render", dir.file(name), "-o",
                                     dir.file(std::string(name) + ".exr")};
    args.insert(args.end(), view.begin(), view.end());
    if (std::string(name) == "v.vti")
      args.insert(args.end(), {"--save-session", dir.file("s.voxplore")});
    const auto r = run(args);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  auto r = run({"render", "--session", dir.file("s.voxplore"), "-o", dir.file("s.exr")});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* image : {"v.vtk.exr", "v.vti.exr", "s.exr"}) {
    r = run({"compare", dir.file("v.nrrd.exr"), dir.file(image), "--json"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["max_abs"].get<double>(), 0.0) << image;
  }
}

}  // namespace
}  // namespace voxplore
