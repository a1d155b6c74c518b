// The projection modes' and the isosurface's SIMD kernels against their scalar twins for every
// instruction set compiled in: random jobs of every voxel type, on the uniform lattice and a
// differential one, the reductions carried from call to call.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "kernels/dispatch.h"
#include "kernels/march.h"
#include "procedural/procedural.h"
#include "render/kernel_binding.h"

namespace voxplore {
namespace {

/// Ray r of the packet: a random origin inside `v`, a random direction mostly along +z, a
/// random jitter.
void randomRay(const Volume& v, std::mt19937& rng, MarchRays& rays, int r) {
  std::uniform_real_distribution<float> u01(0, 1);
  const glm::vec3 d = glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, 0.3f));
  for (int a = 0; a < 3; ++a) {
    rays.o[a][r] = u01(rng) * float(v.dims()[a] - 1);
    rays.dir[a][r] = d[a];
  }
  rays.jitter[r] = u01(rng);
}

/// Calls f(name, fn) with the scalar twin, then with the SIMD kernel on each instruction set
/// compiled in (forced while f runs).
template <typename F>
void forEachKernel(ProjectFn scalar, ProjectFn (*simd)(), F f) {
  f(std::string("scalar"), scalar);
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    f(simdTargetName(), simd());
  }
  forceSimdTarget(0);
}

TEST(ProjectKernels, SimdMatchesScalarTwinOnRandomJobsForEveryTarget) {
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 11);
    const float tol = 1e-4f * float(v.maxValue() - v.minValue());
    for (bool differential : {false, true}) {
      const std::string what =
          std::string(voxelTypeName(type)) + (differential ? " differential" : " uniform");
      MarchParams p;
      p.vol = marchVolumeOf(v);
      p.dt = 0.4f;
      std::mt19937 rng(99);
      std::uniform_real_distribution<float> u01(0, 1);
      MarchRays rays{};
      ProjectRays reduced{};
      MarchJob jobs[kPacketRays];
      constexpr int kStride = 40;
      std::vector<float> lattice(std::size_t(kPacketRays) * kStride);
      for (int r = 0; r < kPacketRays; ++r) {
        randomRay(v, rng, rays, r);
        // Some rays hold values from an earlier call; some jobs are empty.
        const bool earlier = r % 3 == 0;
        reduced.vmax[r] =
            earlier ? float(v.minValue()) + 1 : -std::numeric_limits<float>::infinity();
        reduced.vmin[r] =
            earlier ? float(v.maxValue()) - 1 : std::numeric_limits<float>::infinity();
        reduced.vsum[r] = earlier ? 10.0f : 0.0f;
        reduced.vcount[r] = earlier ? 3 : 0;
        const int k0 = int(u01(rng) * 5);
        jobs[r] = {r, k0, r % 7 == 0 ? k0 : k0 + 1 + int(u01(rng) * 30)};
        float t = rays.jitter[r] * 0.3f;
        for (int k = 0; k < kStride; ++k, t += 0.2f + 0.02f * float(k))
          lattice[r * kStride + k] = t;
      }
      if (differential) {
        p.lattice = lattice.data();
        p.latticeStride = kStride;
      }
      ProjectRays expected = reduced;
      std::uint64_t ns = 0;
      projectScalar(p, rays, expected, jobs, kPacketRays, &ns);
      for (std::int64_t target : simdTargets()) {
        forceSimdTarget(target);
        ProjectRays got = reduced;
        std::uint64_t nv = 0;
        projectSimd()(p, rays, got, jobs, kPacketRays, &nv);
        EXPECT_EQ(nv, ns) << simdTargetName() << " " << what;
        for (int r = 0; r < kPacketRays; ++r) {
          SCOPED_TRACE(simdTargetName() + " " + what + " ray " + std::to_string(r));
          EXPECT_EQ(got.vcount[r], expected.vcount[r]);
          if (expected.vcount[r] == 0) {  // nothing reduced: the starting infinities
            EXPECT_EQ(got.vmax[r], expected.vmax[r]);
            EXPECT_EQ(got.vmin[r], expected.vmin[r]);
            continue;
          }
          EXPECT_NEAR(got.vmax[r], expected.vmax[r], tol);
          EXPECT_NEAR(got.vmin[r], expected.vmin[r], tol);
          EXPECT_NEAR(got.vsum[r], expected.vsum[r], tol * float(expected.vcount[r] + 1));
        }
      }
      forceSimdTarget(0);
    }
  }
}

