#include "settings_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLabel>
#include <QSpinBox>
#include <cmath>
#include <thread>
#include <utility>

#include "render/quality.h"

namespace voxplore::widgets {

RenderSettingsPanel::RenderSettingsPanel(QWidget* parent) : QWidget(parent) {
  auto* form = new QFormLayout(this);
  mode_ = new QComboBox(this);
  mode_->setObjectName("renderMode");
  mode_->setToolTip(
      tr("What each ray shows: the volume rendering integral, the largest, smallest or "
         "average value along it, or the lit surface where the field first crosses the "
         "isovalue"));
  for (const auto& [name, mode] :
       {std::pair{tr("DVR"), RenderMode::Dvr}, std::pair{tr("MIP"), RenderMode::Mip},
        std::pair{tr("MinIP"), RenderMode::MinIp}, std::pair{tr("Average"), RenderMode::Average},
        std::pair{tr("Isosurface"), RenderMode::Iso}})
    mode_->addItem(name, int(mode));
  isoValue_ = new QDoubleSpinBox(this);
  isoValue_->setObjectName("isoValue");
  isoValue_->setToolTip(tr("The isosurface's value, in data units"));
  isoValue_->setDecimals(4);
  isoValue_->setRange(0, 1);  // (setValueRange gives the volume's)
  // Its size hint follows the range's widest text: a wide range must not widen the panel.
  isoValue_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
  isoValue_->setMinimumWidth(90);
  isoValue_->setKeyboardTracking(false);
  isoOpacity_ = new QDoubleSpinBox(this);
  isoOpacity_->setObjectName("isoOpacity");
  isoOpacity_->setToolTip(tr("The isosurface's opacity: below 1 the surfaces behind show"));
  isoOpacity_->setDecimals(3);
  isoOpacity_->setRange(0, 1);
  isoOpacity_->setSingleStep(0.05);
  isoOpacity_->setValue(1.0);
  preset_ = new QComboBox(this);
  preset_->setObjectName("preset");
  for (const std::string& n : qualityPresetNames()) preset_->addItem(QString::fromStdString(n));
  preset_->addItem(tr("custom"));
  step_ = new QDoubleSpinBox(this);
  step_->setObjectName("step");
  step_->setDecimals(5);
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
  differential_ = new QCheckBox(tr("Differential sampling"), this);
  differential_->setObjectName("differential");
  differential_->setToolTip(tr("Steps grow with the distance from the eye: dt = rda * t, clamped"));
  rda_ = new QDoubleSpinBox(this);
  rda_->setObjectName("rda");
  rda_->setDecimals(5);
  rda_->setRange(0.00001, 1);
  rda_->setSingleStep(0.0005);
  dtMin_ = new QDoubleSpinBox(this);
  dtMin_->setObjectName("dtMin");
  dtMax_ = new QDoubleSpinBox(this);
  dtMax_->setObjectName("dtMax");
  for (QDoubleSpinBox* b : {dtMin_, dtMax_}) {
    b->setDecimals(5);
    b->setRange(1e-6, 1e6);
    b->setKeyboardTracking(false);
  }
  leafSize_ = new QComboBox(this);
  leafSize_->setObjectName("leafSize");
  for (int l : {2, 4, 8, 16}) leafSize_->addItem(QString::number(l), l);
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
  stepNote_ = new QLabel(this);
  stepNote_->setObjectName("stepNote");
  stepNote_->setWordWrap(true);
  stepNote_->setStyleSheet("color: #b9770e");
  stepNote_->hide();
  form->addRow(tr("Mode"), mode_);
  form->addRow(tr("  Isovalue"), isoValue_);
  form->addRow(tr("  Surface opacity"), isoOpacity_);
  form->addRow(tr("Quality"), preset_);
  form->addRow(tr("Step (voxels)"), step_);
  form->addRow(stepNote_);
  form->addRow(tr("Early termination"), termination_);
  form->addRow(tr("delta_p"), deltaP_);
  form->addRow(preIntegration_);
  form->addRow(differential_);
  form->addRow(tr("  rda"), rda_);
  form->addRow(tr("  dt min"), dtMin_);
  form->addRow(tr("  dt max"), dtMax_);
  form->addRow(tr("BVH leaf size"), leafSize_);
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
  auto differentialEdited = [this] {
    if (updating_) return;
    if (differential_->isChecked()) {
      sampling_.rda = rda_->value();
      sampling_.dtMin = std::min(dtMin_->value(), dtMax_->value());
      sampling_.dtMax = std::max(dtMin_->value(), dtMax_->value());
    } else {
      sampling_.rda = sampling_.dtMin = sampling_.dtMax = 0.0;
    }
    updateEnabled();
    updatePreset();
    emitChanged();
  };
  connect(differential_, &QCheckBox::toggled, this, differentialEdited);
  for (QDoubleSpinBox* b : {rda_, dtMin_, dtMax_})
    connect(b, &QDoubleSpinBox::valueChanged, this, differentialEdited);
  connect(leafSize_, &QComboBox::currentIndexChanged, this, [this] { emitChanged(); });
  connect(mode_, &QComboBox::currentIndexChanged, this, [this] {
    updateEnabled();
    emitChanged();
  });
  connect(isoValue_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
    if (updating_) return;
    iso_.value = v;
    emitChanged();
  });
  connect(isoOpacity_, &QDoubleSpinBox::valueChanged, this, [this](double a) {
    if (updating_) return;
    iso_.opacity = a;
    emitChanged();
  });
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

void RenderSettingsPanel::setReferenceLength(double u) {
  if (!(u > 0)) return;
  u_ = u;
  if (sampling_.rda > 0) return;  // the user's values stay
  const bool was = updating_;
  updating_ = true;
  dtMin_->setValue(0.25 * u);
  dtMax_->setValue(4.0 * u);
  updating_ = was;
}

void RenderSettingsPanel::updateEnabled() {
  for (QWidget* w :
       {static_cast<QWidget*>(rda_), static_cast<QWidget*>(dtMin_), static_cast<QWidget*>(dtMax_)})
    w->setEnabled(differential_->isChecked());
  const bool iso = RenderMode(mode_->currentData().toInt()) == RenderMode::Iso;
  isoValue_->setEnabled(iso);
  isoOpacity_->setEnabled(iso);
}

void RenderSettingsPanel::setValueRange(double lo, double hi) {
  if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return;
  const bool was = updating_;
  updating_ = true;
  isoValue_->setRange(lo, hi);
  isoValue_->setSingleStep(hi > lo ? (hi - lo) / 100.0 : 1.0);
  isoValue_->setValue(iso_.value);  // (shown clamped; the exact value stays)
  updating_ = was;
}

void RenderSettingsPanel::setSettings(const RenderSettings& s) {
  updating_ = true;
  sampling_ = s.sampling;
  differential_->setChecked(s.sampling.rda > 0);
  if (s.sampling.rda > 0) {
    rda_->setValue(s.sampling.rda);
    dtMin_->setValue(s.sampling.dtMin);
    dtMax_->setValue(s.sampling.dtMax);
  } else if (rda_->value() <= 0.00001) {
    rda_->setValue(0.002);
  }
  leafSize_->setCurrentIndex(std::max(0, leafSize_->findData(s.leafSize)));
  mode_->setCurrentIndex(std::max(0, mode_->findData(int(s.mode))));
  iso_ = s.iso;
  isoValue_->setValue(s.iso.value);
  isoOpacity_->setValue(s.iso.opacity);
  updateEnabled();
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
  s.leafSize = leafSize_->currentData().toInt();
  s.timeBudgetMs = budget_->value();
  s.paused = paused_->isChecked();
  s.mode = RenderMode(mode_->currentData().toInt());
  s.iso = iso_;
  return s;
}

void RenderSettingsPanel::setInstructionSet(const QString& name) {
  simd_->setText(name);
}

void RenderSettingsPanel::emitChanged() {
  if (!updating_) emit settingsChanged(settings());
}

void RenderSettingsPanel::setStepNote(const QString& note) {
  stepNote_->setText(note);
  stepNote_->setVisible(!note.isEmpty());
}

QString RenderSettingsPanel::stepNote() const {
  return stepNote_->text();
}

}  // namespace voxplore::widgets
