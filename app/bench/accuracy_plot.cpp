// The accuracy report's plot (writeAccuracyPlot): the one part of the research tools drawn with
// Qt's painter, so only `voxplore bench --accuracy` needs Qt Gui (and makes its own offscreen
// QGuiApplication when it runs).
#include <QBuffer>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "bench/accuracy.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "io/file_util.h"

namespace voxplore::cli {

namespace {
/// QPainter's text needs a QGuiApplication; the command line has none, so one is made here on
/// the offscreen platform.
void ensureGuiApplication() {
  if (QGuiApplication::instance()) return;
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  static int argc = 1;
  static char name[] = "voxplore";
  static char* argv[] = {name, nullptr};
  static QGuiApplication* app = new QGuiApplication(argc, argv);
  (void)app;
}
}  // namespace

void writeAccuracyPlot(const std::vector<AccuracyPoint>& points, const std::string& title,
                       const std::string& path, double referenceRmse) {
  ensureGuiApplication();
  const int W = 1400, H = 900, left = 110, right = 330, top = 70, bottom = 90;
  QImage image(W, H, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter p(&image);
  p.setRenderHint(QPainter::Antialiasing);
  double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
  for (const auto& pt : points) {
    xmin = std::min(xmin, std::max(pt.ms, 1e-3));
    xmax = std::max(xmax, pt.ms);
    ymin = std::min(ymin, std::max(pt.rmse, 1e-7));
    ymax = std::max(ymax, pt.rmse);
  }
  if (referenceRmse > 0) ymin = std::min(ymin, referenceRmse);
  const double lx0 = std::floor(std::log10(xmin / 1.2)), lx1 = std::ceil(std::log10(xmax * 1.2));
  const double ly0 = std::floor(std::log10(ymin / 1.2)), ly1 = std::ceil(std::log10(ymax * 1.2));
  const double pw = W - left - right, ph = H - top - bottom;
  auto X = [&](double ms) {
    return left + pw * (std::log10(std::max(ms, 1e-3)) - lx0) / std::max(lx1 - lx0, 1.0);
  };
  auto Y = [&](double e) {
    return top + ph * (1.0 - (std::log10(std::max(e, 1e-7)) - ly0) / std::max(ly1 - ly0, 1.0));
  };
  // Grid and decade labels (with 2 and 5 in between on the time axis).
  QFont font = p.font();
  font.setPixelSize(16);
  p.setFont(font);
  for (double d = lx0; d <= lx1; ++d)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, d);
      if (std::log10(v) > lx1 + 1e-9) continue;
      p.setPen(QPen(QColor(m == 1 ? 200 : 230, m == 1 ? 200 : 230, m == 1 ? 200 : 230), 1));
      p.drawLine(QPointF(X(v), top), QPointF(X(v), top + ph));
      p.setPen(Qt::black);
      p.drawText(QRectF(X(v) - 40, top + ph + 6, 80, 22), Qt::AlignCenter,
                 QString::number(v, 'g', 6));
    }
  for (double d = ly0; d <= ly1; ++d) {
    const double v = std::pow(10.0, d);
    p.setPen(QPen(QColor(200, 200, 200), 1));
    p.drawLine(QPointF(left, Y(v)), QPointF(left + pw, Y(v)));
    p.setPen(Qt::black);
    p.drawText(QRectF(0, Y(v) - 11, left - 10, 22), Qt::AlignRight | Qt::AlignVCenter,
               QString("1e%1").arg(int(d)));
  }
  p.setPen(QPen(Qt::black, 1.5));
  p.drawRect(QRectF(left, top, pw, ph));
  p.drawText(QRectF(left, H - 50, pw, 30), Qt::AlignCenter,
             "ms per frame (median over the views; progressive: from start to the pass's end)");
  p.save();
  p.translate(28, top + ph / 2);
  p.rotate(-90);
  p.drawText(QRectF(-ph / 2, -14, ph, 28), Qt::AlignCenter, "RMSE against the converged reference");
  p.restore();
  font.setPixelSize(20);
  font.setBold(true);
  p.setFont(font);
  p.drawText(QRectF(left, 15, pw, 40), Qt::AlignCenter, QString::fromStdString(title));
  font.setPixelSize(15);
  font.setBold(false);
  p.setFont(font);

