// The time bar of a series (io/time_series.h): a slider over the steps, the step's label,
// play/pause, the frame rate, and whether the histogram and value range are the step's or all
// steps'. It only shows and asks; the window loads the steps.
#pragma once

#include <QTimer>
#include <QWidget>

class QCheckBox;
class QLabel;
class QSlider;
class QSpinBox;
class QToolButton;

namespace voxplore::widgets {

class TimeBar : public QWidget {
  Q_OBJECT

 public:
  explicit TimeBar(QWidget* parent = nullptr);

  /// A series of `steps` steps, at `step`; stops playing.
  void setSteps(int steps, int step);
  int steps() const;
  /// The step the slider is at (asked for, perhaps not shown yet).
  int step() const;
  /// Moves the slider to `step` as the user would: stepRequested follows when it changes.
  void setStep(int step);
  /// The step on screen (the label says "step 3 of 10").
  void setShownStep(int step);

  bool playing() const { return timer_.isActive(); }
  void setPlaying(bool on);
  /// Frames per second while playing (1 to 60).
  int fps() const;
  void setFps(int fps);

  /// "Range over all steps": the histogram and value range over every step, not the shown one.
  bool allSteps() const;
  /// Sets the box without allStepsToggled (a session opening).
  void setAllSteps(bool on);

  QSlider* slider() const { return slider_; }
  QCheckBox* allStepsBox() const { return allSteps_; }
  QToolButton* playButton() const { return play_; }
  QSpinBox* fpsBox() const { return fps_; }

 signals:
  /// The user (or setStep) asked for another step.
  void stepRequested(int step);
  /// While playing, once per frame: time for the next step.
  void tick();
  /// The user switched "Range over all steps".
  void allStepsToggled(bool on);

 private:
  QSlider* slider_;
  QLabel* label_;
  QToolButton* play_;
  QSpinBox* fps_;
  QCheckBox* allSteps_;
  QTimer timer_;
};

}  // namespace voxplore::widgets
