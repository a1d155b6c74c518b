// Conversion of rendered images (premultiplied linear RGBA, docs/rendering-model.md, section 3) to
// what the screen and 8-bit files show: composited over the background, linear values rounded to 8
// bits, exactly as writeImage does for PNG, so a screenshot and a headless render have the same
// pixels.
#pragma once

#include <QImage>
#include <glm/vec4.hpp>

#include "core/image.h"

namespace voxplore::widgets {

/// One pixel: 0xffRRGGBB.
QRgb displayPixel(const glm::vec4& premultiplied, const glm::vec4& background);
QImage toQImage(const Image& image, const glm::vec4& background);

}  // namespace voxplore::widgets
