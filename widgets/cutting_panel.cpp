#include "cutting_panel.h"

#include <QCheckBox>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

namespace voxplore::widgets {

namespace {

/// The value at slider position i of kSteps over [lo, hi]: exactly lo and hi at the ends.
double valueAt(int i, double lo, double hi) {
  if (i <= 0) return lo;
  if (i >= CuttingPanel::kSteps) return hi;
  return lo + (hi - lo) * double(i) / CuttingPanel::kSteps;
}

/// The slider position nearest to v over [lo, hi], clamped to the slider's ends.
int positionOf(double v, double lo, double hi) {
  if (!(hi > lo)) return v > lo ? CuttingPanel::kSteps : 0;
  return std::clamp(int(std::lround((v - lo) / (hi - lo) * CuttingPanel::kSteps)), 0,
                    CuttingPanel::kSteps);
}

QSlider* newSlider(QWidget* parent, const QString& name) {
  auto* s = new QSlider(Qt::Horizontal, parent);
  s->setObjectName(name);
  s->setRange(0, CuttingPanel::kSteps);
  s->setSingleStep(10);
  s->setPageStep(100);
  s->setMinimumWidth(80);
  return s;
}

QString number(double v) {
  return QString::number(v, 'g', 4);
}

/// A plane's row in the list.
QString planeText(const glm::dvec4& p, bool enabled) {
  return CuttingPanel::tr("n (%1, %2, %3), d %4%5")
      .arg(number(p.x), number(p.y), number(p.z), number(p.w),
           enabled ? QString() : CuttingPanel::tr(" (off)"));
}

}  // namespace

CuttingPanel::CuttingPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  buildCrop(layout);
  buildPlanes(layout);
  capped_ = new QCheckBox(tr("Cap the cuts"), this);
  capped_->setObjectName("capCuts");
  capped_->setToolTip(
      tr("Draw the cut surfaces opaque, in the transfer function's colour of the value there"));
  layout->addWidget(capped_);
  connect(capped_, &QCheckBox::toggled, this, [this] { edited(); });
  layout->addStretch(1);
  showCrop();
  showPlanes();
}

void CuttingPanel::buildCrop(QVBoxLayout* layout) {
  auto* group = new QGroupBox(tr("Crop box"), this);
  auto* grid = new QGridLayout(group);
  for (int a = 0; a < 3; ++a) {
    const QString axis = QString(QChar("xyz"[a]));
    cropLabel_[a] = new QLabel(group);
    cropLabel_[a]->setObjectName("crop" + axis.toUpper() + "Range");
    grid->addWidget(new QLabel(axis, group), 3 * a, 0);
    grid->addWidget(cropLabel_[a], 3 * a, 1);
    for (int h = 0; h < 2; ++h) {
      QSlider* s = newSlider(group, "crop" + axis.toUpper() + (h ? "High" : "Low"));
      s->setToolTip(h ? tr("The far side of the crop box along %1").arg(axis)
                      : tr("The near side of the crop box along %1").arg(axis));
      crop_[a][h] = s;
      grid->addWidget(new QLabel(h ? tr("high") : tr("low"), group), 3 * a + 1 + h, 0);
      grid->addWidget(s, 3 * a + 1 + h, 1);
      connect(s, &QSlider::valueChanged, this, [this, a, h](int i) { cropMoved(a, h, i); });
      connect(s, &QSlider::sliderReleased, this, [this] { edited(false); });
    }
  }
  reset_ = new QPushButton(tr("Reset"), group);
  reset_->setObjectName("resetCrop");
  reset_->setToolTip(tr("The whole volume: no crop"));
  grid->addWidget(reset_, 9, 0, 1, 2, Qt::AlignLeft);
  connect(reset_, &QPushButton::clicked, this, [this] {
    cropBox_ = {boxLo_, boxHi_};
    showCrop();
    edited();
  });
  layout->addWidget(group);
}

