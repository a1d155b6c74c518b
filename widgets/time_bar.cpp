#include "time_bar.h"

#include <QCheckBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSlider>
#include <QSpinBox>
#include <QStyle>
#include <QToolButton>
#include <algorithm>

namespace voxplore::widgets {

TimeBar::TimeBar(QWidget* parent) : QWidget(parent) {
  setObjectName("timeBar");
  auto* row = new QHBoxLayout(this);
  row->setContentsMargins(4, 2, 4, 2);
  play_ = new QToolButton(this);
  play_->setObjectName("timePlay");
  play_->setCheckable(true);
  play_->setIcon(style()->standardIcon(QStyle::SP_MediaPlay));
  play_->setToolTip(tr("Play or pause the time series"));
  slider_ = new QSlider(Qt::Horizontal, this);
  slider_->setObjectName("timeSlider");
  slider_->setToolTip(tr("The time step"));
  slider_->setPageStep(1);
  label_ = new QLabel(this);
  label_->setObjectName("timeLabel");
  label_->setMinimumWidth(label_->fontMetrics().horizontalAdvance("step 00000 of 00000"));
  fps_ = new QSpinBox(this);
  fps_->setObjectName("timeFps");
  fps_->setRange(1, 60);
  fps_->setValue(10);
  fps_->setSuffix(tr(" fps"));
  fps_->setToolTip(tr("Steps per second while playing (fewer when a step takes longer to load)"));
  allSteps_ = new QCheckBox(tr("Range over all steps"), this);
  allSteps_->setObjectName("timeAllSteps");
  allSteps_->setToolTip(
      tr("Base the histogram and the transfer function's value range (presets, legend) on every "
         "step of the series, not only the step shown (the steps are read in the "
         "background)"));
  row->addWidget(play_);
  row->addWidget(slider_, 1);
  row->addWidget(label_);
  row->addWidget(fps_);
  row->addWidget(allSteps_);
  connect(allSteps_, &QCheckBox::toggled, this, &TimeBar::allStepsToggled);
  connect(slider_, &QSlider::valueChanged, this, [this](int v) { emit stepRequested(v); });
  connect(play_, &QToolButton::toggled, this, &TimeBar::setPlaying);
  connect(fps_, &QSpinBox::valueChanged, this, [this](int f) { timer_.setInterval(1000 / f); });
  connect(&timer_, &QTimer::timeout, this, &TimeBar::tick);
  timer_.setInterval(1000 / fps_->value());
  setSteps(1, 0);
}

void TimeBar::setSteps(int steps, int step) {
  setPlaying(false);
  const QSignalBlocker block(slider_);
  slider_->setRange(0, std::max(0, steps - 1));
  slider_->setValue(step);
  setShownStep(step);
}

int TimeBar::steps() const {
  return slider_->maximum() + 1;
}

int TimeBar::step() const {
  return slider_->value();
}

void TimeBar::setStep(int step) {
  slider_->setValue(step);
}

void TimeBar::setShownStep(int step) {
  label_->setText(tr("step %1 of %2").arg(step).arg(steps()));
}

void TimeBar::setPlaying(bool on) {
  if (on == timer_.isActive()) return;
  if (on)
    timer_.start();
  else
    timer_.stop();
  const QSignalBlocker block(play_);
  play_->setChecked(on);
  play_->setIcon(style()->standardIcon(on ? QStyle::SP_MediaPause : QStyle::SP_MediaPlay));
}

bool TimeBar::allSteps() const {
  return allSteps_->isChecked();
}

void TimeBar::setAllSteps(bool on) {
  const QSignalBlocker block(allSteps_);
  allSteps_->setChecked(on);
}

int TimeBar::fps() const {
  return fps_->value();
}

void TimeBar::setFps(int fps) {
  fps_->setValue(fps);
}

}  // namespace voxplore::widgets
