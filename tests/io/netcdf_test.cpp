// NetCDF reader tests: every file is written here with libnetcdf in a temporary folder, in the
// classic, 64-bit offset, 64-bit data and NetCDF-4 formats.
#include "io/netcdf.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "io/netcdf_writer.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::NcAttr;
using test::NcSpec;
using test::NcVarSpec;

constexpr int kClassic = 0;  // the classic format: no flag
constexpr int kFormats[] = {kClassic, NC_64BIT_OFFSET, NC_64BIT_DATA, NC_NETCDF4,
                            NC_NETCDF4 | NC_CLASSIC_MODEL};

/// Voxel (i, j, k) of the ramp: i + 10 j + 100 k.
void expectRamp(const Volume& v, double add = 0.0) {
  for (std::int64_t k = 0; k < v.dims()[2]; ++k)
    for (std::int64_t j = 0; j < v.dims()[1]; ++j)
      for (std::int64_t i = 0; i < v.dims()[0]; ++i)
        ASSERT_EQ(v.at(i, j, k), double(i + 10 * j + 100 * k) + add) << i << " " << j << " " << k;
}

TEST(NetCdf, AnAsymmetricZyxVariableIsTheXFastestVolumeInEveryFormat) {
  test::TempDir dir;
  for (int cmode : kFormats) {
    const std::string path = dir.file("ramp.nc");
    NcSpec s = test::ncSmall(NC_SHORT);
    s.vars[0].deflate = (cmode & NC_NETCDF4) != 0;
    if (cmode & NC_NETCDF4) s.vars[0].chunks = {2, 3, 5};
    test::writeNetcdf(path, s, cmode);
    const Volume v = loadVolume(path);
    EXPECT_EQ(v.dims(), (Dims{5, 4, 3})) << cmode;
    EXPECT_EQ(v.type(), VoxelType::Int16);
    expectRamp(v);
    const VolumeHeader h = probeVolume(path);
    test::expectProbeMatches(h, v);
    EXPECT_EQ(h.format, "NetCDF");
    EXPECT_EQ(h.fileType, "int16");
    EXPECT_EQ(h.compressed, (cmode & NC_NETCDF4) != 0);
    EXPECT_EQ(h.timeSteps, 1u);
    EXPECT_TRUE(v.notes().empty()) << v.notes()[0];
    EXPECT_EQ(detectVolumeFormat(path, false), VolumeFormat::Netcdf);
  }
}

TEST(NetCdf, EachTypeIsKeptOrConvertedAsTheOtherReadersDo) {
  test::TempDir dir;
  struct Case {
    nc_type type;
    VoxelType stored;
    const char* fileType;
    double add;  // the ramp is shifted into the type's range
  };
  const Case cases[] = {{NC_BYTE, VoxelType::Int16, "int8", -120},
                        {NC_UBYTE, VoxelType::UInt8, "uint8", 0},
                        {NC_SHORT, VoxelType::Int16, "int16", -300},
                        {NC_USHORT, VoxelType::UInt16, "uint16", 60000},
                        {NC_INT, VoxelType::Float32, "int32", -70000},
                        {NC_UINT, VoxelType::Float32, "uint32", 70000},
                        {NC_INT64, VoxelType::Float32, "int64", 5},
                        {NC_FLOAT, VoxelType::Float32, "float32", 0.5},
                        {NC_DOUBLE, VoxelType::Float32, "float64", -0.25}};
  for (const Case& c : cases) {
    NcSpec s = test::ncSmall(c.type);
    for (double& x : s.vars[0].values) x += c.add;
    const std::string path = dir.file(std::string(c.fileType) + ".nc");
    test::writeNetcdf(path, s, NC_NETCDF4);
    const Volume v = loadVolume(path);
    EXPECT_EQ(v.type(), c.stored) << c.fileType;
    expectRamp(v, c.add);
    EXPECT_EQ(probeVolume(path).fileType, c.fileType);
    const bool kept =
        c.type == NC_UBYTE || c.type == NC_SHORT || c.type == NC_USHORT || c.type == NC_FLOAT;
    EXPECT_EQ(v.notes().empty(), kept) << c.fileType;
  }
}