  // One curve per family, in the order the families first appear, points sorted by time.
  const QColor palette[] = {QColor(31, 119, 180),  QColor(255, 127, 14),  QColor(44, 160, 44),
                            QColor(214, 39, 40),   QColor(148, 103, 189), QColor(140, 86, 75),
                            QColor(227, 119, 194), QColor(23, 190, 207)};
  std::vector<std::string> families;
  for (const auto& pt : points)
    if (std::find(families.begin(), families.end(), pt.family) == families.end())
      families.push_back(pt.family);
  for (std::size_t fi = 0; fi < families.size(); ++fi) {
    std::vector<AccuracyPoint> fam;
    for (const auto& pt : points)
      if (pt.family == families[fi]) fam.push_back(pt);
    std::sort(fam.begin(), fam.end(), [](const auto& a, const auto& b) { return a.ms < b.ms; });
    const QColor c = palette[fi % 8];
    QPainterPath curve;
    for (std::size_t i = 0; i < fam.size(); ++i) {
      const QPointF q(X(fam[i].ms), Y(fam[i].rmse));
      if (i == 0)
        curve.moveTo(q);
      else
        curve.lineTo(q);
    }
    p.setPen(QPen(c, 2));
    p.setBrush(Qt::NoBrush);
    p.drawPath(curve);
    p.setBrush(c);
    for (const auto& pt : fam) p.drawEllipse(QPointF(X(pt.ms), Y(pt.rmse)), 4.5, 4.5);
    // Legend.
    const double ly = top + 10 + 26.0 * double(fi);
    p.setPen(QPen(c, 3));
    p.drawLine(QPointF(W - right + 20, ly + 10), QPointF(W - right + 50, ly + 10));
    p.setPen(Qt::black);
    p.drawText(QRectF(W - right + 58, ly, right - 60, 22), Qt::AlignLeft | Qt::AlignVCenter,
               QString::fromStdString(families[fi]));
  }
  // The Pareto front, as a dashed line through its points.
  std::vector<AccuracyPoint> front;
  for (const auto& pt : points)
    if (pt.pareto) front.push_back(pt);
  std::sort(front.begin(), front.end(), [](const auto& a, const auto& b) { return a.ms < b.ms; });
  QPainterPath frontPath;
  for (std::size_t i = 0; i < front.size(); ++i) {
    const QPointF q(X(front[i].ms), Y(front[i].rmse));
    if (i == 0)
      frontPath.moveTo(q);
    else
      frontPath.lineTo(q);
  }
  p.setBrush(Qt::NoBrush);
  p.setPen(QPen(Qt::black, 2.5, Qt::DashLine));
  p.drawPath(frontPath);
  for (const auto& pt : front) p.drawEllipse(QPointF(X(pt.ms), Y(pt.rmse)), 8, 8);
  const double fy = top + 10 + 26.0 * double(families.size()) + 10;
  p.drawLine(QPointF(W - right + 20, fy + 10), QPointF(W - right + 50, fy + 10));
  p.setPen(Qt::black);
  p.drawText(QRectF(W - right + 58, fy, right - 60, 22), Qt::AlignLeft | Qt::AlignVCenter,
             "Pareto front (ringed)");
  // The converged reference's own error (the reference at twice its step against it).
  if (referenceRmse > 0) {
    const double y = Y(referenceRmse);
    p.setPen(QPen(QColor(120, 120, 120), 2, Qt::DotLine));
    p.drawLine(QPointF(left, y), QPointF(left + pw, y));
    p.drawLine(QPointF(W - right + 20, fy + 36), QPointF(W - right + 50, fy + 36));
    p.setPen(Qt::black);
    p.drawText(QRectF(W - right + 58, fy + 26, right - 60, 22), Qt::AlignLeft | Qt::AlignVCenter,
               "reference at 2x its step");
  }
  // The default preset.
  for (const auto& pt : points)
    if (pt.family == "preset" && pt.value == "default") {
      const QPointF q(X(pt.ms), Y(pt.rmse));
      p.setPen(QPen(QColor(200, 0, 0), 3));
      p.drawEllipse(q, 13, 13);
      p.drawText(QRectF(q.x() + 16, q.y() - 30, 460, 22), Qt::AlignLeft | Qt::AlignVCenter,
                 QString("default preset: %1, max abs %2/255")
                     .arg(QString::fromStdString(frontStatus(pt, points)))
                     .arg(pt.maxAbs * 255, 0, 'f', 2));
    }
  p.end();
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!image.save(&buffer, "PNG")) fail(baseName(path), ": cannot encode the plot as PNG");
  writeFileAtomic(path, std::string(bytes.constData(), static_cast<std::size_t>(bytes.size())));
}

}  // namespace voxplore::cli
