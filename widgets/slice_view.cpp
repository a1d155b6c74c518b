#include "slice_view.h"

#include <QAction>
#include <QActionGroup>
#include <QKeyEvent>
#include <QMenu>
#include <QMouseEvent>
#include <QPaintEvent>
#include <QPainter>
#include <QWheelEvent>
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/orientation.h"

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

QImage sliceColorImage(const Volume& volume, int axis, std::int64_t index,
                       const TransferFunction& tf) {
  const SliceShape shape = sliceShape(volume, axis);
  QImage image(int(shape.width), int(shape.height), QImage::Format_RGB32);
  if (image.isNull() || volume.voxelCount() == 0) return {};
  sliceColor(volume, axis, index, tf, reinterpret_cast<std::uint32_t*>(image.bits()),
             image.bytesPerLine() / 4);
  return image;
}

SliceView::SliceView(int axis, QWidget* parent) : QWidget(parent), axis_(std::clamp(axis, 0, 2)) {
  setMouseTracking(true);
  setMinimumSize(120, 120);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setFocusPolicy(Qt::ClickFocus);
  setContextMenuPolicy(Qt::PreventContextMenu);  // a right click without a drag opens menu_
  setToolTip(
      tr("Left click: move the crosshair; wheel: next or previous slice; right drag: "
         "window (horizontal) and level (vertical); right click: the slice's menu"));
  buildMenu();
}

void SliceView::buildMenu() {
  menu_ = new QMenu(this);
  menu_->setObjectName("sliceMenu");
  auto* group = new QActionGroup(menu_);
  grayAction_ = menu_->addAction(tr("&Grey (Window/Level)"), this,
                                 [this] { emit colorsChosen(Colors::Gray); });
  colorAction_ = menu_->addAction(tr("&Transfer Function Colours"), this,
                                  [this] { emit colorsChosen(Colors::TransferFunction); });
  for (QAction* a : {grayAction_, colorAction_}) {
    a->setCheckable(true);
    group->addAction(a);
  }
  grayAction_->setChecked(true);
  menu_->addSeparator();
  menu_->addAction(tr("Show This Slice &Large"), this, [this] { emit largeRequested(axis_); });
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
  if (!volume_)
    image_ = QImage();
  else if (colors_ == Colors::TransferFunction)
    image_ = sliceColorImage(*volume_, axis_, sliceIndex(), tf_);
  else
    image_ = sliceImage(*volume_, axis_, sliceIndex(), width_, level_);
  update();
}

void SliceView::setColors(Colors colors) {
  (colors == Colors::Gray ? grayAction_ : colorAction_)->setChecked(true);
  if (colors == colors_) return;
  colors_ = colors;
  recompute();
}

void SliceView::setTransferFunction(const TransferFunction& tf) {
  if (tf == tf_) return;
  tf_ = tf;
  if (colors_ == Colors::TransferFunction) recompute();
}

std::optional<glm::dvec3> SliceView::worldAt(QPointF at) const {
  const QRectF r = imageRect();
  if (r.isEmpty() || !r.contains(at)) return std::nullopt;
  // Pixel u spans [u, u + 1) of the image and shows voxel u at its centre.
  const double nu = image_.width(), nv = image_.height();
  const double u = std::clamp((at.x() - r.left()) / r.width() * nu - 0.5, 0.0, nu - 1);
  const double v = std::clamp(nv - (at.y() - r.top()) / r.height() * nv - 0.5, 0.0, nv - 1);
  glm::dvec3 index{double(cursor_[0]), double(cursor_[1]), double(cursor_[2])};
  index[uAxis()] = u;
  index[vAxis()] = v;
  return volume_->origin() + index * volume_->spacing();
}

QPointF SliceView::widgetPoint(glm::dvec3 p) const {
  const QRectF r = imageRect();
  if (r.isEmpty()) return {};
  const glm::dvec3 index = (p - volume_->origin()) / volume_->spacing();
  const double nu = image_.width(), nv = image_.height();
  return QPointF(r.left() + (index[uAxis()] + 0.5) / nu * r.width(),
                 r.top() + (nv - index[vAxis()] - 0.5) / nv * r.height());
}

double SliceView::slicePosition() const {
  if (!volume_) return 0.0;
  return volume_->origin()[axis_] + double(sliceIndex()) * volume_->spacing()[axis_];
}

bool SliceView::onSlice(glm::dvec3 p) const {
  return volume_ && std::abs(p[axis_] - slicePosition()) <= 0.5 * volume_->spacing()[axis_];
}

void SliceView::setRulers(std::vector<RulerMark> rulers) {
  rulers_ = std::move(rulers);
  update();
}

std::optional<std::pair<int, int>> SliceView::rulerEndAt(QPointF at) const {
  constexpr double kGrabPixels = 6.0;
  std::optional<std::pair<int, int>> best;
  double bestDistance = kGrabPixels;
  for (std::size_t i = 0; i < rulers_.size(); ++i)
    for (const int end : {0, 1}) {
      const glm::dvec3 p = end == 0 ? rulers_[i].a : rulers_[i].b;
      if (!onSlice(p)) continue;
      const QPointF d = widgetPoint(p) - at;
      const double distance = std::hypot(d.x(), d.y());
      if (distance <= bestDistance) {
        bestDistance = distance;
        best = std::pair{int(i), end};
      }
    }
  return best;
}

