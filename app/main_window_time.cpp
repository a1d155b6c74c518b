// The window's time series (io/time_series.h): the time bar, steps loaded in the background
// (the step before stays on screen until the new one's BVH is built), read-ahead while playing,
// the step in the session, and the histogram and value range over all steps.
#include <QDockWidget>
#include <QFileInfo>
#include <QFutureWatcher>
#include <QProgressBar>
#include <QPushButton>
#include <QToolBar>
#include <QtConcurrent/QtConcurrentRun>
#include <atomic>

#include "core/error.h"
#include "main_window.h"
#include "settings_panel.h"
#include "step_loader.h"
#include "tf_editor.h"
#include "tf_toolbar.h"
#include "time_bar.h"

namespace voxplore::app {

namespace {
QString qs(const std::string& s) {
  return QString::fromStdString(s);
}
}  // namespace

/// The all-steps range computed off the UI thread; dropped when the window moves on.
struct MainWindow::RangeJob {
  std::string key;
  std::atomic<bool> cancel{false};
  std::atomic<double> progress{0.0};
  SeriesRange result;
  std::string error;  ///< one sentence when it failed
  bool cancelled = false;
};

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
  connect(timeBar_, &widgets::TimeBar::allStepsToggled, this, &MainWindow::setRangeOverAllSteps);
}

void MainWindow::cancelSeriesRangeAsked() {
  if (!rangeJob_) return;  // a load's or a BVH build's Cancel
  cancelSeriesRange();
  timeBar_->setAllSteps(false);
  session_.volume.valueRange = ValueRange::Step;
  setStatus(StatusKind::Info, tr("Range over all steps cancelled"));
  showValueRange();
}

void MainWindow::showSeries(const QString& path, const LoadedVolume& r) {
  timeSteps_ = r.timeSteps;
  shownStep_ = r.timeStep;
  steps_->setSeries(path, session_.volume);
  timeBar_->setSteps(int(timeSteps_), int(shownStep_));
  timeToolBar_->setVisible(timeSteps_ > 1);
  cancelSeriesRange();  // of the series before
  seriesPath_ = path;
  const bool allSteps = session_.volume.valueRange == ValueRange::AllSteps;
  timeBar_->setAllSteps(allSteps);
  if (allSteps && timeSteps_ > 1 && !allStepsRange()) startSeriesRange();
  if (allStepsRange()) showValueRange();  // else the load's histogram stays
}

std::string MainWindow::seriesKey() const {
  const SessionVolume& v = session_.volume;
  return format(seriesPath_.toStdString(), "|", v.dataset, "|", v.series, "|",
                v.channel.value_or(0), "|", v.raw ? "raw" : "");
}

const SeriesRange* MainWindow::allStepsRange() const {
  if (session_.volume.valueRange != ValueRange::AllSteps || timeSteps_ <= 1) return nullptr;
  const auto it = seriesRanges_.find(seriesKey());
  return it == seriesRanges_.end() ? nullptr : &it->second;
}

std::pair<double, double> MainWindow::valueSpan() const {
  if (const SeriesRange* r = allStepsRange()) return {r->lo, r->hi};
  if (!volume_) return {0.0, 1.0};
  return {volume_->minValue(), volume_->maxValue()};
}

void MainWindow::showValueRange() {
  if (!volume_) return;
  const SeriesRange* r = allStepsRange();
  tfToolbar_->setHistogram(r ? r->histogram : windowHistogram(*volume_));
  const auto [lo, hi] = valueSpan();
  settings_->setValueRange(lo, hi);
  if (progressive_) frameChanged();  // the legend's range
}

void MainWindow::setRangeOverAllSteps(bool on) {
  if (timeBar_->allSteps() != on) timeBar_->setAllSteps(on);
  const ValueRange want = on ? ValueRange::AllSteps : ValueRange::Step;
  if (session_.volume.valueRange != want) {
    session_.volume.valueRange = want;
    markModified();
    updateTitle();
  }
  if (!on) cancelSeriesRange();
  if (on && timeSteps_ > 1 && !allStepsRange() && !rangeJob_) startSeriesRange();
  showValueRange();
}

void MainWindow::startSeriesRange() {
  auto job = std::make_shared<RangeJob>();
  job->key = seriesKey();
  rangeJob_ = job;
  LoadOptions o = session_.volume.loadOptions();
  o.time.reset();
  const std::string path = seriesPath_.toStdString();
  const std::size_t steps = timeSteps_;
  setStatus(StatusKind::Info, tr("Range over all steps: reading the %1 steps of %2...")
                                  .arg(steps)
                                  .arg(QFileInfo(seriesPath_).fileName()));
  progress_->setValue(0);
  progress_->setVisible(true);
  cancelLoad_->setVisible(true);
  auto* watcher = new QFutureWatcher<void>(this);
  connect(watcher, &QFutureWatcher<void>::finished, this, [this, watcher, job] {
    watcher->deleteLater();
    if (job != rangeJob_) return;  // cancelled, or another series meanwhile
    rangeJob_.reset();
    const bool busy = state_ == WindowState::Loading || state_ == WindowState::RebuildingBvh;
    progress_->setVisible(busy);
    cancelLoad_->setVisible(busy);
    if (job->cancelled || !job->error.empty()) {
      timeBar_->setAllSteps(false);
      session_.volume.valueRange = ValueRange::Step;
      if (job->cancelled)
        setStatus(StatusKind::Info, tr("Range over all steps cancelled"));
      else
        showError(tr("Range over all steps: %1").arg(qs(job->error)));
      showValueRange();
      return;
    }
    seriesRanges_[job->key] = job->result;
    setStatus(StatusKind::Info, tr("Range over all steps: %1 to %2")
                                    .arg(job->result.lo, 0, 'g', 6)
                                    .arg(job->result.hi, 0, 'g', 6));
    showValueRange();
  });
  watcher->setFuture(QtConcurrent::run([job, path, o, steps] {
    try {
      job->result = seriesRange(path, o, steps, [job](double f) {
        job->progress = f;
        return !job->cancel;
      });
    } catch (const std::bad_alloc&) {
      job->error = "not enough memory to read the steps";
    } catch (const std::exception& e) {
      if (job->cancel)
        job->cancelled = true;
      else
        job->error = e.what();
    }
  }));
}

void MainWindow::cancelSeriesRange() {
  if (!rangeJob_) return;
  // The job stops at its next progress report; its result is dropped (rangeJob_ moved on).
  rangeJob_->cancel = true;
  rangeJob_.reset();
  const bool busy = state_ == WindowState::Loading || state_ == WindowState::RebuildingBvh;
  progress_->setVisible(busy);
  cancelLoad_->setVisible(busy);
}

double MainWindow::seriesRangeProgress() const {
  return rangeJob_ ? rangeJob_->progress.load() : 0.0;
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
  if (allStepsRange()) {
    // The histogram of all steps stays (and with it the editor's zoom).
    const auto [lo, hi] = valueSpan();
    settings_->setValueRange(lo, hi);
  } else {
    tfToolbar_->setHistogram(r.histogram);
    settings_->setValueRange(volume_->minValue(), volume_->maxValue());
  }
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