TEST(IsoKernels, SimdFindsTheScalarTwinsCrossingsForEveryTarget) {
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 5);
    MarchParams p;
    p.vol = marchVolumeOf(v);
    p.dt = 0.3f;
    p.isoValue = float(v.minValue() + 0.5037 * (v.maxValue() - v.minValue()));
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u01(0, 1);
    MarchRays rays{};
    MarchJob jobs[kPacketRays];
    ProjectRays start{};
    int found = 0;
    for (int r = 0; r < kPacketRays; ++r) {
      randomRay(v, rng, rays, r);
      const int k0 = int(u01(rng) * 5);
      jobs[r] = {r, k0, r % 9 == 0 ? k0 : k0 + 1 + int(u01(rng) * 40)};
      start.crossing[r] = -1;
    }
    ProjectRays expected = start;
    std::uint64_t ns = 0;
    isoScalar(p, rays, expected, jobs, kPacketRays, &ns);
    for (int r = 0; r < kPacketRays; ++r) found += expected.crossing[r] >= 0;
    EXPECT_GT(found, 10) << voxelTypeName(type);
    EXPECT_LT(found, kPacketRays) << voxelTypeName(type);
    for (std::int64_t target : simdTargets()) {
      forceSimdTarget(target);
      ProjectRays got = start;
      std::uint64_t nv = 0;
      isoSimd()(p, rays, got, jobs, kPacketRays, &nv);
      EXPECT_EQ(nv, ns) << simdTargetName() << " " << voxelTypeName(type);
      for (int r = 0; r < kPacketRays; ++r)
        EXPECT_EQ(got.crossing[r], expected.crossing[r])
            << simdTargetName() << " " << voxelTypeName(type) << " ray " << r;
    }
    forceSimdTarget(0);
  }
}

/// Each ray's job cut in three at random (the isosurface's pieces overlapping by the one sample
/// that starts the next piece's pairs), ordered as the tracer's rounds give them (every ray's
/// first piece, then every second, then every third) or `byRay`, a ray's pieces side by side
/// (so that the SIMD lanes hold them at once).
std::vector<MarchJob> splitJobs(const MarchJob* jobs, bool overlap, bool byRay, std::mt19937& rng) {
  std::vector<MarchJob> pieces[3];
  for (int r = 0; r < kPacketRays; ++r) {
    const MarchJob& j = jobs[r];
    if (j.k1 - j.k0 < 3) {
      pieces[0].push_back(j);
      continue;
    }
    std::uniform_int_distribution<int> cut(j.k0 + 1, j.k1 - 1);
    int a = cut(rng), b = cut(rng);
    if (a > b) std::swap(a, b);
    const int o = overlap ? 1 : 0;
    pieces[0].push_back({j.ray, j.k0, a + o});
    pieces[1].push_back({j.ray, a, b + o});
    pieces[2].push_back({j.ray, b, j.k1});
  }
  std::vector<MarchJob> all;
  for (const auto& p : pieces) all.insert(all.end(), p.begin(), p.end());
  if (byRay)
    std::stable_sort(all.begin(), all.end(),
                     [](const MarchJob& a, const MarchJob& b) { return a.ray < b.ray; });
  return all;
}

TEST(ProjectKernels, SeveralJobsOfARayInOneCallReduceAsOne) {
  const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, VoxelType::UInt8, 3);
  MarchParams p;
  p.vol = marchVolumeOf(v);
  p.dt = 0.4f;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u01(0, 1);
  MarchRays rays{};
  ProjectRays start{};
  MarchJob jobs[kPacketRays];
  for (int r = 0; r < kPacketRays; ++r) {
    randomRay(v, rng, rays, r);
    start.vmax[r] = -std::numeric_limits<float>::infinity();
    start.vmin[r] = std::numeric_limits<float>::infinity();
    jobs[r] = {r, 0, 2 + int(u01(rng) * 40)};
  }
  const std::vector<MarchJob> split = splitJobs(jobs, false, true, rng);
  forEachKernel(&projectScalar, &projectSimd, [&](const std::string& name, ProjectFn fn) {
    ProjectRays whole = start, pieces = start;
    std::uint64_t n1 = 0, n2 = 0;
    fn(p, rays, whole, jobs, kPacketRays, &n1);
    fn(p, rays, pieces, split.data(), int(split.size()), &n2);
    EXPECT_EQ(n2, n1) << name;
    for (int r = 0; r < kPacketRays; ++r) {
      SCOPED_TRACE(name + " ray " + std::to_string(r));
      // The same samples: the same maximum, minimum and count, bit for bit.
      EXPECT_EQ(pieces.vmax[r], whole.vmax[r]);
      EXPECT_EQ(pieces.vmin[r], whole.vmin[r]);
      EXPECT_EQ(pieces.vcount[r], whole.vcount[r]);
    }
  });
}

