// The transfer-function editor: the volume's histogram (linear or log) behind the opacity curve,
// whose control points are dragged with the mouse (double-click adds, Delete or right-click
// removes, arrow keys nudge the selection), and a colour bar of stops below it (double-click
// adds or recolours a stop, drag moves it, right-click removes). A global opacity scale, a zoom
// onto a sub-range of values, and undo/redo of every edit. Drags emit changes continuously so
// the view re-renders while the user drags.
#pragma once

#include <QList>
#include <QWidget>
#include <vector>

#include "binding.h"
#include "core/transfer_function.h"
#include "core/volume.h"

namespace voxplore::widgets {

class TransferFunctionEditor : public QWidget {
  Q_OBJECT

 public:
  explicit TransferFunctionEditor(QWidget* parent = nullptr);

  /// The data range and histogram drawn behind the curve; resets the zoom.
  void setHistogram(const Histogram& histogram);
  /// The histogram drawn (its lo and hi: the data range the editor spans).
  const Histogram& histogram() const { return histogram_; }
  /// Replaces the TF (an undoable edit unless `resetHistory`).
  void setTransferFunction(const TransferFunction& tf, bool resetHistory = false);
  const TransferFunction& transferFunction() const { return tf_; }

  void setLogHistogram(bool log);
  bool logHistogram() const { return log_; }
  /// Shows values [lo, hi] only (clamped to the data range); setZoom(range of the data) resets.
  void setZoom(double lo, double hi);
  double zoomLo() const { return viewLo_; }
  double zoomHi() const { return viewHi_; }

  /// Multiplies every opacity by `factor` (clamped to [0, 1]); undoable.
  void scaleOpacity(double factor);
  /// Edits by index, for numeric entry and tests; undoable.
  void setOpacityPoint(int index, double value, double opacity);
  void addOpacityPoint(double value, double opacity);
  void removeOpacityPoint(int index);
  void setColorPoint(int index, double value, const glm::dvec3& color);
  void addColorPoint(double value, const glm::dvec3& color);
  void removeColorPoint(int index);

  /// The editor's keys and mouse gestures, for the help's shortcut list.
  static QList<Binding> bindings();

  int selectedOpacityPoint() const { return selected_; }
  bool canUndo() const { return undo_.size() > 1; }
  bool canRedo() const { return !redo_.empty(); }
  void undo();
  void redo();

  /// Widget coordinates of a value / opacity in the curve area (for tests and painting).
  QPointF toWidget(double value, double opacity) const;
  double valueAt(double x) const;
  double opacityAt(double y) const;
  QRect curveArea() const;
  QRect colorBarArea() const;

 signals:
  /// The TF changed; `dragging` while a mouse drag is still in progress.
  void transferFunctionChanged(const voxplore::TransferFunction& tf, bool dragging);
  void selectionChanged(int index);
  /// The TF was replaced with its history (setTransferFunction with resetHistory): not an edit.
  void transferFunctionReset(const voxplore::TransferFunction& tf);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void mouseDoubleClickEvent(QMouseEvent*) override;
  void keyPressEvent(QKeyEvent*) override;

 private:
  void commit();                 ///< the current TF becomes an undo step and is announced
  void announce(bool dragging);  ///< emits transferFunctionChanged
  int opacityPointNear(QPointF p) const;
  int colorPointNear(QPointF p) const;
  void sortPoints();

  TransferFunction tf_;
  Histogram histogram_;
  double dataLo_ = 0.0, dataHi_ = 1.0, viewLo_ = 0.0, viewHi_ = 1.0;
  bool log_ = true;
  int selected_ = -1;
  int dragOpacity_ = -1, dragColor_ = -1;
  bool dragged_ = false;
  std::vector<TransferFunction> undo_, redo_;  ///< undo_.back() is the current state
};

}  // namespace voxplore::widgets
