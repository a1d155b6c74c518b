#include "procedural/procedural.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/nrrd.h"
#include "io/procedural_nrrd.h"
#include "test_util.h"

namespace voxplore {
namespace {

namespace fs = std::filesystem;

const std::vector<ProceduralKind> kKinds{
    ProceduralKind::MarschnerLobb, ProceduralKind::Sphere,     ProceduralKind::Shells,
    ProceduralKind::Potential,     ProceduralKind::Turbulence, ProceduralKind::MixingLayer};

double coord(std::int64_t i, std::int64_t n) {
  return n == 1 ? 0.0 : -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(n - 1);
}

// The Marschner-Lobb signal written out independently of the implementation.
double marschnerLobbReference(double x, double y, double z) {
  const double pi = std::numbers::pi, fM = 6.0, alpha = 0.25;
  const double r = std::sqrt(x * x + y * y);
  const double rhoR = std::cos(2.0 * pi * fM * std::cos(pi * r / 2.0));
  return (1.0 - std::sin(pi * z / 2.0) + alpha * (1.0 + rhoR)) / (2.0 * (1.0 + alpha));
}

std::vector<std::uint8_t> bytesOf(const Volume& v) {
  return std::vector<std::uint8_t>(v.data(), v.data() + v.bytes());
}

std::string errorMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no Error thrown)";
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(Procedural, MarschnerLobbMatchesItsFormulaAtSeveralPoints) {
  const double points[][3] = {{0, 0, 0},          {1, 1, 1},         {-1, -1, -1},
                              {0.5, -0.25, 0.75}, {-0.3, 0.9, -0.6}, {0.123, 0.456, 0.789},
                              {1, 0, -1},         {0, 0.7, 0.2}};
  for (const auto& p : points)
    EXPECT_NEAR(proceduralValue(ProceduralKind::MarschnerLobb, p[0], p[1], p[2]),
                marschnerLobbReference(p[0], p[1], p[2]), 1e-12)
        << p[0] << " " << p[1] << " " << p[2];
  // Known values: at the origin rho_r(0) = cos(12 pi) = 1, so rho = (1 + 2 alpha) / (2 + 2 alpha).
  EXPECT_NEAR(proceduralValue(ProceduralKind::MarschnerLobb, 0, 0, 0), 1.5 / 2.5, 1e-12);
  // z = 1, r = 0: (1 - 1 + 0.5) / 2.5.
  EXPECT_NEAR(proceduralValue(ProceduralKind::MarschnerLobb, 0, 0, 1), 0.2, 1e-12);
}

TEST(Procedural, MarschnerLobbRangeIsWithinUnitInterval) {
  const Volume v = generateVolume(ProceduralKind::MarschnerLobb, {41, 41, 41}, VoxelType::Float32);
  EXPECT_GE(v.minValue(), 0.0);
  EXPECT_LE(v.maxValue(), 1.0);
  // The signal reaches (almost) both ends: 0 needs z = 1 and rho_r = -1, 1 needs z = -1, rho_r = 1.
  EXPECT_LT(v.minValue(), 0.02);
  EXPECT_GT(v.maxValue(), 0.98);
  for (std::int64_t k = 0; k < 41; k += 7)
    for (std::int64_t j = 0; j < 41; j += 5)
      for (std::int64_t i = 0; i < 41; i += 3)
        EXPECT_NEAR(v.at(i, j, k), marschnerLobbReference(coord(i, 41), coord(j, 41), coord(k, 41)),
                    1e-6);
}

TEST(Procedural, EveryKindGivesValuesInUnitRangeWithNonDegenerateSpread) {
  for (ProceduralKind kind : kKinds) {
    SCOPED_TRACE(proceduralKindName(kind));
    const Volume v = generateVolume(kind, {32, 32, 32}, VoxelType::Float32);
    EXPECT_GE(v.minValue(), 0.0);
    EXPECT_LE(v.maxValue(), 1.0);
    EXPECT_GT(v.maxValue() - v.minValue(), 0.5);
    double sum = 0.0, sum2 = 0.0;
    const float* d = v.as<float>();
    for (std::int64_t i = 0; i < v.voxelCount(); ++i) {
      sum += d[i];
      sum2 += double(d[i]) * d[i];
    }
    const double n = static_cast<double>(v.voxelCount());
    const double mean = sum / n;
    EXPECT_GT(std::sqrt(sum2 / n - mean * mean), 0.05);
    // At least half of 10 histogram bins are used.
    const Histogram h = v.histogram(10);
    EXPECT_GE(std::count_if(h.counts.begin(), h.counts.end(), [](auto c) { return c > 0; }), 5);
  }
}

TEST(Procedural, GeneratedVoxelsEqualProceduralValueAtTheirCoordinates) {
  const Dims dims{17, 13, 11};
  for (ProceduralKind kind : kKinds) {
    SCOPED_TRACE(proceduralKindName(kind));
    const Volume v = generateVolume(kind, dims, VoxelType::Float32, 7);
    for (std::int64_t k = 0; k < dims[2]; k += 2)
      for (std::int64_t j = 0; j < dims[1]; j += 3)
        for (std::int64_t i = 0; i < dims[0]; ++i) {
          const double expected =
              proceduralValue(kind, coord(i, dims[0]), coord(j, dims[1]), coord(k, dims[2]), 7);
          ASSERT_NEAR(v.at(i, j, k), expected, 1e-6) << i << " " << j << " " << k;
        }
  }
}

TEST(Procedural, GenerateSlicesOverTwoHalvesEqualsOneFullCall) {
  // The second shape has rows longer than one internal segment.
  for (const Dims& dims : {Dims{37, 20, 9}, Dims{1500, 3, 4}}) {
    for (ProceduralKind kind : kKinds) {
      SCOPED_TRACE(proceduralKindName(kind));
      const std::size_t slice = static_cast<std::size_t>(dims[0] * dims[1]) * 2;
      std::vector<std::uint8_t> full(slice * static_cast<std::size_t>(dims[2]));
      std::vector<std::uint8_t> halves(full.size(), 0xab);
      generateSlices(kind, dims, VoxelType::UInt16, 0, dims[2], full.data(), 3);
      const std::int64_t mid = dims[2] / 2;
      generateSlices(kind, dims, VoxelType::UInt16, 0, mid, halves.data(), 3);
      generateSlices(kind, dims, VoxelType::UInt16, mid, dims[2],
                     halves.data() + slice * static_cast<std::size_t>(mid), 3);
      EXPECT_EQ(full, halves);
    }
  }
}

TEST(Procedural, GenerateSlicesRejectsABadSliceRange) {
  std::vector<std::uint8_t> buf(64);
  EXPECT_NE(errorMessage([&] {
              generateSlices(ProceduralKind::Sphere, {4, 4, 4}, VoxelType::UInt8, 2, 5, buf.data());
            }).find("outside"),
            std::string::npos);
  EXPECT_THROW(
      generateSlices(ProceduralKind::Sphere, {4, 0, 4}, VoxelType::UInt8, 0, 1, buf.data()), Error);
}

TEST(Procedural, GenerateVolumeIsDeterministicForTheSameSeed) {
  for (ProceduralKind kind : kKinds) {
    SCOPED_TRACE(proceduralKindName(kind));
    const Volume a = generateVolume(kind, {24, 20, 16}, VoxelType::UInt8, 42);
    const Volume b = generateVolume(kind, {24, 20, 16}, VoxelType::UInt8, 42);
    EXPECT_EQ(bytesOf(a), bytesOf(b));
  }
}

TEST(Procedural, DifferentSeedsGiveDifferentRandomVolumes) {
  for (ProceduralKind kind :
       {ProceduralKind::Potential, ProceduralKind::Turbulence, ProceduralKind::MixingLayer}) {
    SCOPED_TRACE(proceduralKindName(kind));
    const Volume a = generateVolume(kind, {24, 20, 16}, VoxelType::UInt8, 1);
    const Volume b = generateVolume(kind, {24, 20, 16}, VoxelType::UInt8, 2);
    EXPECT_NE(bytesOf(a), bytesOf(b));
  }
}

TEST(Procedural, OutputIsIdenticalForAnyThreadCount) {
  for (ProceduralKind kind : kKinds) {
    SCOPED_TRACE(proceduralKindName(kind));
    const Volume many = generateVolume(kind, {40, 33, 21}, VoxelType::Float32, 5);
    tbb::task_arena single(1);
    std::vector<std::uint8_t> one;
    single.execute([&] {
      one = bytesOf(generateVolume(kind, {40, 33, 21}, VoxelType::Float32, 5));
    });
    EXPECT_EQ(bytesOf(many), one);
  }
}

TEST(Procedural, TypeMappingRoundsTheUnitValue) {
  const Dims dims{9, 7, 5};
  const Volume u8 = generateVolume(ProceduralKind::MarschnerLobb, dims, VoxelType::UInt8);
  const Volume u16 = generateVolume(ProceduralKind::MarschnerLobb, dims, VoxelType::UInt16);
  const Volume i16 = generateVolume(ProceduralKind::MarschnerLobb, dims, VoxelType::Int16);
  const Volume f32 = generateVolume(ProceduralKind::MarschnerLobb, dims, VoxelType::Float32);
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i) {
        const double v = proceduralValue(ProceduralKind::MarschnerLobb, coord(i, dims[0]),
                                         coord(j, dims[1]), coord(k, dims[2]));
        ASSERT_EQ(u8.at(i, j, k), std::round(255.0 * v));
        ASSERT_EQ(u16.at(i, j, k), std::round(65535.0 * v));
        ASSERT_EQ(i16.at(i, j, k), std::round(32767.0 * v));
        ASSERT_EQ(f32.at(i, j, k), static_cast<double>(static_cast<float>(v)));
      }
  EXPECT_EQ(u8.at(4, 3, 2), std::round(255.0 * 0.6));  // the centre voxel: rho(0,0,0) = 0.6
}

