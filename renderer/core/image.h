// Image: premultiplied linear RGBA in float (docs/rendering-model.md, section 3), and the error
// metrics of section 7.
#pragma once

#include <cstdint>
#include <glm/vec4.hpp>
#include <string>
#include <vector>

namespace voxplore {

/// Premultiplied linear RGBA, row-major, py = 0 at the top.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<glm::vec4> pixels;

  Image() = default;
  Image(int w, int h)
      : width(w), height(h), pixels(static_cast<std::size_t>(w) * h, glm::vec4(0)) {}
  glm::vec4& at(int x, int y) { return pixels[static_cast<std::size_t>(y) * width + x]; }
  const glm::vec4& at(int x, int y) const {
    return pixels[static_cast<std::size_t>(y) * width + x];
  }
};

/// docs/rendering-model.md, section 7: RMSE over all channels and pixels, PSNR = 20 log10(1/RMSE),
/// max abs.
struct ImageError {
  double rmse = 0.0;
  double psnr = 0.0;  ///< +infinity for identical images
  double maxAbs = 0.0;
};

/// Compares two images of the same size; throws Error when the sizes differ.
ImageError compareImages(const Image& a, const Image& b);

}  // namespace voxplore
