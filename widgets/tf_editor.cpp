#include "tf_editor.h"

#include <QColorDialog>
#include <QKeyEvent>
#include <QKeySequence>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>
#include <glm/common.hpp>

namespace voxplore::widgets {

namespace {
constexpr int kMargin = 6;
constexpr int kBar = 18;       // colour bar height
constexpr double kPick = 7.0;  // pixels

QColor qcolor(const glm::dvec3& c) {
  return QColor::fromRgbF(float(std::clamp(c.r, 0.0, 1.0)), float(std::clamp(c.g, 0.0, 1.0)),
                          float(std::clamp(c.b, 0.0, 1.0)));
}

enum class KeyAction { RemoveSelected, RaiseSelected, LowerSelected, Undo, Redo };
struct KeyBinding {
  KeyAction action;
  QList<QKeySequence> keys;  ///< each one key with its modifiers
  const char* text;
};

// The keys of the editor; the help lists this table, the key handler reads it.
QList<KeyBinding> keyTable() {
  return {
      {KeyAction::RemoveSelected,
       {QKeySequence(Qt::Key_Delete), QKeySequence(Qt::Key_Backspace)},
       QT_TRANSLATE_NOOP("TransferFunctionEditor", "Remove the selected point")},
      {KeyAction::RaiseSelected,
       {QKeySequence(Qt::Key_Up)},
       QT_TRANSLATE_NOOP("TransferFunctionEditor", "Raise the selected point's opacity by 0.01")},
      {KeyAction::LowerSelected,
       {QKeySequence(Qt::Key_Down)},
       QT_TRANSLATE_NOOP("TransferFunctionEditor", "Lower the selected point's opacity by 0.01")},
      {KeyAction::Undo, QKeySequence::keyBindings(QKeySequence::Undo),
       QT_TRANSLATE_NOOP("TransferFunctionEditor", "Undo the last edit")},
      {KeyAction::Redo, QKeySequence::keyBindings(QKeySequence::Redo),
       QT_TRANSLATE_NOOP("TransferFunctionEditor", "Redo the edit undone")},
  };
}
}  // namespace

QList<Binding> TransferFunctionEditor::bindings() {
  QList<Binding> out = {
      {tr("Double-click on the curve"), tr("Add an opacity point")},
      {tr("Drag a point"), tr("Move it (value and opacity)")},
      {tr("Right-click a point"), tr("Remove it")},
  };
  for (const KeyBinding& k : keyTable()) {
    QStringList keys;
    for (const QKeySequence& key : k.keys) keys << key.toString(QKeySequence::NativeText);
    out.push_back({keys.join(", "), tr(k.text)});
  }
  out.append({
      {tr("Double-click the colour bar"), tr("Add a colour stop, or recolour the one there")},
      {tr("Drag a colour stop"), tr("Move it")},
      {tr("Right-click a colour stop"), tr("Remove it")},
  });
  return out;
}

TransferFunctionEditor::TransferFunctionEditor(QWidget* parent) : QWidget(parent) {
  setMinimumSize(240, 120);
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(false);
  undo_.push_back(tf_);
}

void TransferFunctionEditor::setHistogram(const Histogram& h) {
  histogram_ = h;
  dataLo_ = h.lo;
  dataHi_ = h.hi > h.lo ? h.hi : h.lo + 1.0;
  viewLo_ = dataLo_;
  viewHi_ = dataHi_;
  update();
}

void TransferFunctionEditor::setTransferFunction(const TransferFunction& tf, bool resetHistory) {
  tf_ = tf;
  selected_ = -1;
  emit selectionChanged(selected_);
  if (resetHistory) {
    undo_.assign(1, tf_);
    redo_.clear();
    update();
    emit transferFunctionReset(tf_);
    return;
  }
  commit();
}

void TransferFunctionEditor::setLogHistogram(bool log) {
  log_ = log;
  update();
}

void TransferFunctionEditor::setZoom(double lo, double hi) {
  lo = std::max(lo, dataLo_);
  hi = std::min(hi, dataHi_);
  if (!(hi > lo)) {
    lo = dataLo_;
    hi = dataHi_;
  }
  viewLo_ = lo;
  viewHi_ = hi;
  update();
}

void TransferFunctionEditor::scaleOpacity(double factor) {
  for (auto& p : tf_.opacity) p.opacity = std::clamp(p.opacity * factor, 0.0, 1.0);
  commit();
}

void TransferFunctionEditor::setOpacityPoint(int i, double value, double opacity) {
  if (i < 0 || i >= int(tf_.opacity.size())) return;
  tf_.opacity[std::size_t(i)] = {value, std::clamp(opacity, 0.0, 1.0)};
  sortPoints();
  commit();
}

void TransferFunctionEditor::addOpacityPoint(double value, double opacity) {
  tf_.opacity.push_back({value, std::clamp(opacity, 0.0, 1.0)});
  sortPoints();
  for (std::size_t i = 0; i < tf_.opacity.size(); ++i)
    if (tf_.opacity[i].value == value) selected_ = int(i);
  emit selectionChanged(selected_);
  commit();
}

void TransferFunctionEditor::removeOpacityPoint(int i) {
  if (i < 0 || i >= int(tf_.opacity.size())) return;
  tf_.opacity.erase(tf_.opacity.begin() + i);
  selected_ = -1;
  emit selectionChanged(selected_);
  commit();
}

void TransferFunctionEditor::setColorPoint(int i, double value, const glm::dvec3& color) {
  if (i < 0 || i >= int(tf_.color.size())) return;
  tf_.color[std::size_t(i)] = {value, glm::clamp(color, 0.0, 1.0)};
  sortPoints();
  commit();
}

void TransferFunctionEditor::addColorPoint(double value, const glm::dvec3& color) {
  tf_.color.push_back({value, glm::clamp(color, 0.0, 1.0)});
  sortPoints();
  commit();
}

void TransferFunctionEditor::removeColorPoint(int i) {
  if (i < 0 || i >= int(tf_.color.size())) return;
  tf_.color.erase(tf_.color.begin() + i);
  commit();
}

void TransferFunctionEditor::undo() {
  if (!canUndo()) return;
  redo_.push_back(undo_.back());
  undo_.pop_back();
  tf_ = undo_.back();
  selected_ = -1;
  announce(false);
}

void TransferFunctionEditor::redo() {
  if (!canRedo()) return;
  undo_.push_back(redo_.back());
  redo_.pop_back();
  tf_ = undo_.back();
  selected_ = -1;
  announce(false);
}

void TransferFunctionEditor::commit() {
  if (undo_.empty() || !(undo_.back() == tf_)) {
    undo_.push_back(tf_);
    if (undo_.size() > 200) undo_.erase(undo_.begin());
    redo_.clear();
  }
  announce(false);
}

void TransferFunctionEditor::announce(bool dragging) {
  update();
  emit transferFunctionChanged(tf_, dragging);
}

void TransferFunctionEditor::sortPoints() {
  const double selectedValue = selected_ >= 0 && selected_ < int(tf_.opacity.size())
                                   ? tf_.opacity[std::size_t(selected_)].value
                                   : 0;
  const double selectedOpacity = selected_ >= 0 && selected_ < int(tf_.opacity.size())
                                     ? tf_.opacity[std::size_t(selected_)].opacity
                                     : 0;
  std::stable_sort(tf_.opacity.begin(), tf_.opacity.end(),
                   [](auto& a, auto& b) { return a.value < b.value; });
  std::stable_sort(tf_.color.begin(), tf_.color.end(),
                   [](auto& a, auto& b) { return a.value < b.value; });
  if (selected_ >= 0) {
    for (std::size_t i = 0; i < tf_.opacity.size(); ++i)
      if (tf_.opacity[i].value == selectedValue && tf_.opacity[i].opacity == selectedOpacity)
        selected_ = int(i);
  }
}

QRect TransferFunctionEditor::curveArea() const {
  return QRect(kMargin, kMargin, std::max(1, width() - 2 * kMargin),
               std::max(1, height() - 3 * kMargin - kBar));
}

QRect TransferFunctionEditor::colorBarArea() const {
  const QRect c = curveArea();
  return QRect(c.left(), c.bottom() + kMargin, c.width(), kBar);
}

QPointF TransferFunctionEditor::toWidget(double value, double opacity) const {
  const QRect c = curveArea();
  const double x = c.left() + (value - viewLo_) / (viewHi_ - viewLo_) * c.width();
  const double y = c.bottom() - opacity * c.height();
  return {x, y};
}

double TransferFunctionEditor::valueAt(double x) const {
  const QRect c = curveArea();
  return viewLo_ + (x - c.left()) / std::max(1, c.width()) * (viewHi_ - viewLo_);
}

double TransferFunctionEditor::opacityAt(double y) const {
  const QRect c = curveArea();
  return std::clamp((c.bottom() - y) / std::max(1, c.height()), 0.0, 1.0);
}

int TransferFunctionEditor::opacityPointNear(QPointF p) const {
  int best = -1;
  double bestD = kPick;
  for (std::size_t i = 0; i < tf_.opacity.size(); ++i) {
    const QPointF q = toWidget(tf_.opacity[i].value, tf_.opacity[i].opacity);
    const double d = std::hypot(q.x() - p.x(), q.y() - p.y());
    if (d <= bestD) {
      bestD = d;
      best = int(i);
    }
  }
  return best;
}

int TransferFunctionEditor::colorPointNear(QPointF p) const {
  if (!colorBarArea().adjusted(0, -2, 0, 2).contains(p.toPoint())) return -1;
  int best = -1;
  double bestD = kPick;
  for (std::size_t i = 0; i < tf_.color.size(); ++i) {
    const double d = std::abs(toWidget(tf_.color[i].value, 0).x() - p.x());
    if (d <= bestD) {
      bestD = d;
      best = int(i);
    }
  }
  return best;
}

void TransferFunctionEditor::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().base());
  const QRect c = curveArea();
  p.fillRect(c, QColor(32, 32, 36));
  // Histogram bars over the zoomed range.
  if (!histogram_.counts.empty()) {
    const std::size_t n = histogram_.counts.size();
    const double binW = (histogram_.hi - histogram_.lo) / double(n);
    std::uint64_t peak = 1;
    for (std::uint64_t k : histogram_.counts) peak = std::max(peak, k);
    const double top = log_ ? std::log1p(double(peak)) : double(peak);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(90, 90, 100));
    for (std::size_t i = 0; i < n; ++i) {
      const double v0 = histogram_.lo + double(i) * binW, v1 = v0 + binW;
      if (v1 < viewLo_ || v0 > viewHi_) continue;
      const double h =
          (log_ ? std::log1p(double(histogram_.counts[i])) : double(histogram_.counts[i])) / top;
      const double x0 = std::max(double(c.left()), toWidget(v0, 0).x()),
                   x1 = std::min(double(c.right()), toWidget(v1, 0).x());
      p.drawRect(QRectF(x0, c.bottom() - h * c.height(), std::max(1.0, x1 - x0), h * c.height()));
    }
  }
  // Opacity curve, coloured by the TF underneath.
  p.setRenderHint(QPainter::Antialiasing);
  QPainterPath curve;
  const int steps = std::max(2, c.width());
  for (int i = 0; i <= steps; ++i) {
    const double v = viewLo_ + (viewHi_ - viewLo_) * i / steps;
    const QPointF q = toWidget(v, tf_.opacityAt(v));
    if (i == 0)
      curve.moveTo(q);
    else
      curve.lineTo(q);
  }
  p.setPen(QPen(QColor(240, 240, 240), 1.5));
  p.setBrush(Qt::NoBrush);
  p.drawPath(curve);
  for (std::size_t i = 0; i < tf_.opacity.size(); ++i) {
    const QPointF q = toWidget(tf_.opacity[i].value, tf_.opacity[i].opacity);
    p.setBrush(qcolor(tf_.colorAt(tf_.opacity[i].value)));
    p.setPen(QPen(int(i) == selected_ ? QColor(255, 200, 0) : QColor(250, 250, 250),
                  int(i) == selected_ ? 2.5 : 1.2));
    p.drawEllipse(q, 4.5, 4.5);
  }
  // Colour bar with its stops.
  const QRect b = colorBarArea();
  for (int x = b.left(); x <= b.right(); ++x) {
    p.setPen(qcolor(tf_.colorAt(valueAt(x + 0.5))));
    p.drawLine(x, b.top(), x, b.bottom());
  }
  for (const ColorPoint& cp : tf_.color) {
    const double x = toWidget(cp.value, 0).x();
    if (x < b.left() - 1 || x > b.right() + 1) continue;
    p.setPen(QPen(Qt::white, 1.2));
    p.setBrush(qcolor(cp.color));
    p.drawRect(QRectF(x - 3.5, b.top() - 2, 7, b.height() + 4));
  }
}