TEST(Procedural, GenerateVolumeSetsSourceAndFinalizes) {
  const Volume v = generateVolume(ProceduralKind::Shells, {8, 6, 4}, VoxelType::UInt8);
  EXPECT_EQ(v.source, "generated:shells:8x6x4");
  EXPECT_EQ(v.spacing(), glm::dvec3(1, 1, 1));
  EXPECT_EQ(v.origin(), glm::dvec3(0, 0, 0));
  EXPECT_GT(v.maxValue(), v.minValue());
}

TEST(Procedural, GenerateToNrrdWritesTheHeaderAndExactlyTheVolumeBytes) {
  test::TempDir dir;
  for (VoxelType type : {VoxelType::UInt8, VoxelType::Int16, VoxelType::Float32}) {
    SCOPED_TRACE(voxelTypeName(type));
    const Dims dims{30, 21, 17};
    const fs::path path = dir.file(std::string("mixing_") + voxelTypeName(type) + ".nrrd");
    std::vector<double> fractions;
    generateToNrrd(ProceduralKind::MixingLayer, dims, type, path.string(), 9, [&](double f) {
      fractions.push_back(f);
      return true;
    });
    EXPECT_FALSE(fs::exists(path.string() + ".part"));
    const std::string file = readFile(path);
    ASSERT_EQ(file.rfind("NRRD", 0), 0u);
    const std::size_t end = file.find("\n\n");
    ASSERT_NE(end, std::string::npos);
    const std::string header = file.substr(0, end + 1);
    // NRRD spells float32 "float".
    const std::string nrrdType = type == VoxelType::Float32 ? "float" : voxelTypeName(type);
    EXPECT_NE(header.find("type: " + nrrdType + "\n"), std::string::npos);
    // The file reads back through the NRRD reader as the same volume.
    EXPECT_EQ(readNrrd(path.string()).dims(), dims);
    EXPECT_NE(header.find("sizes: 30 21 17"), std::string::npos);
    const std::string payload = file.substr(end + 2);
    ASSERT_EQ(payload.size(), static_cast<std::size_t>(30 * 21 * 17) * voxelSize(type));
    const Volume v = generateVolume(ProceduralKind::MixingLayer, dims, type, 9);
    EXPECT_EQ(std::memcmp(payload.data(), v.data(), payload.size()), 0);
    // Progress after each slab, increasing, ending at 1.
    ASSERT_GE(fractions.size(), 2u);
    EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
    EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
    fs::remove(path);
  }
}

