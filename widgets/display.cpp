#include "display.h"

#include "io/image_io.h"

namespace voxplore::widgets {

QRgb displayPixel(const glm::vec4& p, const glm::vec4& bg) {
  const float k = 1.0f - p.a;
  return qRgb(int(quantise(p.r + k * bg.r, 255.0f)), int(quantise(p.g + k * bg.g, 255.0f)),
              int(quantise(p.b + k * bg.b, 255.0f)));
}

QImage toQImage(const Image& image, const glm::vec4& background) {
  QImage out(image.width, image.height, QImage::Format_RGB32);
  for (int y = 0; y < image.height; ++y) {
    auto* line = reinterpret_cast<QRgb*>(out.scanLine(y));
    for (int x = 0; x < image.width; ++x) line[x] = displayPixel(image.at(x, y), background);
  }
  return out;
}

}  // namespace voxplore::widgets