/// The crossings of random rays (isoScalar) as brackets [tau_(k-1), tau_k] with the side of
/// their first end, as shadeIsosurface builds them.
IsoBrackets crossingBrackets(const MarchParams& p, const Volume& v, std::mt19937& rng) {
  MarchRays rays{};
  MarchJob jobs[kPacketRays];
  ProjectRays found{};
  for (int r = 0; r < kPacketRays; ++r) {
    randomRay(v, rng, rays, r);
    jobs[r] = {r, 0, 60};
    found.crossing[r] = -1;
  }
  std::uint64_t samples = 0;
  isoScalar(p, rays, found, jobs, kPacketRays, &samples);
  IsoBrackets b;
  for (int r = 0; r < kPacketRays; ++r) {
    const std::int32_t k = found.crossing[r];
    if (k <= 0) continue;
    const int i = b.count++;
    b.lo[i] = sampleTau(k - 1, rays.jitter[r], p.dt);
    b.hi[i] = sampleTau(k, rays.jitter[r], p.dt);
    float q[3];
    for (int a = 0; a < 3; ++a) {
      b.o[a][i] = rays.o[a][r];
      b.d[a][i] = rays.dir[a][r];
      q[a] = b.o[a][i] + b.lo[i] * b.d[a][i];
    }
    b.before[i] = sampleField(p, q, nullptr) >= p.isoValue ? 1 : 0;
  }
  for (int i = b.count; i < kPacketRays; ++i) {
    b.lo[i] = b.hi[i] = 0.0f;
    b.before[i] = 0;
    for (int a = 0; a < 3; ++a) b.o[a][i] = b.d[a][i] = 0.0f;
  }
  return b;
}

TEST(IsoKernels, RefineMatchesTheScalarTwinForEveryTarget) {
  // Brackets of half a cell bisected to a thousandth of a cell: most lanes settle in one cell
  // after a halving or two (the SIMD kernel then reuses its corners), some straddle a cell
  // face for longer. Every hit must be the scalar twin's to within the bisection's rounding.
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 8);
    MarchParams p;
    p.vol = marchVolumeOf(v);
    p.dt = 0.5f;
    p.isoValue = float(v.minValue() + 0.4987 * (v.maxValue() - v.minValue()));
    const float tolerance = 1e-3f;
    std::mt19937 rng(21);
    const IsoBrackets start = crossingBrackets(p, v, rng);
    ASSERT_GT(start.count, 16) << voxelTypeName(type);
    IsoBrackets expected = start;
    isoRefineScalar(p, expected, tolerance);
    for (std::int64_t target : simdTargets()) {
      forceSimdTarget(target);
      IsoBrackets got = start;
      isoRefineSimd()(p, got, tolerance);
      for (int i = 0; i < start.count; ++i) {
        const std::string what =
            simdTargetName() + " " + voxelTypeName(type) + " bracket " + std::to_string(i);
        EXPECT_NEAR(got.hit[i], expected.hit[i], 2 * tolerance) << what;
        for (int a = 0; a < 3; ++a)
          EXPECT_NEAR(got.g[a][i], expected.g[a][i], 1e-2f * (1.0f + std::abs(expected.g[a][i])))
              << what << " axis " << a;
      }
    }
    forceSimdTarget(0);
  }
}

TEST(IsoKernels, SeveralJobsOfARayInOneCallFindItsFirstCrossing) {
  const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, VoxelType::UInt8, 8);
  MarchParams p;
  p.vol = marchVolumeOf(v);
  p.dt = 0.3f;
  p.isoValue = float(v.minValue() + 0.5037 * (v.maxValue() - v.minValue()));
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> u01(0, 1);
  MarchRays rays{};
  ProjectRays start{};
  MarchJob jobs[kPacketRays];
  for (int r = 0; r < kPacketRays; ++r) {
    randomRay(v, rng, rays, r);
    jobs[r] = {r, 0, 2 + int(u01(rng) * 60)};
    start.crossing[r] = -1;
  }
  for (bool byRay : {false, true}) {
    const std::vector<MarchJob> split = splitJobs(jobs, true, byRay, rng);
    int later = 0;  // rays with a crossing in a later piece too: the first must be kept
    forEachKernel(&isoScalar, &isoSimd, [&](const std::string& name, ProjectFn fn) {
      ProjectRays whole = start, pieces = start;
      std::uint64_t n1 = 0, n2 = 0;
      fn(p, rays, whole, jobs, kPacketRays, &n1);
      fn(p, rays, pieces, split.data(), int(split.size()), &n2);
      for (int r = 0; r < kPacketRays; ++r)
        EXPECT_EQ(pieces.crossing[r], whole.crossing[r]) << name << " ray " << r;
      if (name == "scalar")
        for (const MarchJob& j : split) {
          ProjectRays one = start;
          std::uint64_t n = 0;
          fn(p, rays, one, &j, 1, &n);
          later += one.crossing[j.ray] >= 0 && one.crossing[j.ray] > whole.crossing[j.ray];
        }
    });
    EXPECT_GT(later, 0) << "no ray crosses twice: the test shows nothing";
  }
}

}  // namespace
}  // namespace voxplore