TEST(Procedural, SingleVoxelAndSingleColumnVolumesWork) {
  for (ProceduralKind kind : kKinds) {
    SCOPED_TRACE(proceduralKindName(kind));
    const Volume one = generateVolume(kind, {1, 1, 1}, VoxelType::Float32);
    EXPECT_FLOAT_EQ(static_cast<float>(one.at(0, 0, 0)),
                    static_cast<float>(proceduralValue(kind, 0, 0, 0)));
    const Volume thin = generateVolume(kind, {1, 16, 16}, VoxelType::Float32);
    EXPECT_EQ(thin.voxelCount(), 256);
    EXPECT_FLOAT_EQ(static_cast<float>(thin.at(0, 15, 0)),
                    static_cast<float>(proceduralValue(kind, 0, 1, -1)));
  }
  test::TempDir dir;
  const fs::path path = dir.file("one.nrrd");
  generateToNrrd(ProceduralKind::Sphere, {1, 1, 1}, VoxelType::UInt8, path.string());
  const std::string file = readFile(path);
  const std::size_t end = file.find("\n\n");
  ASSERT_NE(end, std::string::npos);
  ASSERT_EQ(file.size(), end + 3);
  EXPECT_EQ(static_cast<unsigned char>(file.back()), 255);  // the sphere's centre
  fs::remove(path);
}

TEST(Procedural, CancelThroughProgressThrowsAndRemovesThePartialFile) {
  test::TempDir dir;
  const fs::path path = dir.file("cancelled.nrrd");
  int calls = 0;
  const std::string message = errorMessage([&] {
    generateToNrrd(ProceduralKind::Turbulence, {32, 32, 32}, VoxelType::UInt8, path.string(), 1,
                   [&](double) { return ++calls < 2; });
  });
  EXPECT_EQ(message, "generation cancelled");
  EXPECT_EQ(calls, 2);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".part"));

  EXPECT_EQ(errorMessage([] {
              generateVolume(ProceduralKind::Sphere, {16, 16, 16}, VoxelType::UInt8, 1,
                             [](double) { return false; });
            }),
            "generation cancelled");
}

TEST(Procedural, UnknownKindNameThrows) {
  EXPECT_EQ(errorMessage([] { parseProceduralKind("cube"); }),
            "unknown volume kind 'cube', must be one of: marschner-lobb, sphere, shells, "
            "potential, turbulence, mixing-layer");
}

TEST(Procedural, KindNamesRoundTrip) {
  const std::vector<std::string> names = proceduralKindNames();
  ASSERT_EQ(names.size(), kKinds.size());
  for (std::size_t i = 0; i < kKinds.size(); ++i) {
    EXPECT_EQ(names[i], proceduralKindName(kKinds[i]));
    EXPECT_EQ(parseProceduralKind(names[i]), kKinds[i]);
  }
}

}  // namespace
}  // namespace voxplore
