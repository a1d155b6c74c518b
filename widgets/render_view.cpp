#include "render_view.h"

#include <QKeyEvent>
#include <QKeySequence>
#include <QMetaObject>
#include <QMouseEvent>
#include <QPaintEvent>
#include <QPainter>
#include <QWheelEvent>
#include <cmath>
#include <memory>

#include "display.h"

namespace voxplore::widgets {

namespace {
enum class KeyAction { Reset, Fit, Overlay };
struct KeyBinding {
  Qt::Key key;
  KeyAction action;
  const char* text;
};
// The keys of the view; the help lists this table, the key handler reads it.
constexpr KeyBinding kKeys[] = {
    {Qt::Key_R, KeyAction::Reset, QT_TRANSLATE_NOOP("RenderView", "Reset the camera")},
    {Qt::Key_F, KeyAction::Fit, QT_TRANSLATE_NOOP("RenderView", "Fit the volume in the view")},
    {Qt::Key_O, KeyAction::Overlay,
     QT_TRANSLATE_NOOP("RenderView",
                       "Show or hide the overlay (figures, scale bar, axes, legend)")},
};
}  // namespace

QList<Binding> RenderView::bindings() {
  QList<Binding> out;
  for (const KeyBinding& k : kKeys)
    out.push_back({QKeySequence(k.key).toString(QKeySequence::NativeText), tr(k.text)});
  out.push_back({tr("Left drag"), tr("Orbit the camera about the focal point")});
  out.push_back({tr("Left drag on a crop box handle"),
                 tr("Move that face of the crop box (while the Cutting panel is shown)")});
  out.push_back({tr("Middle drag, Shift + left drag"), tr("Pan")});
  out.push_back({tr("Wheel"), tr("Zoom")});
  return out;
}

RenderView::RenderView(QWidget* parent) : QWidget(parent) {
  setFocusPolicy(Qt::StrongFocus);
  setMinimumSize(64, 64);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setMouseTracking(true);  // hover moves, for the value under the cursor
  frame_ = QImage(frameSize(), QImage::Format_RGB32);
  frame_.fill(Qt::black);
}

QSize RenderView::frameSize() const {
  // Frames are rendered in device pixels so the view is sharp on high-DPI screens.
  const qreal r = devicePixelRatioF();
  return QSize(std::max(8, int(std::lround(width() * r))),
               std::max(8, int(std::lround(height() * r))));
}

void RenderView::postTile(const PassTile& tile) {
  auto copy = std::make_shared<PassTile>(tile);
  QMetaObject::invokeMethod(
      this, [this, copy] { showTile(*copy); }, Qt::QueuedConnection);
}

void RenderView::expectGeneration(std::uint64_t generation) {
  if (generation != expected_) {
    passPixels_ = 0;
    passScale_ = 0;
    finest_ = 0;
  }
  expected_ = generation;
}

void RenderView::showTile(const PassTile& t) {
  if (t.generation != expected_) return;  // a stale frame
  if (frame_.width() != t.frameWidth || frame_.height() != t.frameHeight) {
    frame_ = QImage(t.frameWidth, t.frameHeight, QImage::Format_RGB32);
    frame_.fill(displayPixel(glm::vec4(0.0f), background_));
  }
  // Coarse pixels fill their scale x scale block of the frame.
  const int s = t.scale;
  for (int y = 0; y < t.pixels.height; ++y) {
    for (int x = 0; x < t.pixels.width; ++x) {
      const QRgb c = displayPixel(t.pixels.at(x, y), background_);
      const int fx0 = (t.x + x) * s, fy0 = (t.y + y) * s;
      for (int fy = fy0; fy < std::min(fy0 + s, t.frameHeight); ++fy) {
        auto* line = reinterpret_cast<QRgb*>(frame_.scanLine(fy));
        for (int fx = fx0; fx < std::min(fx0 + s, t.frameWidth); ++fx) line[fx] = c;
      }
    }
  }
  if (passScale_ != s) {
    passScale_ = s;
    passPixels_ = 0;
  }
  passPixels_ += t.pixels.width * t.pixels.height;
  if (passPixels_ >= t.passWidth * t.passHeight && (finest_ == 0 || s < finest_)) finest_ = s;
  ++tilesShown_;
  // Repaint only the tile's part of the view (frame pixels -> widget pixels).
  const double kx = double(width()) / std::max(1, frame_.width()),
               ky = double(height()) / std::max(1, frame_.height());
  const QRect tileRect(int(std::floor(t.x * s * kx)), int(std::floor(t.y * s * ky)),
                       int(std::ceil(t.pixels.width * s * kx)) + 2,
                       int(std::ceil(t.pixels.height * s * ky)) + 2);
  update(tileRect);
  emit tileShown(t.generation);
}

void RenderView::setBackground(const glm::vec4& background) {
  background_ = background;
}

void RenderView::setStatus(const ProgressiveStatus& status, const QString& simd) {
  status_ = status;
  simd_ = simd;
  if (overlay_) warning_.isEmpty() ? update(QRect(0, 0, width(), 30)) : update();
}

void RenderView::setCameraAxes(const glm::dmat3& axes) {
  axes_ = axes;
}

void RenderView::setAxisNames(const QStringList& names) {
  if (names.size() == 3) axisNames_ = names;
}

void RenderView::setWorldPerPixel(double worldPerPixel) {
  worldPerPixel_ = worldPerPixel;
}

void RenderView::setWorldUnit(const QString& unit) {
  unit_ = unit;
  update();
}

void RenderView::setOverlayWarning(const QString& warning) {
  if (warning_ == warning) return;
  warning_ = warning;
  update();
}

void RenderView::setOverlayVisible(bool visible) {
  if (overlay_ == visible) return;
  overlay_ = visible;
  update();
  emit overlayToggled(visible);
}

void RenderView::setLegend(const LegendData& legend) {
  const bool same = hasLegend_ && legend.low == legend_.low && legend.high == legend_.high &&
                    legend.tf == legend_.tf;
  legend_ = legend;
  hasLegend_ = true;
  if (!same && overlay_ && legendVisible_) update(legendRect(size()));
}

void RenderView::setLegendVisible(bool visible) {
  if (legendVisible_ == visible) return;
  legendVisible_ = visible;
  update();
}

void RenderView::paintEvent(QPaintEvent* e) {
  QPainter p(this);
  if (frame_.size() == size())
    p.drawImage(e->rect(), frame_, e->rect());  // 1:1, only what is exposed
  else
    p.drawImage(rect(), frame_);
  drawCropBox(p);
  if (!overlay_) return;
  p.setRenderHint(QPainter::Antialiasing);
  // Text: time, pass, samples/s, converged.
  QString text;
  if (status_.passes > 0) {
    text = QStringLiteral("%1 ms  pass %2/%3")
               .arg(status_.frameMs, 0, 'f', 1)
               .arg(status_.passesDone)
               .arg(status_.passes);
    if (status_.lastPassMs > 0 && status_.lastPass.samples > 0)
      text += QStringLiteral("  %1 M samples/s")
                  .arg(double(status_.lastPass.samples) / (status_.lastPassMs * 1e3), 0, 'f', 0);
    if (status_.converged)
      text += QStringLiteral("  \u2713 converged");
    else if (status_.paused)
      text += QStringLiteral("  paused");
    else if (status_.budgetReached)
      text += QStringLiteral("  time budget reached");
    if (!simd_.isEmpty()) text += "  " + simd_;
  }
  p.setPen(QColor(230, 230, 230));
  p.drawText(QRect(8, 6, width() - 16, 20), Qt::AlignLeft | Qt::AlignVCenter, text);
  // Warnings below it, a line each, wrapped to the view (why a frame cannot be rendered, a
  // raised step, a slower kernel in use).
  if (!warning_.isEmpty()) {
    p.setPen(QColor(255, 190, 60));
    p.drawText(QRect(8, 26, width() - 16, std::max(20, height() / 2)),
               Qt::AlignLeft | Qt::AlignTop | Qt::TextWordWrap, warning_);
  }
  // Scale bar, bottom right: a round length of about 100 widget pixels at the focal point.
  if (worldPerPixel_ > 0 && std::isfinite(worldPerPixel_)) {
    const double perWidgetPixel = worldPerPixel_ * double(frame_.width()) / std::max(1, width());
    const double target = 100.0 * perWidgetPixel;
    const double p10 = std::pow(10.0, std::floor(std::log10(target)));
    double length = p10;
    for (double m : {2.0, 5.0, 10.0})
      if (m * p10 <= target) length = m * p10;
    const double px = length / perWidgetPixel;
    const QPointF end(width() - 16, height() - 20);
    p.setPen(QPen(QColor(230, 230, 230), 2));
    p.drawLine(end - QPointF(px, 0), end);
    p.drawLine(end - QPointF(px, 4), end - QPointF(px, -4));
    p.drawLine(end - QPointF(0, 4), end + QPointF(0, 4));
    const QString unit = unit_.isEmpty() ? tr("units") : unit_;
    p.drawText(QRectF(end.x() - px - 80, end.y() - 22, px + 80, 16),
               Qt::AlignRight | Qt::AlignBottom,
               QStringLiteral("%1 %2").arg(QString::number(length, 'g', 3), unit));
  }
  if (legendVisible_ && hasLegend_) drawLegend(p, legendRect(size()), legend_);
  // Axis triad: the world axes seen from the camera, bottom left.
  const QPointF o(36, height() - 36);
  const QColor colors[3] = {QColor(230, 70, 70), QColor(80, 200, 80), QColor(90, 130, 255)};
  for (int a = 0; a < 3; ++a) {
    // Screen coordinates of world axis a: its components along the camera's right and up.
    const double sx = axes_[0][a], sy = axes_[1][a];
    const QPointF e = o + QPointF(24 * sx, -24 * sy);
    p.setPen(QPen(colors[a], 2));
    p.drawLine(o, e);
    p.drawText(e + QPointF(3, 4), axisNames_[a]);
  }
}

void RenderView::resizeEvent(QResizeEvent*) {
  emit frameSizeChanged(frameSize());
}

void RenderView::mousePressEvent(QMouseEvent* e) {
  if (drag_ == Drag::Face) return;  // other buttons while a face moves
  last_ = e->position().toPoint();
  if (pressCropHandle(e)) return;
  if (e->button() == Qt::MiddleButton ||
      (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ShiftModifier)))
    drag_ = Drag::Pan;
  else if (e->button() == Qt::LeftButton)
    drag_ = Drag::Orbit;
  else
    return;
  emit interactionStarted();
}

