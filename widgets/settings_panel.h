// Render settings: the render mode (DVR, MIP, MinIP, average, isosurface with its value and
// opacity), the quality preset and its
// parameters (step, early termination, delta_p, pre-integration), progressive time budget, pause,
// threads, and the instruction set in use.
#pragma once

#include <QWidget>

#include "bvh/bvh.h"
#include "render/frame.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSpinBox;

namespace voxplore::widgets {

struct RenderSettings {
  Sampling sampling;
  int threads = 0;
  double timeBudgetMs = 0.0;
  int refinementPasses = 0;  ///< jittered passes averaged after the full-resolution one
  int leafSize =
      kDefaultLeafSize;  ///< BVH leaf bricks of leafSize^3 cells (a change rebuilds the BVH)
  bool paused = false;
  RenderMode mode = RenderMode::Dvr;  ///< what a ray computes (docs/rendering-model.md, section 10)
  Isosurface iso;                     ///< the isosurface mode's value and opacity (section 11)
};

class RenderSettingsPanel : public QWidget {
  Q_OBJECT

 public:
  explicit RenderSettingsPanel(QWidget* parent = nullptr);
  void setSettings(const RenderSettings& s);  ///< no signal
  RenderSettings settings() const;
  void setInstructionSet(const QString& name);
  /// A note under the step (docs/rendering-model.md, section 8: the step raised to what this
  /// volume allows); "" hides it.
  void setStepNote(const QString& note);
  QString stepNote() const;
  /// The frame's reference length u: differential sampling starts at dtMin = u/4, dtMax = 4u.
  void setReferenceLength(double u);
  /// The volume's value range: the isovalue's range and step.
  void setValueRange(double lo, double hi);
  QComboBox* presetBox() const { return preset_; }
  QComboBox* modeBox() const { return mode_; }
  QDoubleSpinBox* isoValueBox() const { return isoValue_; }
  QDoubleSpinBox* stepBox() const { return step_; }

 signals:
  void settingsChanged(const voxplore::widgets::RenderSettings& settings);

 private:
  void emitChanged();
  void updatePreset();  ///< shows the preset the sampling matches, else "custom"
  void updateEnabled();
  QComboBox *mode_, *preset_;
  QDoubleSpinBox *step_, *termination_, *deltaP_, *budget_, *rda_, *dtMin_, *dtMax_;
  QDoubleSpinBox *isoValue_, *isoOpacity_;
  QCheckBox *preIntegration_, *paused_, *differential_;
  QComboBox* leafSize_;
  double u_ = 1.0;
  QSpinBox *threads_, *refinement_;
  QLabel* simd_;
  QLabel* stepNote_;
  Sampling sampling_;  ///< exact values (the spin boxes show them rounded)
  Isosurface iso_;     ///< exact values, as sampling_
  bool updating_ = false;
};

}  // namespace voxplore::widgets
