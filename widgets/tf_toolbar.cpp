#include "tf_toolbar.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QToolButton>
#include <QVBoxLayout>

#include "tf_editor.h"

namespace voxplore::widgets {

namespace {

/// A spin box for data values: any double, four decimals, a width that does not follow its
/// huge range (Qt sizes spin boxes for their longest value).
QDoubleSpinBox* valueBox(QWidget* parent, const char* name, const QString& prefix = {}) {
  auto* b = new QDoubleSpinBox(parent);
  b->setObjectName(name);
  b->setRange(-1e30, 1e30);
  b->setDecimals(4);
  b->setKeyboardTracking(false);
  b->setPrefix(prefix);
  b->setMinimumWidth(70);
  b->setMaximumWidth(140);
  return b;
}

QToolButton* button(QWidget* parent, const QString& text, const QString& tip) {
  auto* b = new QToolButton(parent);
  b->setText(text);
  b->setToolTip(tip);
  return b;
}

}  // namespace

QString TransferFunctionToolbar::customName() {
  return tr("custom");
}

TransferFunctionToolbar::TransferFunctionToolbar(TransferFunctionEditor* editor, QWidget* parent)
    : QWidget(parent), editor_(editor) {
  preset_ = new QComboBox(this);
  preset_->setObjectName("tfPreset");
  preset_->setToolTip(tr("Transfer-function preset"));
  for (const std::string& n : presetNames()) preset_->addItem(QString::fromStdString(n));
  preset_->addItem(customName());
  log_ = new QCheckBox(tr("Log histogram"), this);
  log_->setObjectName("tfLog");
  log_->setChecked(editor_->logHistogram());
  opacityScale_ = new QDoubleSpinBox(this);
  opacityScale_->setObjectName("opacityScale");
  opacityScale_->setRange(0.01, 100);
  opacityScale_->setValue(1.0);
  opacityScale_->setDecimals(2);
  opacityScale_->setSingleStep(0.1);
  opacityScale_->setPrefix(tr("opacity \u00d7"));
  opacityScale_->setToolTip(tr("Multiplies every opacity when you press Enter"));
  zoomLo_ = valueBox(this, "zoomLo");
  zoomHi_ = valueBox(this, "zoomHi");
  zoomLo_->setToolTip(tr("The lowest value shown"));
  zoomHi_->setToolTip(tr("The highest value shown"));
  pointValue_ = valueBox(this, "pointValue", tr("point "));
  pointOpacity_ = new QDoubleSpinBox(this);
  pointOpacity_->setObjectName("pointOpacity");
  pointOpacity_->setRange(0, 1);
  pointOpacity_->setDecimals(4);
  pointOpacity_->setSingleStep(0.01);
  pointOpacity_->setKeyboardTracking(false);
  pointOpacity_->setPrefix(tr("opacity "));
  pointValue_->setEnabled(false);
  pointOpacity_->setEnabled(false);
  auto* undo = button(this, tr("Undo"), tr("Undo the last transfer-function edit"));
  auto* redo = button(this, tr("Redo"), tr("Redo the edit undone"));
  auto* load = button(this, tr("Load..."), tr("Load a transfer function (JSON)"));
  auto* save = button(this, tr("Save..."), tr("Save the transfer function (JSON)"));

  // Two rows, so the dock fits a narrow window.
  auto* rows = new QVBoxLayout(this);
  rows->setContentsMargins(0, 0, 0, 0);
  rows->setSpacing(2);
  auto* top = new QHBoxLayout;
  top->addWidget(preset_);
  top->addWidget(log_);
  top->addWidget(opacityScale_);
  top->addStretch(1);
  top->addWidget(undo);
  top->addWidget(redo);
  top->addWidget(load);
  top->addWidget(save);
  auto* bottom = new QHBoxLayout;
  bottom->addWidget(new QLabel(tr("values"), this));
  bottom->addWidget(zoomLo_);
  bottom->addWidget(zoomHi_);
  bottom->addSpacing(8);
  bottom->addWidget(pointValue_);
  bottom->addWidget(pointOpacity_);
  bottom->addStretch(1);
  rows->addLayout(top);
  rows->addLayout(bottom);

  connect(preset_, &QComboBox::activated, this, [this](int i) {
    const auto names = presetNames();
    if (i < 0 || i >= int(names.size())) {
      showPreset();  // "custom" is what an edit makes, not a choice
      return;
    }
    TransferFunction tf = preset(names[std::size_t(i)], lo_, hi_);
    tf.referenceLength = editor_->transferFunction().referenceLength;
    editor_->setTransferFunction(tf);
  });
  connect(log_, &QCheckBox::toggled, editor_, &TransferFunctionEditor::setLogHistogram);
  connect(editor_, &TransferFunctionEditor::selectionChanged, this, [this] { showPoint(); });
  auto changed = [this] {
    showPoint();
    showPreset();
  };
  connect(editor_, &TransferFunctionEditor::transferFunctionChanged, this, changed);
  connect(editor_, &TransferFunctionEditor::transferFunctionReset, this, changed);
  // Each box sets its own field; the other keeps its exact value (the boxes show it rounded).
  connect(pointValue_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
    const int i = editor_->selectedOpacityPoint();
    if (i >= 0)
      editor_->setOpacityPoint(i, v, editor_->transferFunction().opacity[std::size_t(i)].opacity);
  });
  connect(pointOpacity_, &QDoubleSpinBox::valueChanged, this, [this](double a) {
    const int i = editor_->selectedOpacityPoint();
    if (i >= 0)
      editor_->setOpacityPoint(i, editor_->transferFunction().opacity[std::size_t(i)].value, a);
  });
  connect(opacityScale_, &QDoubleSpinBox::editingFinished, this, [this] {
    if (opacityScale_->value() != 1.0) editor_->scaleOpacity(opacityScale_->value());
    opacityScale_->setValue(1.0);
  });
  auto applyZoom = [this] { editor_->setZoom(zoomLo_->value(), zoomHi_->value()); };
  connect(zoomLo_, &QDoubleSpinBox::valueChanged, this, applyZoom);
  connect(zoomHi_, &QDoubleSpinBox::valueChanged, this, applyZoom);
  connect(undo, &QToolButton::clicked, editor_, &TransferFunctionEditor::undo);
  connect(redo, &QToolButton::clicked, editor_, &TransferFunctionEditor::redo);
  connect(load, &QToolButton::clicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Load transfer function"), {},
                                                      tr("Transfer functions (*.json)"));
    if (!path.isEmpty()) loadFrom(path);
  });
  connect(save, &QToolButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save transfer function"), "tf.json",
                                                      tr("Transfer functions (*.json)"));
    if (!path.isEmpty()) saveTo(path);
  });
  showPreset();
}

