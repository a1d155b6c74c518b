#include "core/image.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace voxplore {
namespace {

TEST(ImageError, IdenticalImagesHaveZeroErrorAndInfinitePsnr) {
  Image a(3, 2);
  a.at(1, 1) = {0.5f, 0.25f, 0.0f, 1.0f};
  const ImageError e = compareImages(a, a);
  EXPECT_EQ(e.rmse, 0);
  EXPECT_EQ(e.maxAbs, 0);
  EXPECT_TRUE(std::isinf(e.psnr));
}

TEST(ImageError, MatchesModelSectionSeven) {
  Image a(2, 1), b(2, 1);
  b.at(0, 0) = {0.5f, 0, 0, 0};
  b.at(1, 0) = {0, 0, 0, 0.25f};
  const ImageError e = compareImages(a, b);
  EXPECT_NEAR(e.rmse, std::sqrt((0.25 + 0.0625) / 8), 1e-7);
  EXPECT_NEAR(e.psnr, 20 * std::log10(1 / e.rmse), 1e-9);
  EXPECT_NEAR(e.maxAbs, 0.5, 1e-7);
  EXPECT_THROW(compareImages(a, Image(1, 2)), Error);
}

}  // namespace
}  // namespace voxplore
