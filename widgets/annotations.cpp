#include "annotations.h"

#include <QFontMetricsF>
#include <QObject>
#include <QPainter>
#include <algorithm>

namespace voxplore::widgets {

QColor axisColor(int axis) {
  static const QColor kColors[3] = {QColor(230, 70, 70), QColor(80, 200, 80), QColor(90, 130, 255)};
  return kColors[std::clamp(axis, 0, 2)];
}

QColor rulerColor() {
  return QColor(255, 80, 255);
}

QString lengthText(double length, const QString& unit) {
  const QString u = unit.isEmpty() ? QObject::tr("units") : unit;
  const QString n = length >= 1000 ? QString::number(length, 'f', 0)
                                   : QString::number(length, 'g', length >= 1 ? 4 : 3);
  return QStringLiteral("%1 %2").arg(n, u);
}

void drawRuler(QPainter& p, QPointF a, QPointF b, const QString& label, bool faint) {
  p.save();
  p.setRenderHint(QPainter::Antialiasing);
  QColor c = rulerColor();
  if (faint) c.setAlpha(130);
  p.setPen(QPen(c, faint ? 1.0 : 2.0, faint ? Qt::DashLine : Qt::SolidLine));
  p.drawLine(a, b);
  p.setPen(QPen(c, 1.0));
  p.setBrush(faint ? QBrush(Qt::NoBrush) : QBrush(c));
  for (const QPointF& e : {a, b}) p.drawEllipse(e, 3.0, 3.0);
  if (!label.isEmpty()) {
    // Beside the second end point, on a dark box so it reads over any image.
    const QFontMetricsF fm(p.font());
    const QRectF box(b + QPointF(8, -8 - fm.height()),
                     QSizeF(fm.horizontalAdvance(label) + 8, fm.height() + 2));
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(0, 0, 0, faint ? 90 : 160));
    p.drawRoundedRect(box, 3, 3);
    p.setPen(faint ? QColor(255, 255, 255, 150) : QColor(Qt::white));
    p.drawText(box, Qt::AlignCenter, label);
  }
  p.restore();
}

void drawRulerPoint(QPainter& p, QPointF at) {
  p.save();
  p.setRenderHint(QPainter::Antialiasing);
  p.setPen(QPen(rulerColor(), 2.0));
  p.setBrush(Qt::NoBrush);
  p.drawEllipse(at, 4.0, 4.0);
  p.restore();
}

std::array<glm::dvec3, 4> sliceCorners(const Volume& volume, int axis, std::int64_t index) {
  const glm::dvec3 lo = volume.boxMin(), hi = volume.boxMax();
  const int u = axis == 0 ? 1 : 0, v = axis == 2 ? 1 : 2;
  glm::dvec3 c(0.0);
  c[axis] = volume.origin()[axis] + double(index) * volume.spacing()[axis];
  std::array<glm::dvec3, 4> out{c, c, c, c};
  out[0][u] = lo[u], out[0][v] = lo[v];
  out[1][u] = hi[u], out[1][v] = lo[v];
  out[2][u] = hi[u], out[2][v] = hi[v];
  out[3][u] = lo[u], out[3][v] = hi[v];
  return out;
}

}  // namespace voxplore::widgets
