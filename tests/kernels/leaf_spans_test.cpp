// Leaf spans, the SIMD version against the scalar twin bit for bit on every target, and the
// lattice's first sample at or after a time.
#include "kernels/leaf_spans.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <limits>
#include <random>

#include "kernels/dispatch.h"

namespace voxplore {
namespace {

bool hits(const LeafSpans& s, int r) {
  return (s.hitBits >> r) & 1;
}

// Traversal's box test and lattice indices, SIMD against the scalar twin, bit for bit: rays in
// every direction (axis-parallel with +0 and -0 components among them), boxes with outer faces
// at +-inf, rays starting on planes, spans trimmed to blocks by one mask or each ray's own;
// ks / ke must be the first samples at or after tn / tf.
TEST(MarchKernels, LeafSpansMatchTheScalarTwinBitForBitForEveryTarget) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<float> u01(0, 1);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::int64_t cutSamples = 0, keptSamples = 0, raysDropped = 0;
  for (int trial = 0; trial < 300; ++trial) {
    MarchRays rays{};
    alignas(64) float inv[3][kPacketRays] = {};
    const int count = 1 + int(u01(rng) * (kPacketRays - 1));
    for (int r = 0; r < count; ++r) {
      glm::vec3 d = glm::normalize(glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f));
      const int flat = int(u01(rng) * 6);  // some rays parallel to an axis, signed zeros too
      if (flat < 3) d[flat] = (r % 2) ? -0.0f : 0.0f;
      for (int a = 0; a < 3; ++a) {
        rays.o[a][r] = std::floor(u01(rng) * 40.0f) * (u01(rng) < 0.3f ? 1.0f : u01(rng));
        rays.dir[a][r] = d[a] * (0.5f + u01(rng));
        inv[a][r] = 1.0f / rays.dir[a][r];
      }
      rays.len[r] = 1 + u01(rng) * 60;
      rays.jitter[r] = u01(rng) < 0.2f ? 0.0f : u01(rng);
    }
    float lo[3], hi[3];
    // Two trials in three trim to a random occupancy of blocks of 2 cells over the whole box.
    LeafOccupancy occupancy{};
    const LeafOccupancy* occ = trial % 3 == 0 ? nullptr : &occupancy;
    occupancy.size = 2.0f;
    for (int a = 0; a < 3; ++a) {
      const float b = std::floor(u01(rng) * 5) * 8;
      lo[a] = u01(rng) < 0.2f ? -kInf : b;
      hi[a] = u01(rng) < 0.2f ? kInf : b + 8;
      if (occ) {
        occupancy.origin[a] = b;
        occupancy.blocks[a] = 1 + int(u01(rng) * 4);
        lo[a] = b;
        hi[a] = b + float(occupancy.blocks[a]) * occupancy.size;
      }
    }
    auto randomMask = [&] {
      std::uint64_t mask = 0;
      for (int z = 0; z < occupancy.blocks[2]; ++z)
        for (int y = 0; y < occupancy.blocks[1]; ++y)
          for (int x = 0; x < occupancy.blocks[0]; ++x)
            if (u01(rng) < 0.35f) mask |= std::uint64_t{1} << (x + 4 * y + 16 * z);
      return mask;
    };
    occupancy.mask = randomMask();
    // One trial in three gives each ray its own mask (what MIP and MinIP rays can gain from).
    alignas(64) std::uint32_t rayMask[2][kPacketRays] = {};
    if (trial % 3 == 2) {
      for (int r = 0; r < kPacketRays; ++r) {
        const std::uint64_t m = randomMask();
        rayMask[0][r] = static_cast<std::uint32_t>(m);
        rayMask[1][r] = static_cast<std::uint32_t>(m >> 32);
      }
      occupancy.rayMask = rayMask;
    }
    const float dt = 0.05f + u01(rng) * 2;
    LeafSpans expected;
    // Every ray, then a random subset (rays left out need no answer; whole vectors are skipped).
    const std::uint64_t all = ~std::uint64_t{0};
    std::uint64_t some = 0;
    for (int r = 0; r < kPacketRays; ++r)
      if (u01(rng) < (trial % 2 ? 0.7f : 0.1f)) some |= std::uint64_t{1} << r;
    leafSpansScalar(rays, inv, count, all, lo, hi, occ, dt, true, &expected);
    for (int r = count; r < kPacketRays; ++r) ASSERT_FALSE(hits(expected, r)) << "ray " << r;
    LeafSpans subset;
    leafSpansScalar(rays, inv, count, some, lo, hi, occ, dt, true, &subset);
    if (occ) {
      // Trimmed spans lie inside the box's, and no sample cut off lies inside an occupied
      // block by more than rounding (1e-3 of a cell).
      LeafSpans box;
      leafSpansScalar(rays, inv, count, all, lo, hi, nullptr, dt, true, &box);
      for (int r = 0; r < count; ++r) {
        if (!hits(box, r)) {
          ASSERT_FALSE(hits(expected, r));
          continue;
        }
        const bool kept = hits(expected, r);
        if (kept) {
          ASSERT_GE(expected.tn[r], box.tn[r]);
          ASSERT_LE(expected.tf[r], box.tf[r]);
        } else {
          ++raysDropped;
        }
        for (std::int32_t k = box.ks[r]; k < box.ke[r]; ++k) {
          if (kept && k >= expected.ks[r] && k < expected.ke[r]) {
            ++keptSamples;
            continue;
          }
          ++cutSamples;
          const double tau = sampleTau(k, rays.jitter[r], dt);
          double q[3];
          for (int a = 0; a < 3; ++a) q[a] = double(rays.o[a][r]) + tau * double(rays.dir[a][r]);
          for (std::uint64_t m = occupancy.maskOf(r); m; m &= m - 1) {
            const int bit = std::countr_zero(m);
            const int c[3] = {bit & 3, (bit >> 2) & 3, bit >> 4};
            bool inside = true;
            for (int a = 0; a < 3; ++a) {
              const double b0 = occupancy.origin[a] + c[a] * occupancy.size;
              inside = inside && q[a] > b0 + 1e-3 && q[a] < b0 + occupancy.size - 1e-3;
            }
            ASSERT_FALSE(inside) << "trial " << trial << " ray " << r << " sample " << k
                                 << " cut inside block " << c[0] << "," << c[1] << "," << c[2];
          }
        }
      }
    }
    ASSERT_EQ(subset.hitBits, expected.hitBits & some);
    for (int r = 0; r < count; ++r) {
      if (!hits(expected, r)) continue;
      for (const auto& [tau, k] :
           {std::pair{expected.tn[r], expected.ks[r]}, std::pair{expected.tf[r], expected.ke[r]}}) {
        EXPECT_GE(sampleTau(k, rays.jitter[r], dt), tau);
        if (k > 0) {
          EXPECT_LT(sampleTau(k - 1, rays.jitter[r], dt), tau);
        }
      }
    }
    // The box of the wanted hits' segments (a prefetch hint: to within rounding).
    auto expectBox = [&](const LeafSpans& s, std::uint64_t want, const std::string& what) {
      for (int a = 0; a < 3; ++a) {
        double bLo = kInf, bHi = -kInf;
        for (int r = 0; r < count; ++r)
          if (((want >> r) & 1) && hits(expected, r))
            for (const float t : {expected.tn[r], expected.tf[r]}) {
              const double q = double(rays.o[a][r]) + double(t) * double(rays.dir[a][r]);
              bLo = std::min(bLo, q);
              bHi = std::max(bHi, q);
            }
        if (bLo > bHi) {
          EXPECT_GT(s.boxLo[a], s.boxHi[a]) << what << " axis " << a;
          continue;
        }
        const double tol = 1e-5 * (1.0 + std::abs(bLo) + std::abs(bHi));
        EXPECT_NEAR(s.boxLo[a], bLo, tol) << what << " axis " << a;
        EXPECT_NEAR(s.boxHi[a], bHi, tol) << what << " axis " << a;
      }
    };
    expectBox(expected, all, "scalar");
    expectBox(subset, some, "scalar, some rays");
    for (std::int64_t target : simdTargets()) {
      forceSimdTarget(target);
      for (bool samples : {true, false}) {
        LeafSpans got, gotSome;
        leafSpansSimd()(rays, inv, count, all, lo, hi, occ, dt, samples, &got);
        leafSpansSimd()(rays, inv, count, some, lo, hi, occ, dt, samples, &gotSome);
        if (samples) {
          expectBox(got, all, simdTargetName());
          expectBox(gotSome, some, simdTargetName() + ", some rays");
        }
        ASSERT_EQ(got.hitBits, expected.hitBits) << simdTargetName() << " count " << count;
        ASSERT_EQ(gotSome.hitBits, expected.hitBits & some)
            << simdTargetName() << " count " << count;
        for (int r = 0; r < count; ++r) {
          if ((some >> r) & 1) {
            ASSERT_EQ(hits(gotSome, r), hits(expected, r)) << simdTargetName() << " ray " << r;
            if (hits(expected, r) && samples) {
              EXPECT_EQ(gotSome.ks[r], expected.ks[r]) << simdTargetName() << " ray " << r;
              EXPECT_EQ(gotSome.ke[r], expected.ke[r]) << simdTargetName() << " ray " << r;
            }
          }
          ASSERT_EQ(hits(got, r), hits(expected, r)) << simdTargetName() << " ray " << r;
          if (!hits(expected, r)) continue;
          EXPECT_EQ(std::memcmp(&got.tn[r], &expected.tn[r], 4), 0) << simdTargetName();
          EXPECT_EQ(std::memcmp(&got.tf[r], &expected.tf[r], 4), 0) << simdTargetName();
          if (samples) {
            EXPECT_EQ(got.ks[r], expected.ks[r]) << simdTargetName() << " ray " << r;
            EXPECT_EQ(got.ke[r], expected.ke[r]) << simdTargetName() << " ray " << r;
          }
        }
      }
    }
    forceSimdTarget(0);
  }
  EXPECT_GT(cutSamples, keptSamples / 10) << "the occupancy trimmed too little to be tested";
  EXPECT_GT(raysDropped, 0) << "no ray crossed only empty blocks";
  // Entry times on a lattice sample and one ulp either side, where the estimate of the first
  // sample is off by one and must be corrected.
  for (int trial = 0; trial < 100; ++trial) {
    MarchRays rays{};
    alignas(64) float inv[3][kPacketRays] = {};
    const float dt = 0.01f + u01(rng) * 3;
    for (int r = 0; r < kPacketRays; ++r) {
      rays.jitter[r] = r % 4 == 0 ? 0.0f : u01(rng);
      float tau = sampleTau(int(u01(rng) * 100000), rays.jitter[r], dt);
      if (r % 3 == 1) tau = std::nextafter(tau, 0.0f);
      if (r % 3 == 2) tau = std::nextafter(tau, kInf);
      rays.o[0][r] = -tau;  // (0 - o) * 1 = tau exactly
      rays.dir[0][r] = 1;
      inv[0][r] = 1;
      inv[1][r] = inv[2][r] = kInf;
      rays.len[r] = std::nextafter(tau * 2 + 1, kInf);
    }
    const float lo[3] = {0, -kInf, -kInf}, hi[3] = {kInf, kInf, kInf};
    LeafSpans expected;
    leafSpansScalar(rays, inv, kPacketRays, ~std::uint64_t{0}, lo, hi, nullptr, dt, true,
                    &expected);
    for (int r = 0; r < kPacketRays; ++r) {
      ASSERT_TRUE(hits(expected, r));
      ASSERT_EQ(expected.tn[r], -rays.o[0][r]);
      const std::int32_t k = expected.ks[r];
      EXPECT_GE(sampleTau(k, rays.jitter[r], dt), expected.tn[r]);
      if (k > 0) {
        EXPECT_LT(sampleTau(k - 1, rays.jitter[r], dt), expected.tn[r]);
      }
    }
    for (std::int64_t target : simdTargets()) {
      forceSimdTarget(target);
      LeafSpans got;
      leafSpansSimd()(rays, inv, kPacketRays, ~std::uint64_t{0}, lo, hi, nullptr, dt, true, &got);
      ASSERT_EQ(got.hitBits, ~std::uint64_t{0}) << simdTargetName();  // every ray of a full packet
      for (int r = 0; r < kPacketRays; ++r) {
        EXPECT_EQ(got.ks[r], expected.ks[r])
            << simdTargetName() << " tau " << expected.tn[r] << " dt " << dt;
        EXPECT_EQ(got.ke[r], expected.ke[r]) << simdTargetName();
      }
    }
    forceSimdTarget(0);
  }
}

}  // namespace
}  // namespace voxplore
