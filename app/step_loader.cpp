#include "step_loader.h"

#include <QFutureWatcher>
#include <QTimer>
#include <QtConcurrent/QtConcurrentRun>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "io/series_range.h"
#include "io/volume_io.h"

namespace voxplore::app {

Histogram windowHistogram(const Volume& volume) {
  return volume.histogram(histogramBins(volume.type(), volume.minValue(), volume.maxValue()));
}

StepLoader::StepLoader(QObject* parent) : QObject(parent) {
  pool_.setMaxThreadCount(std::numeric_limits<int>::max());  // superseded jobs never delay
}

StepLoader::~StepLoader() {
  clear();
  pool_.waitForDone();
}

void StepLoader::setSeries(const QString& path, const SessionVolume& spec) {
  clear();
  path_ = path.toStdString();
  spec_ = spec;
}

void StepLoader::clear() {
  ++series_;
  if (wanted_) wanted_->cancel = true;
  if (ahead_) ahead_->cancel = true;
  wanted_.reset();
  ahead_.reset();
}

std::shared_ptr<StepLoader::Job> StepLoader::start(std::size_t t, int leafSize) {
  auto job = std::make_shared<Job>();
  job->step = t;
  job->leafSize = leafSize;
  job->series = series_;
  LoadOptions o = spec_.loadOptions();
  o.time = t;
  o.progress = [job](double) { return !job->cancel; };
  auto* watcher = new QFutureWatcher<void>(this);
  connect(watcher, &QFutureWatcher<void>::finished, this, [this, watcher, job] {
    watcher->deleteLater();
    finished(job);
  });
  const std::string path = path_;
  watcher->setFuture(QtConcurrent::run(&pool_, [job, path, o]() {
    LoadedStep& out = job->result;
    out.step = job->step;
    try {
      out.volume = std::make_shared<Volume>(loadVolume(path, o));
      if (job->cancel) return;
      out.histogram = windowHistogram(*out.volume);
      out.renderer = std::make_shared<FastRenderer>(*out.volume, job->leafSize,
                                                    [&](double) { return !job->cancel; });
    } catch (const std::bad_alloc&) {
      out = LoadedStep{job->step, {}, {}, {}, "not enough memory to load the time step"};
    } catch (const std::exception& e) {
      out = LoadedStep{job->step, {}, {}, {}, e.what()};
    }
  }));
  return job;
}

void StepLoader::finished(const std::shared_ptr<Job>& job) {
  job->done = true;
  if (job->series != series_ || job->cancel) return;  // superseded or dropped
  if (job == wanted_) {
    wanted_.reset();
    emit stepReady(job->result);
  }
  // A step read ahead stays in ahead_ until it is asked for.
}

void StepLoader::request(std::size_t t, int leafSize) {
  if (wanted_ && wanted_->step == t && wanted_->leafSize == leafSize) return;  // in flight
  if (wanted_) wanted_->cancel = true;
  wanted_.reset();
  if (ahead_ && ahead_->step == t && ahead_->leafSize == leafSize) {
    std::shared_ptr<Job> job = std::move(ahead_);
    ahead_.reset();
    if (!job->done) {
      wanted_ = std::move(job);  // reported when it finishes
      wanted_->wanted = true;
      return;
    }
    // Reported from the event loop, as a load would be: the caller's state is set first.
    QTimer::singleShot(0, this, [this, job, series = series_] {
      if (series == series_) emit stepReady(job->result);
    });
    return;
  }
  wanted_ = start(t, leafSize);
  wanted_->wanted = true;
}

void StepLoader::readAhead(std::size_t t, int leafSize, std::uint64_t stepBytes) {
  if (ahead_ && ahead_->step == t && ahead_->leafSize == leafSize) return;
  if (wanted_ && wanted_->step == t) return;
  const std::uint64_t budget = memoryBudget();
  if (stepBytes > budget / 3) return;  // only one step at a time fits
  if (ahead_) ahead_->cancel = true;
  ahead_ = start(t, leafSize);
}

}  // namespace voxplore::app
