#include "lighting_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>

namespace voxplore::widgets {

namespace {
QDoubleSpinBox* makeSpin(QWidget* parent, const char* name, double lo, double hi, double step,
                         int decimals) {
  auto* s = new QDoubleSpinBox(parent);
  s->setObjectName(name);
  s->setRange(lo, hi);
  s->setSingleStep(step);
  s->setDecimals(decimals);
  s->setKeyboardTracking(false);
  return s;
}
}  // namespace

LightingPanel::LightingPanel(QWidget* parent) : QWidget(parent) {
  auto* form = new QFormLayout(this);
  mode_ = new QComboBox(this);
  mode_->setObjectName("mode");
  mode_->addItems({tr("Off"), tr("Diffuse"), tr("Phong")});
  ka_ = makeSpin(this, "ka", 0, 1, 0.05, 3);
  kd_ = makeSpin(this, "kd", 0, 1, 0.05, 3);
  ks_ = makeSpin(this, "ks", 0, 1, 0.05, 3);
  shininess_ = makeSpin(this, "shininess", 1, 1024, 1, 1);
  headlight_ = new QCheckBox(tr("Headlight"), this);
  headlight_->setObjectName("headlight");
  azimuth_ = makeSpin(this, "azimuth", -180, 180, 5, 1);
  elevation_ = makeSpin(this, "elevation", -90, 90, 5, 1);
  form->addRow(tr("Lighting"), mode_);
  form->addRow(tr("Ambient ka"), ka_);
  form->addRow(tr("Diffuse kd"), kd_);
  form->addRow(tr("Specular ks"), ks_);
  form->addRow(tr("Shininess"), shininess_);
  form->addRow(headlight_);
  form->addRow(tr("Light azimuth"), azimuth_);
  form->addRow(tr("Light elevation"), elevation_);
  setLighting(Lighting{});
  connect(mode_, &QComboBox::currentIndexChanged, this, [this] { emitChanged(); });
  for (QDoubleSpinBox* s : {ka_, kd_, ks_, shininess_, azimuth_, elevation_})
    connect(s, &QDoubleSpinBox::valueChanged, this, [this] { emitChanged(); });
  connect(headlight_, &QCheckBox::toggled, this, [this] { emitChanged(); });
}

QDoubleSpinBox* LightingPanel::spin(const char* name) const {
  return findChild<QDoubleSpinBox*>(name);
}

void LightingPanel::setLighting(const Lighting& l) {
  updating_ = true;
  mode_->setCurrentIndex(int(l.mode));
  ka_->setValue(l.ka);
  kd_->setValue(l.kd);
  ks_->setValue(l.ks);
  shininess_->setValue(l.shininess);
  headlight_->setChecked(l.headlight);
  azimuth_->setValue(l.azimuth);
  elevation_->setValue(l.elevation);
  updating_ = false;
  updateEnabled();
}

Lighting LightingPanel::lighting() const {
  Lighting l;
  l.mode = LightingMode(mode_->currentIndex());
  l.ka = ka_->value();
  l.kd = kd_->value();
  l.ks = ks_->value();
  l.shininess = shininess_->value();
  l.headlight = headlight_->isChecked();
  l.azimuth = azimuth_->value();
  l.elevation = elevation_->value();
  return l;
}

void LightingPanel::updateEnabled() {
  const bool on = mode_->currentIndex() != 0;
  for (QWidget* w :
       {static_cast<QWidget*>(ka_), static_cast<QWidget*>(kd_), static_cast<QWidget*>(headlight_)})
    w->setEnabled(on);
  ks_->setEnabled(mode_->currentIndex() == 2);
  shininess_->setEnabled(mode_->currentIndex() == 2);
  azimuth_->setEnabled(on && !headlight_->isChecked());
  elevation_->setEnabled(on && !headlight_->isChecked());
}

void LightingPanel::emitChanged() {
  updateEnabled();
  if (!updating_) emit lightingChanged(lighting());
}

}  // namespace voxplore::widgets
