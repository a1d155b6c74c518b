// The SIMD march kernel against its scalar twin and against itself with each tuning option
// off, for every instruction set compiled in: random jobs, split drains, kept corners,
// unclamped table entries, samples on the volume's faces.
#include "kernels/march.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <glm/geometric.hpp>
#include <random>
#include <utility>
#include <vector>

#include "kernel_test_util.h"
#include "kernels/dispatch.h"
#include "procedural/procedural.h"
#include "render/kernel_binding.h"
#include "render/tf_tables.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::expectOptionKeepsTheBits;
using test::expectSameRaysBitForBit;
using test::expectSimdMatchesScalar;

TEST(MarchKernels, SimdMatchesScalarTwinOnRandomJobsForEveryTarget) {
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 11);
    const double lo = v.minValue(), span = v.maxValue() - v.minValue();
    // viridis, and zigzags of opacity and colour every 1/500 of the range, steep enough that
    // most entries are marked: most samples take the control points' values (kExactEntry),
    // which differ from their entries'. (Continuous: at a step, the kernels' last-ulp
    // differences in a value could put it on either side.)
    TransferFunction steps;
    for (int i = 1; i < 500; ++i) {
      const double x = lo + i * span / 500;
      steps.opacity.push_back({x, 0.1 + 0.4 * (i % 2)});
      steps.color.push_back({x, {double(i % 2), 0.5, 1.0 - (i % 2)}});
    }
    for (const TransferFunction& tf : {preset("viridis", lo, v.maxValue()), steps})
      for (bool pre : {false, true}) {
        const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
        EXPECT_EQ(tables.exactEntries > tables.entries / 2, tf == steps);
        const std::vector<MarchStep> step = stepTable(tables, 0.4);
        // Phong with whole exponents (by squaring: none, one bit, several bits, the default 16,
        // the largest) and a fractional one (exp and log).
        for (const auto& [lighting, shininess] : std::vector<std::pair<int, float>>{{0, 16.0f},
                                                                                    {1, 16.0f},
                                                                                    {2, 16.0f},
                                                                                    {2, 0.0f},
                                                                                    {2, 1.0f},
                                                                                    {2, 13.0f},
                                                                                    {2, 1024.0f},
                                                                                    {2, 2.5f}}) {
          MarchParams p;
          p.vol = marchVolumeOf(v);
          bindTables(p, tables, step, v);
          p.dt = 0.4f;
          p.termination = 1.0f - 1.0f / 512;
          p.preIntegration = pre;
          p.lighting = static_cast<LightingMode>(lighting);
          p.shininess = shininess;
          std::mt19937 rng(1234);
          std::uniform_real_distribution<float> u01(0, 1);
          MarchRays rays{};
          MarchJob jobs[kPacketRays];
          for (int r = 0; r < kPacketRays; ++r) {
            glm::vec3 d(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f);
            d = glm::normalize(d);
            for (int a = 0; a < 3; ++a) {
              rays.o[a][r] = u01(rng) * float(v.dims()[a] - 1);
              rays.dir[a][r] = d[a];
              rays.w[a][r] = d[a];
            }
            // (Shorter rays for the zigzags: their shortened last steps take sigma from the
            // control points as well.)
            rays.len[r] = tf == steps ? 1 + u01(rng) * 8 : 12;
            rays.jitter[r] = u01(rng);
            jobs[r] = {r, 0,
                       std::min(1 + int(u01(rng) * 25),
                                firstSampleAtOrAfter(rays.len[r], rays.jitter[r], p.dt))};
          }
          expectSimdMatchesScalar(p, rays, jobs,
                                  std::string("type ") + voxelTypeName(type) +
                                      (tf == steps ? " steps" : " viridis") + " pre " +
                                      std::to_string(pre) + " light " + std::to_string(lighting) +
                                      " shininess " + std::to_string(shininess));
        }
      }
  }
}

