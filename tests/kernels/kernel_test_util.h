// Helpers of the kernel tests: a packet's jobs marched by the scalar twin against the SIMD
// kernel forced to each target, and two kernel runs compared bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <string>

#include "kernels/dispatch.h"
#include "kernels/march.h"

namespace voxplore::test {

/// Marches a packet's jobs with the scalar twin and with the SIMD kernel forced to each target:
/// the same samples and next sample per ray, colour and opacity within 2e-4.
inline void expectSimdMatchesScalar(const MarchParams& p, const MarchRays& rays,
                                    const MarchJob* jobs, const std::string& what) {
  MarchRays expected = rays;
  std::uint64_t ns = 0;
  marchScalar(p, expected, jobs, kPacketRays, &ns);
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    MarchRays got = rays;
    std::uint64_t nv = 0;
    marchSimd()(p, got, jobs, kPacketRays, &nv);
    EXPECT_EQ(nv, ns) << simdTargetName() << " " << what;
    for (int r = 0; r < kPacketRays; ++r) {
      EXPECT_EQ(got.next[r], expected.next[r]) << simdTargetName() << " " << what << " ray " << r;
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(got.rgba[c][r], expected.rgba[c][r], 2e-4)
            << simdTargetName() << " " << what << " ray " << r;
    }
  }
  forceSimdTarget(0);
}

/// Rays 0..count-1 of two kernel runs: the same next sample and RGBA bits.
inline void expectSameRaysBitForBit(const MarchRays& a, const MarchRays& b, int count,
                                    const std::string& what) {
  for (int r = 0; r < count; ++r) {
    EXPECT_EQ(a.next[r], b.next[r]) << what << " ray " << r;
    for (int c = 0; c < 4; ++c)
      EXPECT_EQ(std::bit_cast<std::uint32_t>(a.rgba[c][r]),
                std::bit_cast<std::uint32_t>(b.rgba[c][r]))
          << what << " ray " << r << " channel " << c;
  }
}

/// Marches `jobs` with the kernel option `option` on and off on every SIMD target: the same
/// samples, and the same rays bit for bit. Returns the fewest samples a target marched.
inline std::uint64_t expectOptionKeepsTheBits(MarchParams p, bool MarchTuning::*option,
                                              const MarchRays& rays, const MarchJob* jobs,
                                              int count, const std::string& what) {
  std::uint64_t fewest = ~std::uint64_t{0};
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    MarchRays on = rays, off = rays;
    std::uint64_t nOn = 0, nOff = 0;
    p.tuning.*option = true;
    marchSimd()(p, on, jobs, count, &nOn);
    p.tuning.*option = false;
    marchSimd()(p, off, jobs, count, &nOff);
    const std::string at = simdTargetName() + " " + what;
    EXPECT_EQ(nOn, nOff) << at;
    expectSameRaysBitForBit(on, off, count, at);
    fewest = std::min(fewest, nOn);
  }
  forceSimdTarget(0);
  return fewest;
}

}  // namespace voxplore::test
