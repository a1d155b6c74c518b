#include "core/volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "test_util.h"

namespace voxplore {
namespace {

TEST(Volume, StorageIsAlignedZeroedAndPadded) {
  Volume v({3, 5, 7}, VoxelType::UInt16);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % 64, 0u);
  EXPECT_EQ(v.bytes(), 3u * 5 * 7 * 2);
  for (std::size_t i = 0; i < v.bytes() + Volume::kPaddingBytes; ++i) ASSERT_EQ(v.data()[i], 0);
}

TEST(Volume, BoxSpansVoxelCentres) {
  Volume v({4, 3, 1}, VoxelType::UInt8, {0.5, 2, 3}, {1, 2, 3});
  EXPECT_EQ(v.boxMin(), glm::dvec3(1, 2, 3));
  EXPECT_EQ(v.boxMax(), glm::dvec3(2.5, 6, 3));
}

TEST(Volume, FinalizeReplacesNonFiniteBySmallestFiniteAndCounts) {
  Volume v({4, 1, 1}, VoxelType::Float32);
  float* p = v.as<float>();
  p[0] = 3;
  p[1] = std::numeric_limits<float>::quiet_NaN();
  p[2] = -2;
  p[3] = std::numeric_limits<float>::infinity();
  v.finalize();
  EXPECT_EQ(v.nonFiniteCount(), 2);
  EXPECT_EQ(v.minValue(), -2);
  EXPECT_EQ(v.maxValue(), 3);
  EXPECT_EQ(p[1], -2);
  EXPECT_EQ(p[3], -2);
  EXPECT_FALSE(v.notes().empty());
}

TEST(Volume, HistogramCountsEveryVoxel) {
  const Volume v = test::makeVolume({50, 40, 30}, [](int i, int, int) { return i; });
  const Histogram h = v.histogram(10);
  std::uint64_t total = 0;
  for (auto c : h.counts) total += c;
  EXPECT_EQ(total, 50u * 40 * 30);
  EXPECT_EQ(h.counts.front(), 5u * 40 * 30);
  EXPECT_EQ(h.counts.back(), 5u * 40 * 30);
  EXPECT_THROW(v.histogram(0), Error);
}

TEST(Volume, OverflowingDimsAreRefusedBeforeAllocating) {
  test::expectErrorContaining(
      [] {
        checkedVolumeBytes({1 << 30, 1 << 30, 1 << 30}, 4, "x.raw");
      },
      {"x.raw", "overflow"});
  test::expectErrorContaining(
      [] {
        checkedVolumeBytes({4, -1, 3}, 1, "x.raw");
      },
      {"size[1] = -1", "must be > 0"});
  EXPECT_THROW(Volume({0, 1, 1}, VoxelType::UInt8), Error);
}

TEST(Volume, SpacingMustBeFiniteAndPositive) {
  Volume v({2, 2, 2}, VoxelType::UInt8);
  EXPECT_THROW(v.setSpacing({1, 0, 1}), Error);
  EXPECT_THROW(v.setSpacing({1, std::nan(""), 1}), Error);
  EXPECT_THROW(v.setSpacing({-1, 1, 1}), Error);
}

}  // namespace
}  // namespace voxplore