void SliceView::setPendingPoint(std::optional<glm::dvec3> point) {
  pending_ = point;
  update();
}

void SliceView::setMeasuring(bool measuring) {
  measuring_ = measuring;
  if (measuring)
    setCursor(Qt::CrossCursor);
  else
    unsetCursor();
}

void SliceView::drawRulers(QPainter& p, const QRectF& image) const {
  p.save();
  p.setClipRect(image);
  // The faint ones first, so a ruler on the slice is drawn over them.
  for (const bool faint : {true, false})
    for (const RulerMark& r : rulers_)
      if ((onSlice(r.a) && onSlice(r.b)) != faint)
        drawRuler(p, widgetPoint(r.a), widgetPoint(r.b), r.label, faint);
  if (pending_ && onSlice(*pending_)) drawRulerPoint(p, widgetPoint(*pending_));
  p.restore();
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
  // Named by its anatomical plane when the volume has patient axes (model section 1).
  QString name = axisName(axis_);
  if (volume_) {
    const QString plane = QString::fromStdString(anatomicalPlane(*volume_, axis_));
    if (!plane.isEmpty()) name = plane.left(1).toUpper() + plane.mid(1);
  }
  return tr("%1 %2 / %3").arg(name).arg(sliceIndex()).arg(last);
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
  drawRulers(p, r);
  // The label in the axis's colour, the colour of this plane's outline in the 3D view.
  p.fillRect(QRectF(6, 7, 10, 10), axisColor(axis_));
  p.setPen(axisColor(axis_).lighter(130));
  p.drawText(QRectF(22, 4, width() - 28, 20), Qt::AlignLeft | Qt::AlignTop, label());
}

void SliceView::pick(QPointF at) {
  if (const auto v = voxelAt(at)) {
    setCursorPoint(*v);
    emit cursorPointPicked(cursor_);
  }
}

void SliceView::mousePressEvent(QMouseEvent* e) {
  // An end point of a ruler on this slice is dragged; a press there that does not move is the
  // click it would have been.
  if (e->button() == Qt::LeftButton && (grabbed_ = rulerEndAt(e->position()))) {
    grabbedAt_ = e->position();
    grabMoved_ = false;
  } else if (e->button() == Qt::LeftButton && measuring_) {
    if (const auto w = worldAt(e->position())) emit measured(*w);
  } else if (e->button() == Qt::LeftButton) {
    pick(e->position());
  } else if (e->button() == Qt::RightButton) {
    wlDragFrom_ = e->position();
    wlStartWidth_ = width_;
    wlStartLevel_ = level_;
  }
  e->accept();
}

void SliceView::mouseMoveEvent(QMouseEvent* e) {
  if (grabbed_) {
    const QPointF d = e->position() - grabbedAt_;
    grabMoved_ = grabMoved_ || std::abs(d.x()) + std::abs(d.y()) > 3;
    if (const auto w = worldAt(e->position()); w && grabMoved_)
      emit rulerEndMoved(grabbed_->first, grabbed_->second, *w);
  } else if (wlDragFrom_ && volume_ && (e->buttons() & Qt::RightButton) &&
             colors_ == Colors::Gray) {
    // One view width of horizontal drag changes the width by the value range, and one view
    // height of vertical drag the level (dragging up raises it).
    const double range = std::max(volume_->maxValue() - volume_->minValue(), 1e-12);
    const QPointF d = e->position() - *wlDragFrom_;
    const double w = std::max(wlStartWidth_ + d.x() / std::max(1, width()) * range, range * 1e-6);
    setWindowLevel(w, wlStartLevel_ - d.y() / std::max(1, height()) * range);
    emit windowLevelEdited(width_, level_);
  } else if ((e->buttons() & Qt::LeftButton) && !measuring_) {
    pick(e->position());
  } else if (!e->buttons()) {
    // A hand over a ruler's end point says it can be dragged.
    if (rulerEndAt(e->position()))
      setCursor(Qt::PointingHandCursor);
    else if (measuring_)
      setCursor(Qt::CrossCursor);
    else
      unsetCursor();
  }
  if (const auto v = voxelAt(e->position()))
    emit hoverMoved(*v);
  else
    emit hoverLeft();
}

void SliceView::mouseReleaseEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton && grabbed_) {
    grabbed_.reset();
    if (grabMoved_) return;
    if (!measuring_)
      pick(e->position());
    else if (const auto w = worldAt(e->position()))
      emit measured(*w);
    return;
  }
  if (e->button() != Qt::RightButton || !wlDragFrom_) return;
  // A right click that did not drag opens the menu.
  const QPointF d = e->position() - *wlDragFrom_;
  wlDragFrom_.reset();
  if (std::abs(d.x()) + std::abs(d.y()) <= 3) menu_->popup(e->globalPosition().toPoint());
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
