#include "slice_view.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPaintEvent>
#include <QPainter>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <type_traits>

namespace voxplore::widgets {

namespace {

const char* axisName(int axis) {
  static const char* const kNames[] = {"X", "Y", "Z"};
  return kNames[std::clamp(axis, 0, 2)];
}

}  // namespace

QImage sliceImage(const Volume& volume, int axis, std::int64_t index, double width, double level) {
  const SliceShape shape = sliceShape(volume, axis);
  QImage image(int(shape.width), int(shape.height), QImage::Format_Grayscale8);
  if (image.isNull() || volume.voxelCount() == 0) return {};
  sliceGray(volume, axis, index, width, level, image.bits(), image.bytesPerLine());
  return image;
}

SliceView::SliceView(int axis, QWidget* parent) : QWidget(parent), axis_(std::clamp(axis, 0, 2)) {
  setMouseTracking(true);
  setMinimumSize(120, 120);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setFocusPolicy(Qt::ClickFocus);
  setToolTip(
      tr("Left click: move the crosshair; wheel: next or previous slice; right drag: "
         "window (horizontal) and level (vertical)"));
}

void SliceView::setVolume(std::shared_ptr<const Volume> volume) {
  volume_ = std::move(volume);
  if (volume_) {
    const double lo = volume_->minValue(), hi = volume_->maxValue();
    width_ = hi > lo ? hi - lo : 1.0;
    level_ = 0.5 * (lo + hi);
  }
  setCursorPoint(cursor_);
}

void SliceView::setCursorPoint(const VoxelIndex& point) {
  cursor_ = point;
  if (volume_)
    for (std::size_t a = 0; a < 3; ++a)
      cursor_[a] = std::clamp<std::int64_t>(cursor_[a], 0, volume_->dims()[a] - 1);
  recompute();
}

void SliceView::setFilter(Filter f) {
  filter_ = f;
  update();
}

void SliceView::setWindowLevel(double width, double level) {
  width_ = width;
  level_ = level;
  recompute();
  emit windowLevelChanged(width_, level_);
}

void SliceView::recompute() {
  image_ = volume_ ? sliceImage(*volume_, axis_, sliceIndex(), width_, level_) : QImage();
  update();
}

QRectF SliceView::imageRect() const {
  if (!volume_ || image_.isNull()) return {};
  const glm::dvec3 s = volume_->spacing();
  const double w = double(image_.width()) * s[uAxis()];
  const double h = double(image_.height()) * s[vAxis()];
  const double k = std::min(width() / w, height() / h);
  return QRectF((width() - w * k) / 2, (height() - h * k) / 2, w * k, h * k);
}

std::optional<VoxelIndex> SliceView::voxelAt(QPointF at) const {
  const QRectF r = imageRect();
  if (r.isEmpty() || !r.contains(at)) return std::nullopt;
  const std::int64_t nu = image_.width(), nv = image_.height();
  const auto u = std::clamp<std::int64_t>(
      std::int64_t(std::floor((at.x() - r.left()) / r.width() * double(nu))), 0, nu - 1);
  const auto row = std::clamp<std::int64_t>(
      std::int64_t(std::floor((at.y() - r.top()) / r.height() * double(nv))), 0, nv - 1);
  VoxelIndex v = cursor_;
  v[std::size_t(uAxis())] = u;
  v[std::size_t(vAxis())] = nv - 1 - row;
  return v;
}

QRectF SliceView::voxelRect(const VoxelIndex& v) const {
  const QRectF r = imageRect();
  if (r.isEmpty()) return {};
  const double nu = image_.width(), nv = image_.height();
  const double pw = r.width() / nu, ph = r.height() / nv;
  return QRectF(r.left() + double(v[std::size_t(uAxis())]) * pw,
                r.top() + (nv - 1 - double(v[std::size_t(vAxis())])) * ph, pw, ph);
}

QString SliceView::label() const {
  const std::int64_t last = volume_ ? volume_->dims()[std::size_t(axis_)] - 1 : 0;
  return tr("%1 %2 / %3").arg(axisName(axis_)).arg(sliceIndex()).arg(last);
}

void SliceView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), Qt::black);
  if (image_.isNull()) {
    p.setPen(Qt::gray);
    p.drawText(rect(), Qt::AlignCenter, tr("No volume"));
    return;
  }
  p.setRenderHint(QPainter::SmoothPixmapTransform, filter_ == Filter::Bilinear);
  const QRectF r = imageRect();
  p.drawImage(r, image_);
  // The crosshair through the cursor voxel's centre.
  const QPointF c = voxelRect(cursor_).center();
  p.setPen(QPen(QColor(255, 200, 0, 200), 1));
  p.drawLine(QPointF(c.x(), r.top()), QPointF(c.x(), r.bottom()));
  p.drawLine(QPointF(r.left(), c.y()), QPointF(r.right(), c.y()));
  p.setPen(Qt::white);
  p.drawText(QRectF(6, 4, width() - 12, 20), Qt::AlignLeft | Qt::AlignTop, label());
}

void SliceView::pick(QPointF at) {
  if (const auto v = voxelAt(at)) {
    setCursorPoint(*v);
    emit cursorPointPicked(cursor_);
  }
}

void SliceView::mousePressEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) {
    pick(e->position());
  } else if (e->button() == Qt::RightButton) {
    wlDragFrom_ = e->position();
    wlStartWidth_ = width_;
    wlStartLevel_ = level_;
  }
  e->accept();
}

void SliceView::mouseMoveEvent(QMouseEvent* e) {
  if (wlDragFrom_ && volume_ && (e->buttons() & Qt::RightButton)) {
    // One view width of horizontal drag changes the width by the value range, and one view
    // height of vertical drag the level (dragging up raises it).
    const double range = std::max(volume_->maxValue() - volume_->minValue(), 1e-12);
    const QPointF d = e->position() - *wlDragFrom_;
    const double w = std::max(wlStartWidth_ + d.x() / std::max(1, width()) * range, range * 1e-6);
    setWindowLevel(w, wlStartLevel_ - d.y() / std::max(1, height()) * range);
  } else if (e->buttons() & Qt::LeftButton) {
    pick(e->position());
  }
  if (const auto v = voxelAt(e->position()))
    emit hoverMoved(*v);
  else
    emit hoverLeft();
}

void SliceView::mouseReleaseEvent(QMouseEvent* e) {
  if (e->button() == Qt::RightButton) wlDragFrom_.reset();
}

void SliceView::wheelEvent(QWheelEvent* e) {
  const int dy = e->angleDelta().y();
  if (dy == 0 || !volume_) return;
  step(dy > 0 ? 1 : -1);
  if (const auto v = voxelAt(e->position())) emit hoverMoved(*v);
  e->accept();
}

void SliceView::keyPressEvent(QKeyEvent* e) {
  if (!volume_ || (e->key() != Qt::Key_PageUp && e->key() != Qt::Key_PageDown))
    return QWidget::keyPressEvent(e);
  step(e->key() == Qt::Key_PageUp ? 1 : -1);
}

void SliceView::step(int delta) {
  VoxelIndex next = cursor_;
  next[std::size_t(axis_)] += delta;
  setCursorPoint(next);
  emit cursorPointPicked(cursor_);
}

void SliceView::leaveEvent(QEvent*) {
  emit hoverLeft();
}

}  // namespace voxplore::widgets
