#include "volume_loader.h"

#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "io/spatial_unit.h"
#include "io/time_series.h"
#include "io/volume_io.h"
#include "step_loader.h"

namespace voxplore::app {

VolumeLoader::VolumeLoader(QObject* parent) : QObject(parent) {
  // No limit on threads: a superseded job holds its thread until it ends, and a new one must
  // start at once beside it. Idle threads end after the pool's expiry time.
  pool_.setMaxThreadCount(std::numeric_limits<int>::max());
}

VolumeLoader::~VolumeLoader() {
  cancel();  // superseded jobs were told already
  // The jobs share nothing with this object but their own Job; once they end, their results
  // go with the watchers, children of this object.
  pool_.waitForDone();
}

std::shared_ptr<VolumeLoader::Job> VolumeLoader::begin() {
  cancel();  // superseded: told to stop; its result is dropped by id when it comes
  ++jobId_;
  job_ = std::make_shared<Job>();
  return job_;
}

void VolumeLoader::cancel() {
  if (job_) job_->cancel = true;
}

namespace {

/// VolumeLoader::sized's text for the file, or empty when its header is not read cheaply
/// (DICOM) or does not read (the load then says what is wrong).
QString sizeBeforeLoading(const std::string& path, const LoadOptions& options, int leafSize) {
  try {
    if (path == kBuiltinSamplePath ||
        detectVolumeFormat(path, options.raw.has_value()) == VolumeFormat::Dicom)
      return {};
    const VolumeHeader h = probeVolume(path, options);
    return QString::fromStdString(
        format(h.dims[0], " x ", h.dims[1], " x ", h.dims[2], " ", voxelTypeName(h.storedAs), ": ",
               formatBytes(double(h.memoryBytes())), " of voxels + ",
               formatBytes(double(rendererBytesFor(h.dims, leafSize))), " for the BVH and tables"));
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace

double VolumeLoader::progress() const {
  return job_ ? job_->progress.load() : 0.0;
}

void VolumeLoader::load(const QString& path, const SessionVolume& spec, int leafSize) {
  const std::shared_ptr<Job> job = begin();
  const std::uint64_t id = jobId_;
  const std::string p = path.toStdString();
  auto* watcher = new QFutureWatcher<LoadedVolume>(this);
  connect(watcher, &QFutureWatcher<LoadedVolume>::finished, this, [this, watcher, id] {
    watcher->deleteLater();
    ++jobsEnded_;
    if (id != jobId_) return;  // superseded
    emit loaded(watcher->result());
  });
  watcher->setFuture(
      QtConcurrent::run(&pool_, [this, id, p, spec, job, leafSize]() -> LoadedVolume {
        LoadedVolume out;
        try {
          LoadOptions o = spec.loadOptions();
          if (const QString size = sizeBeforeLoading(p, o, leafSize); !size.isEmpty())
            // (The loader outlives its jobs: its destructor waits for them.)
            QMetaObject::invokeMethod(
                this,
                [this, id, size] {
                  if (id == jobId_) emit sized(size);
                },
                Qt::QueuedConnection);
          // Loading is the first 70% of the bar, the BVH the rest.
          o.progress = [&](double f) {
            job->progress = 0.7 * f;
            return !job->cancel;
          };
          out.volume = std::make_shared<Volume>(loadVolume(p, o));
          if (job->cancel) fail("loading was cancelled");
          out.unit = spatialUnit(p);
          if (p != kBuiltinSamplePath) {
            const TimeSeriesInfo series = describeTimeSeries(p, o);
            out.timeSteps = series.steps;
            out.timeStep = spec.time.value_or(series.initialStep);
          }
          out.histogram = windowHistogram(*out.volume);
          out.renderer = std::make_shared<FastRenderer>(*out.volume, leafSize, [&](double f) {
            job->progress = 0.7 + 0.3 * f;
            return !job->cancel;
          });
          if (job->cancel) fail("loading was cancelled");
        } catch (const std::bad_alloc&) {
          out = LoadedVolume{};
          out.error = "not enough memory to open " + std::filesystem::path(p).filename().string();
        } catch (const std::exception& e) {
          out = LoadedVolume{};
          out.error = e.what();
        }
        out.cancelled = job->cancel;
        return out;
      }));
}

void VolumeLoader::rebuild(std::shared_ptr<Volume> volume, int leafSize) {
  const std::shared_ptr<Job> job = begin();
  const std::uint64_t id = jobId_;
  struct Result {
    std::shared_ptr<FastRenderer> renderer;
    QString error;
  };
  auto* watcher = new QFutureWatcher<Result>(this);
  connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher, id] {
    watcher->deleteLater();
    ++jobsEnded_;
    if (id != jobId_) return;  // superseded
    const Result r = watcher->result();
    emit rebuilt(r.renderer, r.error);
  });
  watcher->setFuture(QtConcurrent::run(&pool_, [volume, leafSize, job]() -> Result {
    try {
      auto r = std::make_shared<FastRenderer>(*volume, leafSize, [&](double f) {
        job->progress = f;
        return !job->cancel;
      });
      if (job->cancel) return {nullptr, {}};
      return {r, {}};
    } catch (const std::bad_alloc&) {
      return {nullptr, QObject::tr("not enough memory")};
    } catch (const std::exception& e) {
      return {nullptr, job->cancel ? QString() : QString::fromStdString(e.what())};
    }
  }));
}

}  // namespace voxplore::app
