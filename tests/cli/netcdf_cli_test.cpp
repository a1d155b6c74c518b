// NetCDF files through the command line: info lists the volume variables with their time steps,
// --dataset picks one (kept by the session), and a NetCDF variable renders the image of the
// NRRD holding the same voxels.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/run_cli.h"
#include "io/netcdf_writer.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::run;

/// A file with a 3D packed variable `density` and a 4D series `temp` of 3 steps.
test::NcSpec twoVariables() {
  test::NcSpec s;
  s.dims = {{"time", 0}, {"z", 8}, {"y", 10}, {"x", 12}};
  s.records = 3;
  test::NcVarSpec density;
  density.name = "density";
  density.type = NC_SHORT;
  density.dims = {"z", "y", "x"};
  for (int i = 0; i < 8 * 10 * 12; ++i) density.values.push_back((i * 37) % 1000);
  density.attrs = {{"scale_factor", NC_FLOAT, {0.25}}};
  test::NcVarSpec temp;
  temp.name = "temp";
  temp.type = NC_FLOAT;
  temp.dims = {"time", "z", "y", "x"};
  temp.values = test::ncRamp(8, 10, 12, 3);
  s.vars = {density, temp};
  return s;
}

TEST(CliNetcdf, InfoListsTheVariablesWithTheirTimeStepsAndDatasetPicksOne) {
  test::TempDir dir;
  const std::string nc = dir.file("ocean.nc");
  test::writeNetcdf(nc, twoVariables(), NC_NETCDF4);
  auto r = run({"info", nc});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "ocean.nc: NetCDF file with 2 volume variables (choose one with --dataset)\n"
            "  density  12 x 10 x 8  int16  (z, y, x)  packed\n"
            "  temp  12 x 10 x 8  float32  (time, z, y, x)  3 time steps\n");
  r = run({"info", nc, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "NetCDF");
  ASSERT_EQ(j["variables"].size(), 2u);
  EXPECT_EQ(j["variables"][1]["time_steps"], 3);
  EXPECT_EQ(j["variables"][0]["packed"], true);

  r = run({"info", nc, "--dataset", "temp"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ocean.nc (NetCDF)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  time      step 0 of 3 (0 to 2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  note      time step 0 of 3 read\n"), std::string::npos) << r.out;
  r = run({"info", nc, "--dataset", "density", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["type"], "float32");
  EXPECT_EQ(j["time_steps"], 1);
  EXPECT_EQ(j["max"], 999 * 0.25);
  r = run({"info", nc, "--dataset", "salt"});
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.err,
            "voxplore: ocean.nc: has no variable salt (its volume variables: density, "
            "temp)\n");

  // A file of lines and points only (as coastline databases are): info says there is no volume.
  test::NcSpec lines;
  lines.dims = {{"n", 6}};
  test::NcVarSpec lon;
  lon.name = "lon";
  lon.dims = {"n"};
  lon.values = {1, 2, 3, 4, 5, 6};
  lines.vars = {lon};
  test::writeNetcdf(dir.file("coast.nc"), lines, NC_CLOBBER);
  r = run({"info", dir.file("coast.nc")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "coast.nc: NetCDF file with no volume variable (a volume is a numeric variable of 3 "
            "dimensions, z, y and x, or 4 with time first)\n");
}

TEST(CliNetcdf, ANetcdfVariableRendersAsItsNrrdAlsoFromASession) {
  test::TempDir dir;
  const std::string nc = dir.file("ocean.nc");
  test::writeNetcdf(nc, twoVariables(), 0);
  LoadOptions o;
  o.dataset = "density";
  const Volume v = loadVolume(nc, o);
  writeNrrd(v, dir.file("density.nrrd"));
  auto r = run({"render", dir.file("density.nrrd"), "-o", dir.file("nrrd.exr"), "--size", "40x30",
                "--orbit", "30,20", "--preset", "viridis"});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"render", nc, "--dataset", "density", "-o", dir.file("nc.exr"), "--size", "40x30",
           "--orbit", "30,20", "--preset", "viridis", "--save-session", dir.file("s.voxplore")});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"render", "--session", dir.file("s.voxplore"), "-o", dir.file("s.exr")});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto session = nlohmann::json::parse(test::readBytes(dir.file("s.voxplore")));
  EXPECT_EQ(session["volume"]["dataset"], "density");
  for (const char* image : {"nc.exr", "s.exr"}) {
    r = run({"compare", dir.file("nrrd.exr"), dir.file(image), "--json"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["max_abs"].get<double>(), 0.0) << image;
  }
  // Without --dataset the choice is asked for in one sentence.
  r = run({"render", nc, "-o", dir.file("x.png")});
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(r.err,
            "voxplore: ocean.nc: holds 2 volume variables (density, temp); choose one with "
            "--dataset\n");
}

}  // namespace
}  // namespace voxplore
