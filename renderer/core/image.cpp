#include "core/image.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace voxplore {

ImageError compareImages(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    fail("images differ in size: ", a.width, "x", a.height, " and ", b.width, "x", b.height);
  double sum = 0.0, maxAbs = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    for (int c = 0; c < 4; ++c) {
      const double d = double(a.pixels[i][c]) - double(b.pixels[i][c]);
      sum += d * d;
      maxAbs = std::max(maxAbs, std::abs(d));
    }
  }
  ImageError e;
  const double n = 4.0 * double(a.pixels.size());
  e.rmse = n > 0 ? std::sqrt(sum / n) : 0.0;
  e.psnr = e.rmse > 0 ? 20.0 * std::log10(1.0 / e.rmse) : std::numeric_limits<double>::infinity();
  e.maxAbs = maxAbs;
  return e;
}

}  // namespace voxplore