// A call's last jobs (at most half the lanes busy) are marched several samples of each side by
// side, composited in order: bit for bit what marching them a sample per lane gives, for any
// number of them (1 to 8 jobs: every lane layout), runs that end at the ray's end (the shortened
// last step), early termination inside a lane group's samples, every lighting mode and target.
TEST(MarchKernels, SplitDrainIsBitIdenticalToTheLaneByLaneDrainForEveryTarget) {
  for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 7);
    TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
    for (auto& pt : tf.opacity) pt.opacity = std::min(1.0, pt.opacity * 4);  // rays that terminate
    const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
    const std::vector<MarchStep> step = stepTable(tables, 0.3);
    for (const auto& [lighting, shininess] :
         std::vector<std::pair<int, float>>{{0, 16.0f}, {1, 16.0f}, {2, 16.0f}, {2, 2.5f}})
      for (float termination : {1.0f - 1.0f / 512, 0.3f, 2.0f})
        for (float threshold : {1e-6f, 0.05f})  // (0.05: many samples shaded unlit)
          for (int count : {1, 2, 3, 5, 8, 13, 64}) {
            MarchParams p;
            p.vol = marchVolumeOf(v);
            bindTables(p, tables, step, v);
            p.dt = 0.3f;
            p.termination = termination;
            p.lighting = static_cast<LightingMode>(lighting);
            p.shininess = shininess;
            p.headlight = lighting != 1;  // (a fixed light for diffuse)
            p.lightThreshold = threshold;
            std::mt19937 rng(77 + count);
            std::uniform_real_distribution<float> u01(0, 1);
            MarchRays rays{};
            MarchJob jobs[kPacketRays];
            for (int r = 0; r < kPacketRays; ++r) {
              const glm::vec3 d =
                  glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f));
              for (int a = 0; a < 3; ++a) {
                rays.o[a][r] = u01(rng) * float(v.dims()[a] - 1);
                rays.dir[a][r] = d[a];
                rays.w[a][r] = d[a];
              }
              rays.len[r] = 2 + 14 * u01(rng);
              rays.jitter[r] = u01(rng);
              rays.rgba[3][r] = r % 3 == 0 ? 0.5f * u01(rng) : 0.0f;  // some partly composited
              for (int c = 0; c < 3; ++c) rays.rgba[c][r] = rays.rgba[3][r] * u01(rng);
              // Every third job runs to the ray's end; the others stop short of it.
              const std::int32_t end = firstSampleAtOrAfter(rays.len[r], rays.jitter[r], p.dt);
              const std::int32_t k0 = std::int32_t(u01(rng) * 4);
              const std::int32_t k1 =
                  r % 3 == 1 ? end : std::min(end, k0 + 1 + std::int32_t(u01(rng) * 40));
              jobs[r] = {r, std::min(k0, k1 - 1), k1};
            }
            jobs[count / 2] = {count / 2, 3, 3};  // an empty job: its next sample is its k0
            expectOptionKeepsTheBits(
                p, &MarchTuning::splitDrain, rays, jobs, count,
                std::string(voxelTypeName(type)) + " light " + std::to_string(lighting) +
                    " termination " + std::to_string(termination) + " threshold " +
                    std::to_string(threshold) + " jobs " + std::to_string(count));
          }
  }
}

// At steps far below a cell the kernel keeps each vector's corners and fetches again only when
// some lane has left its cell (MarchTuning::reuseCorners): bit for bit what fetching every
// sample gives, for bundles of nearly parallel rays (lanes that share cells and leave them at
// different samples, refilled lanes, rays that start outside the volume and are clamped), with
// and without lighting and pre-integration, on every voxel type and target.
TEST(MarchKernels, ReusedCornersGiveTheBitsOfFetchingEverySampleForEveryTarget) {
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, type, 5);
    const TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
    const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
    for (float dt : {1.0f / 32, 0.3f}) {
      const std::vector<MarchStep> step = stepTable(tables, dt);
      for (int lighting : {0, 2})
        for (bool pre : {false, true}) {
          MarchParams p;
          p.vol = marchVolumeOf(v);
          bindTables(p, tables, step, v);
          p.dt = dt;
          p.termination = 1.0f - 1.0f / 512;
          p.lighting = static_cast<LightingMode>(lighting);
          p.preIntegration = pre;
          std::mt19937 rng(11 + lighting);
          std::uniform_real_distribution<float> u01(0, 1);
          MarchRays rays{};
          MarchJob jobs[kPacketRays];
          const glm::vec3 axis = glm::normalize(glm::vec3(0.8f, 0.5f, 0.3f));
          for (int r = 0; r < kPacketRays; ++r) {
            // An 8x8 bundle a fifth of a cell apart, from outside the volume's low corner.
            const glm::vec3 d =
                glm::normalize(axis + 0.01f * glm::vec3(u01(rng), u01(rng), u01(rng)));
            const glm::vec3 o =
                glm::vec3(-1.0f, 2.0f + 0.2f * float(r % 8), 3.0f + 0.2f * float(r / 8));
            for (int a = 0; a < 3; ++a) {
              rays.o[a][r] = o[a];
              rays.dir[a][r] = d[a];
              rays.w[a][r] = d[a];
            }
            rays.len[r] = 14 + 4 * u01(rng);
            rays.jitter[r] = u01(rng);
            const std::int32_t end = firstSampleAtOrAfter(rays.len[r], rays.jitter[r], p.dt);
            jobs[r] = {r, std::int32_t(u01(rng) * 8), r % 4 == 0 ? end / 2 : end};
          }
          const std::string what = std::string(voxelTypeName(type)) + " dt " + std::to_string(dt) +
                                   " light " + std::to_string(lighting) + " pre " +
                                   std::to_string(pre);
          EXPECT_GT(expectOptionKeepsTheBits(p, &MarchTuning::reuseCorners, rays, jobs, kPacketRays,
                                             what),
                    std::uint64_t(kPacketRays) * 8)
              << what;
        }
    }
  }
}

