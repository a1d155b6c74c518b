// The window's time series (io/time_series.h): the time bar, steps loaded in the background
// (the step before stays on screen until the new one's BVH is built), read-ahead while playing,
// and the step in the session.
#include <QDockWidget>
#include <QToolBar>

#include "main_window.h"
#include "settings_panel.h"
#include "step_loader.h"
#include "tf_toolbar.h"
#include "time_bar.h"

namespace voxplore::app {

namespace {
QString qs(const std::string& s) {
  return QString::fromStdString(s);
}
}  // namespace

void MainWindow::buildTimeBar() {
  steps_ = new StepLoader(this);
  connect(steps_, &StepLoader::stepReady, this, &MainWindow::stepLoaded);
  timeBar_ = new widgets::TimeBar(this);
  timeToolBar_ = new QToolBar(tr("Time"), this);
  timeToolBar_->setObjectName("timeToolBar");
  timeToolBar_->setMovable(false);
  timeToolBar_->addWidget(timeBar_);
  addToolBar(Qt::BottomToolBarArea, timeToolBar_);
  timeToolBar_->setVisible(false);  // shown for series only
  connect(timeBar_, &widgets::TimeBar::stepRequested, this,
          [this](int t) { setTimeStep(std::size_t(t)); });
  connect(timeBar_, &widgets::TimeBar::tick, this, [this] {
    // The next step once the one asked for is on screen: a slow step slows the playing down
    // rather than queueing steps.
    if (steps_->busy() || timeSteps_ <= 1) return;
    timeBar_->setStep(int((shownStep_ + 1) % timeSteps_));
  });
}

void MainWindow::showSeries(const QString& path, const LoadedVolume& r) {
  timeSteps_ = r.timeSteps;
  shownStep_ = r.timeStep;
  steps_->setSeries(path, session_.volume);
  timeBar_->setSteps(int(timeSteps_), int(shownStep_));
  timeToolBar_->setVisible(timeSteps_ > 1);
}

void MainWindow::setTimeStep(std::size_t t) {
  if (!volume_ || timeSteps_ <= 1 || t >= timeSteps_) return;
  if (timeBar_->step() != int(t)) {
    timeBar_->setStep(int(t));  // comes back here through stepRequested
    return;
  }
  if (session_.volume.time != t) {
    session_.volume.time = t;
    markModified();
    updateTitle();
  }
  if (t == shownStep_ && !steps_->busy()) return;
  steps_->request(t, leafSize_);
}

void MainWindow::stepLoaded(const LoadedStep& r) {
  if (state_ != WindowState::Ready) {
    // A BVH rebuild of the step shown is running: this step is asked for again after it.
    return;
  }
  if (!r.error.empty()) {
    timeBar_->setPlaying(false);
    setStatus(StatusKind::Error, tr("Time step %1: %2").arg(r.step).arg(qs(r.error)));
    emit errorShown(qs(r.error));
    return;
  }
  useRenderer(r.renderer, r.volume);  // the step before stayed on screen until now
  shownStep_ = r.step;
  timeBar_->setShownStep(int(r.step));
  tfToolbar_->setHistogram(r.histogram);
  settings_->setValueRange(volume_->minValue(), volume_->maxValue());
  for (widgets::SliceView* s : slices_) s->setVolume(volume_);  // the crosshair stays
  requestRender();
  if (timeBar_->playing())
    steps_->readAhead((r.step + 1) % timeSteps_, leafSize_, volume_->bytes());
  // The slider moved on meanwhile: the step it is at follows.
  if (timeBar_->step() != int(shownStep_)) setTimeStep(std::size_t(timeBar_->step()));
  emit timeStepShown(int(r.step));
}

void MainWindow::timeStepAfterRebuild() {
  if (timeSteps_ > 1 && timeBar_->step() != int(shownStep_))
    setTimeStep(std::size_t(timeBar_->step()));
}

}  // namespace voxplore::app
