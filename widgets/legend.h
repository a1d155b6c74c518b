// The colour legend of the transfer function: a vertical bar of its colour with its opacity (over
// a checkerboard, so low opacity shows as such) with a few round value ticks in data units. The
// render view draws it in its overlay; screenshot export composites the same drawing into the
// exported image.
#pragma once

#include <QImage>
#include <QPainter>
#include <QRect>
#include <vector>

#include "core/transfer_function.h"

namespace voxplore::widgets {

/// What the legend shows: the transfer function over the data range [low, high].
struct LegendData {
  TransferFunction tf;
  double low = 0.0, high = 1.0;
};

/// Round values in [low, high] for the ticks, three to five where the range allows (one when
/// low == high).
std::vector<double> legendTicks(double low, double high);

/// The legend's rectangle (panel, labels included) in a canvas of `size`, at the right edge
/// below the overlay's first line; `scale` multiplies its size (1 in the view).
QRect legendRect(QSize size, double scale = 1.0);

/// Draws the legend into `rect` (from legendRect).
void drawLegend(QPainter& p, const QRect& rect, const LegendData& legend, double scale = 1.0);

/// The legend alone, premultiplied ARGB over transparency, as big as legendRect(size, scale).
QImage legendImage(QSize size, const LegendData& legend, double scale = 1.0);

}  // namespace voxplore::widgets