void CuttingPanel::buildPlanes(QVBoxLayout* layout) {
  auto* group = new QGroupBox(tr("Clip planes"), this);
  auto* v = new QVBoxLayout(group);
  clipHere_ = new QPushButton(tr("Clip here"), group);
  clipHere_->setObjectName("clipHere");
  clipHere_->setToolTip(
      tr("A plane through the view's centre, facing the camera: the half "
         "beyond the centre stays"));
  list_ = new QListWidget(group);
  list_->setObjectName("clipPlanes");
  list_->setMaximumHeight(6 * list_->fontMetrics().height() + 12);
  enabled_ = new QCheckBox(tr("Enabled"), group);
  enabled_->setObjectName("planeEnabled");
  flip_ = new QPushButton(tr("Flip"), group);
  flip_->setObjectName("flipPlane");
  flip_->setToolTip(tr("Keep the other half"));
  delete_ = new QPushButton(tr("Delete"), group);
  delete_->setObjectName("deletePlane");
  planeSlider_ = newSlider(group, "planeOffset");
  planeSlider_->setToolTip(tr("Moves the plane along its normal"));
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(enabled_);
  buttons->addWidget(flip_);
  buttons->addWidget(delete_);
  v->addWidget(clipHere_, 0, Qt::AlignLeft);
  v->addWidget(list_);
  v->addLayout(buttons);
  auto* position = new QHBoxLayout;
  position->addWidget(new QLabel(tr("Position"), group));
  position->addWidget(planeSlider_, 1);
  v->addLayout(position);
  layout->addWidget(group);

  connect(clipHere_, &QPushButton::clicked, this, [this] { emit clipHereRequested(); });
  connect(list_, &QListWidget::currentRowChanged, this, [this] {
    if (!updating_) showSelectedPlane();
  });
  connect(enabled_, &QCheckBox::toggled, this, [this](bool on) {
    const int i = selectedPlane();
    if (updating_ || i < 0) return;
    planes_[std::size_t(i)].enabled = on;
    showPlanes();
    edited();
  });
  connect(flip_, &QPushButton::clicked, this, [this] {
    const int i = selectedPlane();
    if (i < 0) return;
    planes_[std::size_t(i)].p = -planes_[std::size_t(i)].p;
    showPlanes();
    edited();
  });
  connect(delete_, &QPushButton::clicked, this, [this] {
    const int i = selectedPlane();
    if (i < 0) return;
    planes_.erase(planes_.begin() + i);
    showPlanes();
    if (!planes_.empty()) list_->setCurrentRow(std::min(i, int(planes_.size()) - 1));
    edited();
  });
  connect(planeSlider_, &QSlider::valueChanged, this, [this](int pos) {
    const int i = selectedPlane();
    if (updating_ || i < 0) return;
    glm::dvec4& p = planes_[std::size_t(i)].p;
    const auto [lo, hi] = planeTravel(glm::dvec3(p));
    p.w = valueAt(pos, lo, hi);
    updating_ = true;
    list_->item(i)->setText(planeText(p, planes_[std::size_t(i)].enabled));
    updating_ = false;
    edited(planeSlider_->isSliderDown());
  });
  connect(planeSlider_, &QSlider::sliderReleased, this, [this] { edited(false); });
}

void CuttingPanel::setVolumeBox(glm::dvec3 lo, glm::dvec3 hi) {
  boxLo_ = lo;
  boxHi_ = hi;
  cropBox_ = {lo, hi};
  showCrop();
  showSelectedPlane();
}

void CuttingPanel::setClip(const Clip& clip, const std::vector<glm::dvec4>& disabled) {
  cropBox_ = clip.box ? *clip.box : CropBox{boxLo_, boxHi_};
  {
    const QSignalBlocker block(capped_);
    capped_->setChecked(clip.capped);
  }
  planes_.clear();
  for (const glm::dvec4& p : clip.planes) planes_.push_back({p, true});
  for (const glm::dvec4& p : disabled) planes_.push_back({p, false});
  showCrop();
  showPlanes();
  if (!planes_.empty()) {
    updating_ = true;
    list_->setCurrentRow(0);
    updating_ = false;
    showSelectedPlane();
  }
}

Clip CuttingPanel::clip() const {
  Clip c;
  if (!(cropBox_ == CropBox{boxLo_, boxHi_})) c.box = cropBox_;
  for (const Plane& p : planes_)
    if (p.enabled) c.planes.push_back(p.p);
  c.capped = capped_->isChecked();
  return c;
}

std::vector<glm::dvec4> CuttingPanel::disabledPlanes() const {
  std::vector<glm::dvec4> out;
  for (const Plane& p : planes_)
    if (!p.enabled) out.push_back(p.p);
  return out;
}