TEST(NetCdf, PackedValuesUnpackToFloatOrToIntegersWhenTheyStayIntegers) {
  test::TempDir dir;
  NcSpec s = test::ncSmall(NC_SHORT);
  s.vars[0].attrs = {{"scale_factor", NC_FLOAT, {0.5}}, {"add_offset", NC_DOUBLE, {273.15}}};
  test::writeNetcdf(dir.file("packed.nc"), s, kClassic);
  Volume v = loadVolume(dir.file("packed.nc"));
  EXPECT_EQ(v.type(), VoxelType::Float32);
  EXPECT_FLOAT_EQ(float(v.at(4, 3, 2)), float((4 + 30 + 200) * 0.5 + 273.15));
  ASSERT_FALSE(v.notes().empty());
  EXPECT_EQ(v.notes()[0],
            "packed int16 voxels unpacked (scale_factor 0.5, add_offset 273.15) to "
            "float32");

  // A byte shifted by an integer offset stays integer: uint8 values 40000 up fit uint16 only.
  s = test::ncSmall(NC_UBYTE);
  s.vars[0].attrs = {{"add_offset", NC_INT, {40000}}};
  test::writeNetcdf(dir.file("offset.nc"), s, NC_64BIT_DATA);
  v = loadVolume(dir.file("offset.nc"));
  EXPECT_EQ(v.type(), VoxelType::UInt16);
  expectRamp(v, 40000);
  ASSERT_FALSE(v.notes().empty());
  EXPECT_EQ(v.notes()[0],
            "packed uint8 voxels unpacked (scale_factor 1, add_offset 40000) to "
            "uint16");
  // An integer scale that reaches negative values: int16.
  s.vars[0].attrs = {{"scale_factor", NC_SHORT, {-2}}, {"add_offset", NC_SHORT, {10}}};
  test::writeNetcdf(dir.file("negative.nc"), s, NC_64BIT_DATA);
  v = loadVolume(dir.file("negative.nc"));
  EXPECT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(v.at(4, 3, 2), -2.0 * 234 + 10);
  EXPECT_EQ(probeVolume(dir.file("negative.nc")).storedAs, VoxelType::Int16);
}

TEST(NetCdf, FillAndMissingValuesAreReplacedAndCountedAsNaNVoxels) {
  test::TempDir dir;
  // Float: -999 marks two voxels, NaN one more; each becomes the smallest finite value.
  NcSpec s = test::ncSmall(NC_FLOAT);
  s.vars[0].values[7] = -999;
  s.vars[0].values[8] = -999;
  s.vars[0].values[9] = std::nan("");
  s.vars[0].values[0] = 3;  // the smallest other value is then 1
  s.vars[0].attrs = {{"_FillValue", NC_FLOAT, {-999}}};
  test::writeNetcdf(dir.file("fill.nc"), s, NC_NETCDF4);
  Volume v = loadVolume(dir.file("fill.nc"));
  EXPECT_EQ(v.nonFiniteCount(), 3);
  EXPECT_EQ(v.minValue(), 1.0);
  EXPECT_EQ(v.at(2, 1, 0), 1.0);
  EXPECT_EQ(v.at(0, 0, 0), 3.0);

  // Integer storage is kept: _FillValue and a missing_value list, in packed units.
  s = test::ncSmall(NC_SHORT);
  s.vars[0].values[5] = -32767;
  s.vars[0].values[6] = 9999;
  s.vars[0].values[11] = 8888;
  s.vars[0].attrs = {{"_FillValue", NC_SHORT, {-32767}}, {"missing_value", NC_SHORT, {9999, 8888}}};
  test::writeNetcdf(dir.file("ifill.nc"), s, kClassic);
  v = loadVolume(dir.file("ifill.nc"));
  EXPECT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(v.nonFiniteCount(), 3);
  EXPECT_EQ(v.minValue(), 0.0);
  EXPECT_EQ(v.maxValue(), 234.0);
  EXPECT_EQ(v.at(0, 1, 0), 0.0);  // voxel 5 replaced by the smallest value
  EXPECT_EQ(v.notes().back(), "3 missing (fill value) voxels replaced by 0");

  // _Unsigned bytes: -1 is 255, the fill value.
  s = test::ncSmall(NC_BYTE);
  for (double& x : s.vars[0].values) x = x > 127 ? x - 256 : x;
  s.vars[0].values[0] = -1;
  s.vars[0].attrs = {{"_Unsigned", "true"}, {"_FillValue", NC_BYTE, {-1}}};
  test::writeNetcdf(dir.file("unsigned.nc"), s, kClassic);
  v = loadVolume(dir.file("unsigned.nc"));
  EXPECT_EQ(v.type(), VoxelType::UInt8);
  EXPECT_EQ(v.nonFiniteCount(), 1);
  EXPECT_EQ(v.at(4, 3, 2), 234.0);
  EXPECT_EQ(v.at(0, 0, 0), 1.0);
}