void RenderView::mouseMoveEvent(QMouseEvent* e) {
  if (drag_ == Drag::None) {
    if (e->buttons() == Qt::NoButton) {
      hoverCropHandle(e->position());
      emit hoverMoved(e->position());
    }
    return;
  }
  const QPoint p = e->position().toPoint();
  const QPoint d = p - last_;
  last_ = p;
  if (d.isNull()) return;
  if (drag_ == Drag::Face) {
    // From where the press was, so the face follows the mouse without drifting.
    dragValue_ = draggedFaceValue(dragHandle_, dragHandle_.value, e->position() - dragFrom_);
    dragMoved_ = true;
    emit cropFaceDragged(dragFace_ / 2, dragFace_ % 2 == 1, dragValue_, true);
  } else if (drag_ == Drag::Orbit)
    emit orbitRequested(-0.4 * d.x(), 0.4 * d.y());
  else
    emit panRequested(-double(d.x()) / std::max(1, height()),
                      double(d.y()) / std::max(1, height()));
}

void RenderView::mouseReleaseEvent(QMouseEvent* e) {
  if (drag_ == Drag::None) return;
  if (drag_ == Drag::Face) {
    if (e->button() != Qt::LeftButton) return;
    if (dragMoved_) emit cropFaceDragged(dragFace_ / 2, dragFace_ % 2 == 1, dragValue_, false);
  }
  drag_ = Drag::None;
  emit interactionFinished();
  if (e->buttons() == Qt::NoButton) {
    hoverCropHandle(e->position());
    emit hoverMoved(e->position());
  }
}

void RenderView::leaveEvent(QEvent*) {
  if (drag_ != Drag::Face) hoverCropHandle(std::nullopt);
  emit hoverLeft();
}

void RenderView::wheelEvent(QWheelEvent* e) {
  const double steps = e->angleDelta().y() / 120.0;
  if (steps == 0) return;
  emit interactionStarted();
  emit zoomRequested(std::pow(0.9, steps));
  emit interactionFinished();  // the window debounces: full quality follows when the wheel stops
}

void RenderView::keyPressEvent(QKeyEvent* e) {
  if (e->modifiers() & ~Qt::KeypadModifier) {  // the view's keys are plain letters
    QWidget::keyPressEvent(e);
    return;
  }
  for (const KeyBinding& k : kKeys) {
    if (e->key() != k.key) continue;
    switch (k.action) {
      case KeyAction::Reset:
        emit resetRequested();
        break;
      case KeyAction::Fit:
        emit fitRequested();
        break;
      case KeyAction::Overlay:
        setOverlayVisible(!overlay_);
        break;
    }
    return;
  }
  QWidget::keyPressEvent(e);
}

}  // namespace voxplore::widgets
