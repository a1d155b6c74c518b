#include "settings_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QSpinBox>
#include <thread>

#include "render/quality.h"

namespace voxplore::widgets {

RenderSettingsPanel::RenderSettingsPanel(QWidget* parent) : QWidget(parent) {
  auto* form = new QFormLayout(this);
  preset_ = new QComboBox(this);
  preset_->setObjectName("preset");
  for (const std::string& n : qualityPresetNames()) preset_->addItem(QString::fromStdString(n));
  preset_->addItem(tr("custom"));
  step_ = new QDoubleSpinBox(this);
  step_->setObjectName("step");
  step_->setDecimals(4);
  step_->setRange(0.001, 16);
  step_->setSingleStep(0.05);
  termination_ = new QDoubleSpinBox(this);
  termination_->setObjectName("earlyTermination");
  termination_->setDecimals(5);
  termination_->setRange(0, 0.5);
  termination_->setSingleStep(0.001);
  deltaP_ = new QDoubleSpinBox(this);
  deltaP_->setObjectName("deltaP");
  deltaP_->setDecimals(5);
  deltaP_->setRange(0, 0.1);
  deltaP_->setSingleStep(0.001);
  preIntegration_ = new QCheckBox(tr("Pre-integration"), this);
  preIntegration_->setObjectName("preIntegration");
  threads_ = new QSpinBox(this);
  threads_->setObjectName("threads");
  threads_->setRange(0, 1024);
  threads_->setSpecialValueText(tr("all cores (%1)").arg(std::thread::hardware_concurrency()));
  budget_ = new QDoubleSpinBox(this);
  budget_->setObjectName("timeBudget");
  budget_->setRange(0, 600000);
  budget_->setDecimals(0);
  budget_->setSuffix(tr(" ms"));
  budget_->setSpecialValueText(tr("none"));
  refinement_ = new QSpinBox(this);
  refinement_->setObjectName("refinementPasses");
  refinement_->setRange(0, 256);
  refinement_->setSpecialValueText(tr("none"));
  refinement_->setToolTip(tr("Jittered passes averaged after the full-resolution pass"));
  paused_ = new QCheckBox(tr("Pause rendering"), this);
  paused_->setObjectName("paused");
  simd_ = new QLabel(this);
  simd_->setObjectName("simd");
  form->addRow(tr("Quality"), preset_);
  form->addRow(tr("Step (voxels)"), step_);
  form->addRow(tr("Early termination"), termination_);
  form->addRow(tr("delta_p"), deltaP_);
  form->addRow(preIntegration_);
  form->addRow(tr("Refinement passes"), refinement_);
  form->addRow(tr("Time budget"), budget_);
  form->addRow(paused_);
  form->addRow(tr("Threads"), threads_);
  form->addRow(tr("Instruction set"), simd_);
  RenderSettings d;
  applyQuality(qualityPreset("default"), d.sampling);
  setSettings(d);
  connect(preset_, &QComboBox::currentIndexChanged, this, [this](int i) {
    if (updating_ || i >= int(qualityPresetNames().size())) return;
    RenderSettings s = settings();
    applyQuality(qualityPreset(qualityPresetNames()[std::size_t(i)]), s.sampling);
    setSettings(s);
    emitChanged();
  });
  // A spin box the user edits sets its own field; the others keep their exact values.
  auto edited = [this](QDoubleSpinBox* box, double Sampling::*field) {
    connect(box, &QDoubleSpinBox::valueChanged, this, [this, field](double v) {
      if (updating_) return;
      sampling_.*field = v;
      updatePreset();
      emitChanged();
    });
  };
  edited(step_, &Sampling::step);
  edited(termination_, &Sampling::earlyTermination);
  edited(deltaP_, &Sampling::deltaP);
  connect(budget_, &QDoubleSpinBox::valueChanged, this, [this] { emitChanged(); });
  connect(preIntegration_, &QCheckBox::toggled, this, [this](bool on) {
    if (updating_) return;
    sampling_.preIntegration = on;
    updatePreset();
    emitChanged();
  });
  connect(paused_, &QCheckBox::toggled, this, [this] { emitChanged(); });
  connect(threads_, &QSpinBox::valueChanged, this, [this] { emitChanged(); });
  connect(refinement_, &QSpinBox::valueChanged, this, [this] { emitChanged(); });
}

void RenderSettingsPanel::updatePreset() {
  int match = preset_->count() - 1;  // custom
  const auto names = qualityPresetNames();
  for (std::size_t i = 0; i < names.size(); ++i) {
    Sampling p = sampling_;
    applyQuality(qualityPreset(names[i]), p);
    if (p == sampling_) match = int(i);
  }
  const bool was = updating_;
  updating_ = true;
  preset_->setCurrentIndex(match);
  updating_ = was;
}

void RenderSettingsPanel::setSettings(const RenderSettings& s) {
  updating_ = true;
  sampling_ = s.sampling;
  step_->setValue(s.sampling.step);
  termination_->setValue(s.sampling.earlyTermination);
  deltaP_->setValue(s.sampling.deltaP);
  preIntegration_->setChecked(s.sampling.preIntegration);
  threads_->setValue(s.threads);
  refinement_->setValue(s.refinementPasses);
  budget_->setValue(s.timeBudgetMs);
  paused_->setChecked(s.paused);
  updatePreset();
  updating_ = false;
}

RenderSettings RenderSettingsPanel::settings() const {
  RenderSettings s;
  s.sampling = sampling_;
  s.threads = threads_->value();
  s.refinementPasses = refinement_->value();
  s.timeBudgetMs = budget_->value();
  s.paused = paused_->isChecked();
  return s;
}

void RenderSettingsPanel::setInstructionSet(const QString& name) {
  simd_->setText(name);
}

void RenderSettingsPanel::emitChanged() {
  if (!updating_) emit settingsChanged(settings());
}

}  // namespace voxplore::widgets