void TransferFunctionEditor::mousePressEvent(QMouseEvent* e) {
  const QPointF pos = e->position();
  dragged_ = false;
  const int cpi = colorPointNear(pos);
  if (cpi >= 0) {
    if (e->button() == Qt::RightButton)
      removeColorPoint(cpi);
    else
      dragColor_ = cpi;
    return;
  }
  const int i = opacityPointNear(pos);
  if (e->button() == Qt::RightButton) {
    if (i >= 0) removeOpacityPoint(i);
    return;
  }
  if (e->button() != Qt::LeftButton) return;
  selected_ = i;
  dragOpacity_ = i;
  emit selectionChanged(selected_);
  update();
}

void TransferFunctionEditor::mouseMoveEvent(QMouseEvent* e) {
  const QPointF pos = e->position();
  const double v = std::clamp(valueAt(pos.x()), viewLo_, viewHi_);
  if (dragOpacity_ >= 0 && dragOpacity_ < int(tf_.opacity.size())) {
    // A point moves between its neighbours, so the curve stays a function.
    const double lo = dragOpacity_ > 0 ? tf_.opacity[std::size_t(dragOpacity_) - 1].value : viewLo_;
    const double hi = dragOpacity_ + 1 < int(tf_.opacity.size())
                          ? tf_.opacity[std::size_t(dragOpacity_) + 1].value
                          : viewHi_;
    tf_.opacity[std::size_t(dragOpacity_)] = {std::clamp(v, lo, hi), opacityAt(pos.y())};
    dragged_ = true;
    announce(true);
  } else if (dragColor_ >= 0 && dragColor_ < int(tf_.color.size())) {
    const double lo = dragColor_ > 0 ? tf_.color[std::size_t(dragColor_) - 1].value : viewLo_;
    const double hi = dragColor_ + 1 < int(tf_.color.size())
                          ? tf_.color[std::size_t(dragColor_) + 1].value
                          : viewHi_;
    tf_.color[std::size_t(dragColor_)].value = std::clamp(v, lo, hi);
    dragged_ = true;
    announce(true);
  }
}

