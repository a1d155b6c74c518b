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
        const glm::vec3 d = glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, 0.3f));
        for (int a = 0; a < 3; ++a) {
          rays.o[a][r] = u01(rng) * float(v.dims()[a] - 1);
          rays.dir[a][r] = d[a];
        }
        rays.jitter[r] = u01(rng);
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
      const glm::vec3 d = glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, 0.3f));
      for (int a = 0; a < 3; ++a) {
        rays.o[a][r] = u01(rng) * float(v.dims()[a] - 1);
        rays.dir[a][r] = d[a];
      }
      rays.jitter[r] = u01(rng);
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

}  // namespace
}  // namespace voxplore
