#include "legend.h"

#include <QFontMetricsF>
#include <algorithm>
#include <cmath>

namespace voxplore::widgets {

std::vector<double> legendTicks(double low, double high) {
  if (!(high > low) || !std::isfinite(low) || !std::isfinite(high)) return {low};
  const double span = high - low;
  const double p10 = std::pow(10.0, std::floor(std::log10(span)));
  // Steps from large to small: the first giving three to five ticks.
  std::vector<double> ticks;
  for (double m : {10.0, 5.0, 2.5, 2.0, 1.0, 0.5, 0.25, 0.2, 0.1}) {
    const double step = m * p10;
    ticks.clear();
    for (double v = std::ceil(low / step - 1e-9) * step; v <= high + 1e-9 * span; v += step)
      ticks.push_back(std::abs(v) < 1e-12 * span ? 0.0 : v);
    if (ticks.size() >= 3 && ticks.size() <= 5) return ticks;
  }
  return {low, 0.5 * (low + high), high};
}

QRect legendRect(QSize size, double scale) {
  const int w = int(std::lround(78 * scale));
  const int h =
      std::min(int(std::lround(170 * scale)), std::max(40, size.height() - int(90 * scale)));
  return QRect(size.width() - w - int(8 * scale), int(34 * scale), w, h);
}

void drawLegend(QPainter& p, const QRect& rect, const LegendData& legend, double scale) {
  p.save();
  p.setRenderHint(QPainter::Antialiasing);
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(0, 0, 0, 110));
  p.drawRoundedRect(rect, 4 * scale, 4 * scale);
  const double margin = 8 * scale;
  const QRectF bar(rect.right() - margin - 14 * scale, rect.top() + margin, 14 * scale,
                   rect.height() - 2 * margin);
  // The bar, top = high: each row the colour at its value with its opacity, over a checkerboard.
  const int rows = std::max(1, int(std::lround(bar.height())));
  const double cell = 4 * scale;
  for (int i = 0; i < rows; ++i) {
    const double t = (i + 0.5) / rows;
    const double v = legend.high + (legend.low - legend.high) * t;
    const glm::dvec3 c = legend.tf.colorAt(v);
    const double a = std::clamp(legend.tf.opacityAt(v), 0.0, 1.0);
    const double y = bar.top() + bar.height() * i / rows, h = bar.height() / rows;
    for (int k = 0; k * cell < bar.width(); ++k) {
      const int checker = ((int(i * h / cell) + k) & 1) ? 70 : 130;
      const auto mix = [&](double ch) {
        return int(std::lround(255 * (a * ch + (1 - a) * checker / 255.0)));
      };
      const double x = bar.left() + k * cell;
      p.fillRect(QRectF(x, y, std::min(cell, bar.right() - x), h + 0.5),
                 QColor(mix(std::clamp(c.r, 0.0, 1.0)), mix(std::clamp(c.g, 0.0, 1.0)),
                        mix(std::clamp(c.b, 0.0, 1.0))));
    }
  }
  p.setBrush(Qt::NoBrush);
  p.setPen(QPen(QColor(230, 230, 230), std::max(1.0, scale)));
  p.drawRect(bar);
  // Ticks and their values, left of the bar.
  QFont font = p.font();
  font.setPixelSize(std::max(8, int(std::lround(11 * scale))));
  p.setFont(font);
  const QFontMetricsF fm(font);
  for (double v : legendTicks(legend.low, legend.high)) {
    const double t =
        legend.high > legend.low ? (legend.high - v) / (legend.high - legend.low) : 0.5;
    const double y = bar.top() + t * bar.height();
    p.drawLine(QPointF(bar.left() - 4 * scale, y), QPointF(bar.left(), y));
    const QString label = QString::number(v, 'g', 4);
    const QRectF box(rect.left() + 2 * scale, y - fm.height() / 2,
                     bar.left() - rect.left() - 8 * scale, fm.height());
    p.drawText(box, Qt::AlignRight | Qt::AlignVCenter, label);
  }
  p.restore();
}

QImage legendImage(QSize size, const LegendData& legend, double scale) {
  const QRect r = legendRect(size, scale);
  QImage image(r.size(), QImage::Format_ARGB32_Premultiplied);
  image.fill(Qt::transparent);
  QPainter p(&image);
  drawLegend(p, QRect(QPoint(0, 0), r.size()), legend, scale);
  return image;
}

}  // namespace voxplore::widgets