void CuttingPanel::addPlane(glm::dvec4 plane) {
  if (planeCount() >= kMaxClipPlanes) return;
  planes_.push_back({plane, true});
  showPlanes();
  list_->setCurrentRow(planeCount() - 1);
  edited();
}

int CuttingPanel::selectedPlane() const {
  const int i = list_->currentRow();
  return i >= 0 && i < planeCount() ? i : -1;
}

void CuttingPanel::cropMoved(int axis, bool high, int position) {
  if (updating_) return;
  const double v = valueAt(position, boxLo_[axis], boxHi_[axis]);
  // The other side is pushed along, so the box never turns inside out.
  if (high) {
    cropBox_.hi[axis] = v;
    cropBox_.lo[axis] = std::min(cropBox_.lo[axis], v);
  } else {
    cropBox_.lo[axis] = v;
    cropBox_.hi[axis] = std::max(cropBox_.hi[axis], v);
  }
  showCrop();
  edited(crop_[axis][high ? 1 : 0]->isSliderDown());
}

void CuttingPanel::moveCropFace(int axis, bool high, double value, bool dragging) {
  if (axis < 0 || axis > 2 || !std::isfinite(value)) return;
  const double lo = boxLo_[axis], hi = boxHi_[axis], thinnest = (hi - lo) / kSteps;
  double& face = high ? cropBox_.hi[axis] : cropBox_.lo[axis];
  double& other = high ? cropBox_.lo[axis] : cropBox_.hi[axis];
  if (high)
    face = std::clamp(value, std::min(other + thinnest, hi), hi);
  else
    face = std::clamp(value, lo, std::max(other - thinnest, lo));
  // An opposite face outside the volume (from a session) is pushed along, as the sliders do.
  if (high)
    other = std::min(other, face);
  else
    other = std::max(other, face);
  showCrop();
  edited(dragging);
}

void CuttingPanel::showCrop() {
  const bool was = updating_;
  updating_ = true;
  for (int a = 0; a < 3; ++a) {
    crop_[a][0]->setValue(positionOf(cropBox_.lo[a], boxLo_[a], boxHi_[a]));
    crop_[a][1]->setValue(positionOf(cropBox_.hi[a], boxLo_[a], boxHi_[a]));
    cropLabel_[a]->setText(tr("%1 to %2").arg(number(cropBox_.lo[a]), number(cropBox_.hi[a])));
  }
  updating_ = was;
}

void CuttingPanel::showPlanes() {
  const bool was = updating_;
  updating_ = true;
  const int selected = list_->currentRow();
  list_->clear();
  for (const Plane& p : planes_) list_->addItem(planeText(p.p, p.enabled));
  if (selected >= 0 && selected < planeCount()) list_->setCurrentRow(selected);
  clipHere_->setEnabled(planeCount() < kMaxClipPlanes);
  updating_ = was;
  showSelectedPlane();
}

void CuttingPanel::showSelectedPlane() {
  const int i = selectedPlane();
  const bool any = i >= 0;
  for (QWidget* w : {static_cast<QWidget*>(enabled_), static_cast<QWidget*>(flip_),
                     static_cast<QWidget*>(delete_), static_cast<QWidget*>(planeSlider_)})
    w->setEnabled(any);
  if (!any) return;
  const bool was = updating_;
  updating_ = true;
  const Plane& p = planes_[std::size_t(i)];
  enabled_->setChecked(p.enabled);
  const auto [lo, hi] = planeTravel(glm::dvec3(p.p));
  planeSlider_->setValue(positionOf(p.p.w, lo, hi));
  updating_ = was;
}

std::pair<double, double> CuttingPanel::planeTravel(glm::dvec3 n) const {
  double lo = INFINITY, hi = -INFINITY;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner((c & 1) ? boxHi_.x : boxLo_.x, (c & 2) ? boxHi_.y : boxLo_.y,
                            (c & 4) ? boxHi_.z : boxLo_.z);
    const double d = glm::dot(n, corner);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return {lo, hi};
}

void CuttingPanel::edited(bool dragging) {
  if (!updating_) emit clipChanged(dragging);
}

}  // namespace voxplore::widgets
