// The transfer-function editor's toolbar, two rows above the editor: the preset box (showing the
// preset the transfer function is, or "custom" once edited), log or linear histogram, a global
// opacity scale, undo/redo, load/save as JSON; the value range shown (a zoom), and numeric entry
// of the selected opacity point.
#pragma once

#include <QWidget>

#include "core/volume.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;

namespace voxplore::widgets {

class TransferFunctionEditor;

class TransferFunctionToolbar : public QWidget {
  Q_OBJECT

 public:
  /// A toolbar acting on `editor` (which it does not own).
  explicit TransferFunctionToolbar(TransferFunctionEditor* editor, QWidget* parent = nullptr);

  /// The volume's histogram: the editor draws it; its range is the presets' and the zoom's.
  void setHistogram(const Histogram& histogram);
  /// The name of the preset the editor's transfer function is, or "custom".
  QString activePreset() const;
  QComboBox* presetBox() const { return preset_; }
  QCheckBox* logBox() const { return log_; }
  /// Replaces the editor's transfer function by a file's (undoable); false on failure, after
  /// errorOccurred.
  bool loadFrom(const QString& path);
  /// Writes the editor's transfer function; false on failure, after errorOccurred.
  bool saveTo(const QString& path);

  /// The text of the preset box's last entry, shown when no preset matches.
  static QString customName();

 signals:
  /// One sentence for the user.
  void errorOccurred(const QString& message);
  /// A success worth a line in the status bar ("Loaded tf.json").
  void message(const QString& text);

 private:
  void showPreset();  ///< selects the preset the editor's TF matches, else "custom"
  void showPoint();   ///< the selected point's value and opacity in the boxes

  TransferFunctionEditor* editor_;
  QComboBox* preset_;
  QCheckBox* log_;
  QDoubleSpinBox *opacityScale_, *zoomLo_, *zoomHi_, *pointValue_, *pointOpacity_;
  double lo_ = 0.0, hi_ = 1.0;  ///< the data range the presets are mapped onto
};

}  // namespace voxplore::widgets