TEST(NetCdf, ValuesOutsideTheValidRangeAreMissingAsFillValuesAre) {
  test::TempDir dir;
  // Float: valid_range [2, 200]; the ramp's 0 and 1 and the 19 values 201 to 234 are missing
  // and become the smallest valid value, in every format.
  NcSpec s = test::ncSmall(NC_FLOAT);
  s.vars[0].attrs = {{"valid_range", NC_FLOAT, {2, 200}}};
  for (int format : kFormats) {
    test::writeNetcdf(dir.file("range.nc"), s, format);
    const Volume v = loadVolume(dir.file("range.nc"));
    EXPECT_EQ(v.nonFiniteCount(), 21) << format;
    EXPECT_EQ(v.minValue(), 2.0);
    EXPECT_EQ(v.maxValue(), 200.0);
    for (std::int64_t k = 0; k < 3; ++k)
      for (std::int64_t j = 0; j < 4; ++j)
        for (std::int64_t i = 0; i < 5; ++i) {
          const double r = double(i + 10 * j + 100 * k);
          ASSERT_EQ(v.at(i, j, k), r < 2 || r > 200 ? 2.0 : r) << format << " " << i << j << k;
        }
  }

  // Integer storage is kept: valid_min and valid_max apart, beside a _FillValue. Missing: the
  // five values below 5, the four above 230 and the fill value 100.
  s = test::ncSmall(NC_SHORT);
  s.vars[0].attrs = {{"valid_min", NC_SHORT, {5}},
                     {"valid_max", NC_SHORT, {230}},
                     {"_FillValue", NC_SHORT, {100}}};
  test::writeNetcdf(dir.file("irange.nc"), s, kClassic);
  Volume v = loadVolume(dir.file("irange.nc"));
  EXPECT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(v.nonFiniteCount(), 10);
  EXPECT_EQ(v.minValue(), 10.0);
  EXPECT_EQ(v.maxValue(), 230.0);
  EXPECT_EQ(v.at(4, 0, 0), 10.0);
  EXPECT_EQ(v.at(0, 0, 1), 10.0);
  EXPECT_EQ(v.at(4, 3, 2), 10.0);
  EXPECT_EQ(v.at(0, 3, 2), 230.0);
  EXPECT_EQ(v.notes().back(),
            "10 missing (fill value or outside the valid range) voxels replaced by 10");

  // The range is in stored (packed) units: a negative scale_factor turns it around. Stored 0 to
  // 2 and 201 to 234 are missing; the others unpack to 10 - 2 x.
  s = test::ncSmall(NC_UBYTE);
  s.vars[0].attrs = {{"scale_factor", NC_SHORT, {-2}},
                     {"add_offset", NC_SHORT, {10}},
                     {"valid_range", NC_UBYTE, {3, 200}}};
  test::writeNetcdf(dir.file("prange.nc"), s, NC_NETCDF4);
  v = loadVolume(dir.file("prange.nc"));
  EXPECT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(v.nonFiniteCount(), 22);
  EXPECT_EQ(v.minValue(), 10.0 - 2 * 200);
  EXPECT_EQ(v.maxValue(), 10.0 - 2 * 3);
  EXPECT_EQ(v.at(1, 0, 0), 10.0 - 2 * 200);
  EXPECT_EQ(v.at(3, 0, 0), 10.0 - 2 * 3);

  // A range that is no range is refused in one sentence.
  s = test::ncSmall(NC_FLOAT);
  s.vars[0].attrs = {{"valid_range", NC_FLOAT, {10, 5}}};
  test::writeNetcdf(dir.file("bad.nc"), s, kClassic);
  EXPECT_EQ(test::errorOf([&] { loadVolume(dir.file("bad.nc")); }),
            "bad.nc: variable v: attribute valid_range = 10 5, its minimum must not be above its "
            "maximum");
  s.vars[0].attrs = {{"valid_range", NC_FLOAT, {10}}};
  test::writeNetcdf(dir.file("bad.nc"), s, kClassic);
  EXPECT_EQ(test::errorOf([&] { probeVolume(dir.file("bad.nc")); }),
            "bad.nc: variable v: attribute valid_range holds 1 value, must hold 2");
  s.vars[0].attrs = {{"valid_min", NC_FLOAT, {10}}, {"valid_max", NC_FLOAT, {5}}};
  test::writeNetcdf(dir.file("bad.nc"), s, kClassic);
  EXPECT_EQ(test::errorOf([&] { loadVolume(dir.file("bad.nc")); }),
            "bad.nc: variable v: attributes valid_min = 10 and valid_max = 5, the minimum must "
            "not be above the maximum");
}