void TransferFunctionEditor::mouseReleaseEvent(QMouseEvent*) {
  if (dragged_) commit();
  dragOpacity_ = dragColor_ = -1;
  dragged_ = false;
}

void TransferFunctionEditor::mouseDoubleClickEvent(QMouseEvent* e) {
  const QPointF pos = e->position();
  if (colorBarArea().adjusted(0, -2, 0, 2).contains(pos.toPoint())) {
    const int i = colorPointNear(pos);
    const glm::dvec3 current =
        i >= 0 ? tf_.color[std::size_t(i)].color : tf_.colorAt(valueAt(pos.x()));
    const QColor chosen = QColorDialog::getColor(qcolor(current), this, tr("Colour stop"));
    if (!chosen.isValid()) return;
    const glm::dvec3 rgb(chosen.redF(), chosen.greenF(), chosen.blueF());
    if (i >= 0)
      setColorPoint(i, tf_.color[std::size_t(i)].value, rgb);
    else
      addColorPoint(valueAt(pos.x()), rgb);
    return;
  }
  if (!curveArea().contains(pos.toPoint()) || opacityPointNear(pos) >= 0) return;
  addOpacityPoint(valueAt(pos.x()), opacityAt(pos.y()));
}

void TransferFunctionEditor::keyPressEvent(QKeyEvent* e) {
  const QKeySequence pressed(
      QKeyCombination(e->modifiers() & ~Qt::KeypadModifier, Qt::Key(e->key())));
  for (const KeyBinding& k : keyTable()) {
    if (!k.keys.contains(pressed)) continue;
    const bool point = selected_ >= 0 && selected_ < int(tf_.opacity.size());
    switch (k.action) {
      case KeyAction::RemoveSelected:
        if (!point) break;
        removeOpacityPoint(selected_);
        return;
      case KeyAction::RaiseSelected:
      case KeyAction::LowerSelected: {
        if (!point) break;
        const OpacityPoint pt = tf_.opacity[std::size_t(selected_)];
        setOpacityPoint(selected_, pt.value,
                        pt.opacity + (k.action == KeyAction::RaiseSelected ? 0.01 : -0.01));
        return;
      }
      case KeyAction::Undo:
        undo();
        return;
      case KeyAction::Redo:
        redo();
        return;
    }
    break;  // a key for the selected point with none selected: left to the parent
  }
  QWidget::keyPressEvent(e);
}

}  // namespace voxplore::widgets