void TransferFunctionToolbar::setHistogram(const Histogram& h) {
  lo_ = h.lo;
  hi_ = h.hi;
  editor_->setHistogram(h);
  const QSignalBlocker b1(zoomLo_), b2(zoomHi_);
  zoomLo_->setValue(h.lo);
  zoomHi_->setValue(h.hi);
  showPreset();
}

QString TransferFunctionToolbar::activePreset() const {
  return preset_->currentText();
}

void TransferFunctionToolbar::showPreset() {
  const TransferFunction& tf = editor_->transferFunction();
  const auto names = presetNames();
  int match = int(names.size());  // custom
  for (std::size_t i = 0; i < names.size(); ++i) {
    TransferFunction p = preset(names[i], lo_, hi_);
    p.referenceLength = tf.referenceLength;
    if (p == tf) {
      match = int(i);
      break;
    }
  }
  preset_->setCurrentIndex(match);
}

void TransferFunctionToolbar::showPoint() {
  const int i = editor_->selectedOpacityPoint();
  const auto& pts = editor_->transferFunction().opacity;
  const bool on = i >= 0 && i < int(pts.size());
  pointValue_->setEnabled(on);
  pointOpacity_->setEnabled(on);
  if (!on) return;
  const QSignalBlocker b1(pointValue_), b2(pointOpacity_);
  pointValue_->setValue(pts[std::size_t(i)].value);
  pointOpacity_->setValue(pts[std::size_t(i)].opacity);
}

bool TransferFunctionToolbar::loadFrom(const QString& path) {
  try {
    editor_->setTransferFunction(loadTransferFunction(path.toStdString()));
  } catch (const std::exception& e) {
    emit errorOccurred(QString::fromStdString(e.what()));
    return false;
  }
  emit message(tr("Loaded %1").arg(QFileInfo(path).fileName()));
  return true;
}

bool TransferFunctionToolbar::saveTo(const QString& path) {
  try {
    saveTransferFunction(editor_->transferFunction(), path.toStdString());
  } catch (const std::exception& e) {
    emit errorOccurred(QString::fromStdString(e.what()));
    return false;
  }
  emit message(tr("Saved %1").arg(QFileInfo(path).fileName()));
  return true;
}

}  // namespace voxplore::widgets