TEST(NetCdf, ADamagedNetcdf4FileIsRefusedAndLeavesNoHdf5ObjectOpen) {
  test::TempDir dir;
  const std::string path = dir.file("damaged.nc");
  test::writeNetcdf(path, test::ncSmall(NC_FLOAT), NC_NETCDF4);
  const std::string whole = test::readBytes(path);
  // Bytes of the root group's object header (after the 48-byte superblock) flipped: libhdf5
  // opens the file, libnetcdf then fails on the group and once left the file open.
  int refused = 0;
  for (std::size_t at = 48; at < 64; ++at) {
    std::string bytes = whole;
    bytes[at] = static_cast<char>(~bytes[at]);
    test::writeBytes(path, bytes);
    try {
      loadVolume(path);
    } catch (const Error& e) {
      ++refused;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    ASSERT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "byte " << at << " flipped";
  }
  EXPECT_EQ(refused, 16);
}

NcVarSpec coordinate(const std::string& name, std::vector<double> values, nc_type t = NC_DOUBLE) {
  NcVarSpec c;
  c.name = name;
  c.type = t;
  c.dims = {name};
  c.values = std::move(values);
  return c;
}

TEST(NetCdf, CoordinateVariablesGiveSpacingAndOriginAndUnevenOnesAWarning) {
  test::TempDir dir;
  NcSpec s = test::ncSmall(NC_FLOAT);
  s.vars.push_back(coordinate("x", {-4, -2, 0, 2, 4}));
  s.vars.push_back(coordinate("y", {10.5, 10.75, 11, 11.25}, NC_FLOAT));
  s.vars.push_back(coordinate("z", {100, 103, 106}));
  test::writeNetcdf(dir.file("even.nc"), s, kClassic);
  Volume v = loadVolume(dir.file("even.nc"));
  EXPECT_EQ(v.spacing(), glm::dvec3(2, 0.25, 3));
  EXPECT_EQ(v.origin(), glm::dvec3(-4, 10.5, 100));
  EXPECT_TRUE(v.notes().empty());
  const VolumeHeader h = probeVolume(dir.file("even.nc"));
  EXPECT_EQ(h.origin, v.origin());
  EXPECT_EQ(listNetcdfVariables(dir.file("even.nc")).size(), 1u);  // coordinates are 1D

  // Uneven z; descending y (latitude from north to south) is flipped into place.
  s.vars[2] = coordinate("y", {60, 40, 20, 0});
  s.vars[3] = coordinate("z", {0, 1, 3});
  test::writeNetcdf(dir.file("uneven.nc"), s, NC_NETCDF4);
  v = loadVolume(dir.file("uneven.nc"));
  EXPECT_EQ(v.spacing(), glm::dvec3(2, 20, 1.5));
  EXPECT_EQ(v.origin(), glm::dvec3(-4, 0, 0));
  EXPECT_EQ(v.at(0, 0, 0), 30.0);  // stored y = 3 (latitude 0) is now j = 0
  EXPECT_EQ(v.at(0, 3, 0), 0.0);
  ASSERT_EQ(v.notes().size(), 1u);
  EXPECT_EQ(v.notes()[0],
            "warning: coordinate variable z is not evenly spaced (steps from 1 to 2); its mean "
            "step 1.5 is used along z");
  const VolumeHeader u = probeVolume(dir.file("uneven.nc"));
  EXPECT_EQ(u.origin, v.origin());
  EXPECT_EQ(u.spacing, v.spacing());
}

TEST(NetCdf, SeveralVariablesAreListedAndOneIsChosenByName) {
  test::TempDir dir;
  NcSpec s = test::ncSmall(NC_SHORT);
  NcVarSpec w = s.vars[0];
  w.name = "w";
  w.type = NC_FLOAT;
  for (double& x : w.values) x *= 2;
  s.vars.push_back(w);
  NcVarSpec flat;
  flat.name = "surface";
  flat.dims = {"y", "x"};
  flat.values = std::vector<double>(20, 1.0);
  s.vars.push_back(flat);
  const std::string path = dir.file("several.nc");
  test::writeNetcdf(path, s, NC_NETCDF4);
  const auto list = listNetcdfVariables(path);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].name, "v");
  EXPECT_EQ(list[1].name, "w");
  EXPECT_EQ(list[1].dims, (Dims{5, 4, 3}));
  EXPECT_EQ(list[1].dimensions, "z, y, x");
  EXPECT_EQ(list[1].type, "float32");
  EXPECT_EQ(test::errorOf([&] { loadVolume(path); }),
            "several.nc: holds 2 volume variables (v, w); choose one with --dataset");
  LoadOptions o;
  o.dataset = "w";
  const Volume v = loadVolume(path, o);
  EXPECT_EQ(v.at(4, 3, 2), 468.0);
  o.dataset = "surface";
  EXPECT_EQ(test::errorOf([&] { loadVolume(path, o); }),
            "several.nc: variable surface has 2 dimensions, must have 3 (z, y, x) or 4 (time, z, "
            "y, x)");
  o.dataset = "nope";
  EXPECT_EQ(test::errorOf([&] { probeVolume(path, o); }),
            "several.nc: has no variable nope (its volume variables: v, w)");
}