// With tables over at least the data's range, integer voxels' table entries need no clamps
// (MarchTuning::entriesCover): bindTables says so only then, and the kernel without the clamps
// gives the bits it gives with them, on volumes holding their type's extreme values, for rays
// that start outside the volume or on its faces (clamped positions) and for rays inside it.
TEST(MarchKernels, UnclampedTableEntriesGiveTheClampedBitsForEveryTarget) {
  struct Case {
    VoxelType type;
    double lo, hi;
  };
  for (const Case& c : {Case{VoxelType::UInt8, 0, 255}, Case{VoxelType::Int16, -32768, 32767},
                        Case{VoxelType::UInt16, 0, 65535}, Case{VoxelType::Float32, -3, 5}}) {
    Volume v(Dims{9, 8, 7}, c.type);
    for (std::int64_t k = 0; k < 7; ++k)
      for (std::int64_t j = 0; j < 8; ++j)
        for (std::int64_t i = 0; i < 9; ++i) {
          const double x = (i + j + k) % 3 == 0 ? c.lo
                           : (i * j + k) % 2    ? c.hi
                                                : 0.5 * (c.lo + c.hi);
          dispatchVoxelType(c.type, [&](auto* tag) {
            using T = std::remove_pointer_t<decltype(tag)>;
            v.as<T>()[i + 9 * (j + 8 * k)] = static_cast<T>(x);
          });
        }
    v.finalize();
    const std::string name = voxelTypeName(c.type);
    const TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
    const double span = v.maxValue() - v.minValue();
    const TfTables narrow =
        buildTfTables(tf, 1.0, v.minValue() + 0.25 * span, v.maxValue() - 0.25 * span);
    MarchParams q;
    bindTables(q, narrow, stepTable(narrow, 0.35), v);
    EXPECT_FALSE(q.tuning.entriesCover) << name << ": tables narrower than the data";
    const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
    const std::vector<MarchStep> step = stepTable(tables, 0.35);
    for (int lighting : {0, 2}) {
      MarchParams p;
      p.vol = marchVolumeOf(v);
      bindTables(p, tables, step, v);
      EXPECT_EQ(p.tuning.entriesCover, c.type != VoxelType::Float32) << name;
      p.dt = 0.35f;
      p.termination = 2.0f;  // (every sample of every job)
      p.lighting = static_cast<LightingMode>(lighting);
      std::mt19937 rng(31 + lighting);
      std::uniform_real_distribution<float> u01(0, 1);
      MarchRays rays{};
      MarchJob jobs[kPacketRays];
      for (int r = 0; r < kPacketRays; ++r) {
        const glm::vec3 d =
            glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f));
        for (int a = 0; a < 3; ++a) {
          const float n = float(v.dims()[a] - 1);
          // A third of the rays start on a face, a third outside, a third inside.
          rays.o[a][r] = r % 3 == 0   ? (a == r % 9 / 3 ? 0.0f : u01(rng) * n)
                         : r % 3 == 1 ? -2.0f + (n + 4.0f) * u01(rng)
                                      : u01(rng) * n;
          rays.dir[a][r] = d[a];
          rays.w[a][r] = d[a];
        }
        rays.len[r] = 1 + 15 * u01(rng);
        rays.jitter[r] = u01(rng);
        jobs[r] = {r, 0, firstSampleAtOrAfter(rays.len[r], rays.jitter[r], p.dt)};
      }
      for (std::int64_t target : simdTargets()) {
        forceSimdTarget(target);
        MarchRays open = rays, clamped = rays;
        std::uint64_t no = 0, nc = 0;
        marchSimd()(p, open, jobs, kPacketRays, &no);
        MarchParams withClamps = p;
        withClamps.tuning.entriesCover = false;
        marchSimd()(withClamps, clamped, jobs, kPacketRays, &nc);
        const std::string what =
            simdTargetName() + " " + name + " light " + std::to_string(lighting);
        EXPECT_EQ(no, nc) << what;
        expectSameRaysBitForBit(open, clamped, kPacketRays, what);
      }
      forceSimdTarget(0);
    }
  }
}

