#include "core/volume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <type_traits>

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

/// A small deterministic random sequence (31-bit draws).
struct Lcg {
  std::uint64_t seed;
  std::uint64_t operator()() {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return seed >> 33;
  }
};

/// Voxel i of v (x fastest), in double.
double voxel(const Volume& v, std::int64_t i) {
  const Dims& d = v.dims();
  return v.at(i % d[0], (i / d[0]) % d[1], i / (d[0] * d[1]));
}

/// finalize's range of volume `v`, voxel by voxel in double (the definition its scan must
/// reproduce): NaN, infinities and missing values left out and counted, floats clamped to
/// +-2^125.
struct ExpectedRange {
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  std::int64_t leftOut = 0;
};
ExpectedRange expectedRange(const Volume& v, const MissingValues& missing) {
  ExpectedRange r;
  for (std::int64_t i = 0; i < v.voxelCount(); ++i) {
    double x = voxel(v, i);
    if (!std::isfinite(x) || (v.type() != VoxelType::Float32 && missing.contains(x))) {
      ++r.leftOut;
      continue;
    }
    x = std::clamp(x, -kMaxFloatVoxel, kMaxFloatVoxel);
    r.lo = std::min(r.lo, x);
    r.hi = std::max(r.hi, x);
  }
  return r;
}

// The range scan runs in chunks, each with the voxels' own comparisons where that gives the
// same range: every type, extremes and odd values in some chunks and not in others.
TEST(Volume, FinalizeRangeIsTheVoxelByVoxelRangeForEveryTypeAndOddValue) {
  const Dims dims{97, 61, 53};  // 313541 voxels: several chunks, the last one partial
  Lcg next{12345};
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    for (int variant = 0; variant < 4; ++variant) {
      SCOPED_TRACE(std::string(voxelTypeName(type)) + " variant " + std::to_string(variant));
      Volume v(dims, type);
      const std::int64_t n = v.voxelCount();
      dispatchVoxelType(type, [&](auto* tag) {
        using T = std::remove_pointer_t<decltype(tag)>;
        T* p = v.as<T>();
        for (std::int64_t i = 0; i < n; ++i) {
          if constexpr (std::is_floating_point_v<T>)
            p[i] = static_cast<T>((double(next() % 2000001) - 1000000.0) * 0.37);
          else
            p[i] = static_cast<T>(std::numeric_limits<T>::min() / 2 +
                                  T(next() % (std::numeric_limits<T>::max() / 2 + 1)));
        }
        if (variant == 1) {  // the type's extremes, far apart in the chunks
          p[n / 3] = std::numeric_limits<T>::lowest();
          p[n - 1] = std::numeric_limits<T>::max();
        }
        if constexpr (std::is_floating_point_v<T>) {
          if (variant == 2) {  // a NaN, and infinities in other chunks
            p[70000] = std::numeric_limits<T>::quiet_NaN();
            p[250000] = std::numeric_limits<T>::infinity();
            p[n - 2] = -std::numeric_limits<T>::infinity();
          }
          if (variant == 3) {  // beyond 2^125: clamped into it
            p[200000] = 3e38f;
            p[5] = -1e38f;
          }
        }
      });
      MissingValues missing;
      if (type != VoxelType::Float32 && variant >= 2) {
        missing.values = {v.at(10, 0, 0)};
        if (variant == 3) missing.validMax = v.at(11, 0, 0);
      }
      const ExpectedRange want = expectedRange(v, missing);
      v.finalize(missing);
      EXPECT_EQ(v.minValue(), want.lo);
      EXPECT_EQ(v.maxValue(), want.hi);
      EXPECT_EQ(v.nonFiniteCount(), want.leftOut);
    }
  }
}

// Integer volumes are counted per value, then binned: the same counts as binning each voxel,
// over the whole range or a part of it (values outside go to the end bins).
TEST(Volume, HistogramBinsEveryVoxelAsItsValueSaysForEveryType) {
  Lcg next{99};
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    SCOPED_TRACE(voxelTypeName(type));
    Volume v({53, 41, 37}, type);
    dispatchVoxelType(type, [&](auto* tag) {
      using T = std::remove_pointer_t<decltype(tag)>;
      T* p = v.as<T>();
      for (std::int64_t i = 0; i < v.voxelCount(); ++i) {
        if constexpr (std::is_floating_point_v<T>)
          p[i] = static_cast<T>(double(next() % 100000) / 7.0 - 5000.0);
        else
          p[i] = static_cast<T>(std::numeric_limits<T>::min() +
                                T(next() % (std::uint64_t(std::numeric_limits<T>::max()) -
                                            std::numeric_limits<T>::min() + 1)));
      }
      p[7] = std::numeric_limits<T>::lowest();
      p[8] = std::numeric_limits<T>::max();
    });
    v.finalize();
    const double span = v.maxValue() - v.minValue();
    for (const auto& [bins, lo, hi] : std::vector<std::tuple<int, double, double>>{
             {256, v.minValue(), v.maxValue()},
             {100, v.minValue(), v.maxValue()},
             {37, v.minValue() + 0.3 * span, v.minValue() + 0.6 * span},
             {1, v.minValue(), v.maxValue()}}) {
      const Histogram h = v.histogram(bins, lo, hi);
      std::vector<std::uint64_t> want(std::size_t(bins), 0);
      const double scale = hi > lo ? bins / (hi - lo) : 0.0;
      for (std::int64_t i = 0; i < v.voxelCount(); ++i) {
        const double x = voxel(v, i);
        ++want[std::size_t(std::clamp((x - lo) * scale, 0.0, double(bins - 1)))];
      }
      EXPECT_EQ(h.counts, want) << bins << " bins over " << lo << " to " << hi;
    }
  }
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