TEST(NetCdf, AFourDimensionalVariableReadsStepZeroOrTheStepGiven) {
  test::TempDir dir;
  for (int cmode : {kClassic, NC_NETCDF4}) {
    NcSpec s;
    s.dims = {{"time", 0}, {"z", 3}, {"y", 4}, {"x", 5}};
    s.records = 3;
    NcVarSpec v;
    v.name = "temp";
    v.type = NC_FLOAT;
    v.dims = {"time", "z", "y", "x"};
    v.values = test::ncRamp(3, 4, 5, 3);
    s.vars.push_back(v);
    const std::string path = dir.file("series.nc");
    test::writeNetcdf(path, s, cmode);
    Volume vol = loadVolume(path);
    expectRamp(vol);
    LoadOptions o;
    o.time = 2;
    vol = loadVolume(path, o);
    expectRamp(vol, 2000);
    EXPECT_EQ(vol.notes().back(), "time step 2 of 3 read");
    const VolumeHeader h = probeVolume(path, o);
    EXPECT_EQ(h.timeSteps, 3u);
    test::expectProbeMatches(h, vol);
    EXPECT_EQ(listNetcdfVariables(path)[0].timeSteps, 3u);
    o.time = 3;
    EXPECT_EQ(test::errorOf([&] { loadVolume(path, o); }),
              "series.nc: variable temp: time step 3 does not exist (time has 3 steps, 0 to 2)");
  }
  const std::string path3 = dir.file("still.nc");
  test::writeNetcdf(path3, test::ncSmall(NC_FLOAT), kClassic);
  LoadOptions o;
  o.time = 1;
  EXPECT_EQ(test::errorOf([&] { loadVolume(path3, o); }),
            "still.nc: variable v has no time dimension, so it has no time step 1");
}

TEST(NetCdf, TheSameVolumeFromNetcdfAndNrrdHasTheSameVoxelsBitForBit) {
  test::TempDir dir;
  NcSpec s;
  s.dims = {{"z", 7}, {"y", 6}, {"x", 9}};
  NcVarSpec v;
  v.name = "density";
  v.type = NC_FLOAT;
  v.dims = {"z", "y", "x"};
  for (int i = 0; i < 7 * 6 * 9; ++i) v.values.push_back(std::sin(i * 0.37) * 100.0);
  s.vars.push_back(v);
  s.vars.push_back(coordinate("x", {0, 0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4}));
  test::writeNetcdf(dir.file("d.nc"), s, NC_NETCDF4);
  const Volume a = loadVolume(dir.file("d.nc"));
  writeNrrd(a, dir.file("d.nrrd"));
  const Volume b = loadVolume(dir.file("d.nrrd"));
  ASSERT_EQ(a.bytes(), b.bytes());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.bytes()), 0);
  EXPECT_EQ(a.spacing(), b.spacing());
  // And the NetCDF's voxels are the float32 values written, x fastest.
  for (int i = 0; i < 7 * 6 * 9; ++i)
    ASSERT_EQ(a.as<float>()[i], static_cast<float>(std::sin(i * 0.37) * 100.0));
}