// The SIMD kernel skips its position clamps only for vectors whose every lane stays strictly
// inside [0, n - 1) until the next refill. Rays along each axis, both ways, with and without
// pre-integration, against the scalar twin: samples exactly on the near and far faces (q = 0,
// q = n - 1: at the far face the last cell with f = 1, its gradient included), the fetch a
// pass ahead exactly on the far face (len = n - 1), and rays wholly inside (the clamp-free
// path).
TEST(MarchKernels, SamplesOnTheVolumesFacesMatchTheScalarTwinForEveryTarget) {
  const Volume v = generateVolume(ProceduralKind::Turbulence, {20, 17, 15}, VoxelType::UInt8, 5);
  TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
  const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
  const std::vector<MarchStep> step = stepTable(tables, 0.5);
  enum class Case { FacesThenBeyond, AheadOnTheFace, Inside };
  for (bool pre : {false, true})
    for (Case c : {Case::FacesThenBeyond, Case::AheadOnTheFace, Case::Inside}) {
      MarchParams p;
      p.vol = marchVolumeOf(v);
      bindTables(p, tables, step, v);
      p.dt = 0.5f;
      p.termination = 2.0f;  // no early termination: every sample up to the face counts
      p.lighting = LightingMode::Phong;
      p.preIntegration = pre;
      for (int axis = 0; axis < 3; ++axis)
        for (int dir : {1, -1}) {
          const float n1 = float(v.dims()[axis] - 1);
          MarchRays rays{};
          MarchJob jobs[kPacketRays];
          for (int r = 0; r < kPacketRays; ++r) {
            for (int a = 0; a < 3; ++a) {
              // Other axes spread over the cells and their faces at integers (strictly inside
              // for the Inside case).
              const float m = float(v.dims()[a] - 1), frac = float((r * (a + 3)) % 17) / 16.0f;
              const float across = c == Case::Inside ? 0.25f + (m - 0.5f) * frac : m * frac;
              const float start = c == Case::Inside ? 0.5f * n1 : (dir > 0 ? 0.0f : n1);
              rays.o[a][r] = a == axis ? start : across;
              rays.dir[a][r] = a == axis ? float(dir) : 0.0f;
              rays.w[a][r] = rays.dir[a][r];
            }
            // Samples at tau = k / 2: sample 2 (n - 1) lies on the far face, inside [0, len)
            // when len = n - 1 + 1/4; with len = n - 1 it is the fetch a pass ahead of the last.
            rays.jitter[r] = 0.0f;
            if (c == Case::Inside) {
              rays.len[r] = 2.0f;
              jobs[r] = {r, r % 3, 4};
            } else if (c == Case::FacesThenBeyond) {
              rays.len[r] = n1 + 0.25f;
              jobs[r] = {r, r % 3, int(2 * n1) + 1};
            } else {
              rays.len[r] = n1;
              jobs[r] = {r, r % 3, int(2 * n1)};
            }
          }
          expectSimdMatchesScalar(p, rays, jobs,
                                  "case " + std::to_string(int(c)) + " pre " + std::to_string(pre) +
                                      " axis " + std::to_string(axis) + " dir " +
                                      std::to_string(dir));
        }
    }
}

TEST(MarchKernels, SimdKernelsTakeVolumesOfAnySizeWithAnXSizeOfTwoOrMore) {
  // (A view only: no voxels are needed to ask.)
  auto view = [](std::int32_t nx, std::int32_t ny, std::int32_t nz, VoxelType t) {
    MarchVolume v;
    v.type = t;
    v.n[0] = nx;
    v.n[1] = ny;
    v.n[2] = nz;
    return v;
  };
  EXPECT_TRUE(simdSupports(view(2, 1, 1, VoxelType::UInt8)));
  EXPECT_FALSE(simdSupports(view(1, 64, 64, VoxelType::UInt8)));
  EXPECT_TRUE(simdSupports(view(1024, 1024, 1023, VoxelType::UInt16)));  // 2 GiB - 2 MiB
  EXPECT_TRUE(simdSupports(view(1024, 1024, 1024, VoxelType::UInt16)));  // 2 GiB
  EXPECT_TRUE(simdSupports(view(2048, 2048, 1920, VoxelType::UInt8)));   // 7.5 GiB
  EXPECT_TRUE(simdSupports(view(4096, 4096, 512, VoxelType::Float32)));  // 32 GiB
}

}  // namespace
}  // namespace voxplore