TEST(NetCdf, AFileInMemoryReadsAsTheFileOnDisk) {
  test::TempDir dir;
  test::writeNetcdf(dir.file("m.nc"), test::ncSmall(NC_USHORT), NC_NETCDF4);
  std::string bytes = test::readBytes(dir.file("m.nc"));
  const Volume a = readNetcdfInMemory("m.nc", bytes.data(), bytes.size(), "v");
  expectRamp(a);
  EXPECT_EQ(listNetcdfVariablesInMemory("m.nc", bytes.data(), bytes.size()).size(), 1u);
  EXPECT_EQ(
      test::errorOf([&] { readNetcdfInMemory("m.nc", bytes.data(), 100, "v"); }).rfind("m.nc: ", 0),
      0u);
}

TEST(NetCdf, DamagedFilesAndWrongAttributesAreRefusedInOneSentence) {
  test::TempDir dir;
  const std::string path = dir.file("bad.nc");
  NcSpec s = test::ncSmall(NC_SHORT);
  test::writeNetcdf(path, s, kClassic);
  const std::string whole = test::readBytes(path);
  test::writeBytes(path, whole.substr(0, whole.size() - 1));
  EXPECT_EQ(test::errorOf([&] { loadVolume(path); }),
            "bad.nc: the data of variable v ends at byte " + std::to_string(whole.size()) +
                ", beyond the file's " + std::to_string(whole.size() - 1) +
                " bytes (truncated file)");
  test::writeBytes(path, whole.substr(0, 20));
  test::expectErrorContaining([&] { loadVolume(path); }, {"bad.nc: "});

  s.vars[0].attrs = {{"scale_factor", "0.5"}};
  test::writeNetcdf(path, s, NC_NETCDF4);
  EXPECT_EQ(test::errorOf([&] { loadVolume(path); }),
            "bad.nc: variable v: attribute scale_factor is text, must be numeric");
  s.vars[0].attrs = {{"add_offset", NC_DOUBLE, {1, 2}}};
  test::writeNetcdf(path, s, kClassic);
  EXPECT_EQ(test::errorOf([&] { probeVolume(path); }),
            "bad.nc: variable v: attribute add_offset holds 2 values, must hold one");
  s.vars[0].attrs = {{"scale_factor", NC_DOUBLE, {0}}};
  test::writeNetcdf(path, s, kClassic);
  EXPECT_EQ(test::errorOf([&] { loadVolume(path); }),
            "bad.nc: variable v: attribute scale_factor = 0, must not be 0");

  NcSpec huge;
  huge.dims = {{"z", 4096}, {"y", 4096}, {"x", 4096}};
  huge.vars.push_back({"big", NC_FLOAT, {"z", "y", "x"}, {}, {}, false, {1, 64, 64}});
  test::writeNetcdf(path, huge, NC_NETCDF4);
  setMemoryBudget(std::uint64_t{1} << 30);
  test::expectErrorContaining([&] { loadVolume(path); },
                              {"bad.nc: variable big: needs 256.0 GiB", "memory budget"});
  setMemoryBudget(0);
  // Absurd dimensions in a classic header (x's length is the word at byte 48) cannot fit in the
  // file: refused against its size.
  std::string poked = whole;
  poked[48] = '\x7f';
  poked[49] = poked[50] = poked[51] = '\xff';
  test::writeBytes(path, poked);
  EXPECT_EQ(test::errorOf([&] { loadVolume(path); }),
            "bad.nc: variable v: needs 51539607528 bytes of data (2147483647 x 4 x 3 int16), more "
            "than the file's " +
                std::to_string(whole.size()) + " bytes");
  // A variable's rank (the word at byte 76, after three dimensions and no attributes) that the
  // file cannot hold: refused before libnetcdf allocates the rank it declares.
  poked = whole;
  ASSERT_EQ(poked.substr(76, 4), std::string("\0\0\0\3", 4));
  poked[76] = '\x7f';
  poked[77] = poked[78] = poked[79] = '\xff';
  test::writeBytes(path, poked);
  const std::string damaged =
      "bad.nc: the NetCDF header ends before its variables are described (damaged file)";
  EXPECT_EQ(test::errorOf([&] { listNetcdfVariables(path); }), damaged);
  EXPECT_EQ(
      test::errorOf([&] { listNetcdfVariablesInMemory("bad.nc", poked.data(), poked.size()); }),
      damaged);
}

}  // namespace
}  // namespace voxplore
