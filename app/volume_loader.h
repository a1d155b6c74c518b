// Background work on volumes for the main window: loading a file (the volume, its histogram,
// its renderer with the BVH) and rebuilding a renderer with another BVH leaf size. A new job
// supersedes the one in flight, which is told to stop and whose result is dropped when it
// comes; the UI thread never waits for one. Jobs run on the loader's own threads, one per job
// in flight, so a superseded job still stuck in a read (a network disk) never delays the next,
// and work on Qt's global pool (Qt's raster painting uses it) never delays a load.
#pragma once

#include <QObject>
#include <QString>
#include <QThreadPool>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "core/volume.h"
#include "render/fast_renderer.h"
#include "session/session.h"

namespace voxplore::app {

/// What a background load produces.
struct LoadedVolume {
  std::shared_ptr<Volume> volume;
  std::shared_ptr<FastRenderer> renderer;
  Histogram histogram;
  std::string unit;           ///< the spacing's unit as the file declares it ("mm"), or empty
  std::size_t timeSteps = 1;  ///< a series' steps (io/time_series.h), else 1
  std::size_t timeStep = 0;   ///< the step loaded
  std::string error;          ///< one sentence when loading failed
  bool cancelled = false;     ///< the user (or a newer job) stopped it
};

class VolumeLoader : public QObject {
  Q_OBJECT

 public:
  explicit VolumeLoader(QObject* parent = nullptr);
  /// Tells the jobs in flight to stop and waits for them to end (each ends at its next progress
  /// check, or when the read it is in returns).
  ~VolumeLoader() override;

  /// Loads `path` as `spec` says (raw layout, HDF5 dataset, origin) and builds its renderer
  /// with BVH leaves of `leafSize`; `loaded` reports it.
  void load(const QString& path, const SessionVolume& spec, int leafSize);
  /// Builds a renderer of `volume` with BVH leaves of `leafSize`; `rebuilt` reports it.
  void rebuild(std::shared_ptr<Volume> volume, int leafSize);
  /// Stops the job in flight; its signal still comes, marked cancelled.
  void cancel();
  /// The job's progress, 0 to 1 (loading is the first 70%, the BVH the rest).
  double progress() const;
  /// Jobs whose end this object has seen (superseded ones too, their results dropped then).
  int jobsEnded() const { return jobsEnded_; }

 signals:
  void loaded(const voxplore::app::LoadedVolume& result);
  /// What the volume of the load in flight will take, once its header is read and before
  /// its voxels are (not for DICOM, whose header is the whole series' scan): "2048 x 2048 x
  /// 1920 uint8: 7.5 GiB of voxels + 711.1 MiB for the BVH and tables".
  void sized(const QString& text);
  /// `renderer` is null when the build failed (`error` says why) or was cancelled.
  void rebuilt(std::shared_ptr<voxplore::FastRenderer> renderer, const QString& error);

 private:
  /// What the job in flight shares with its worker.
  struct Job {
    std::atomic<double> progress{0.0};
    std::atomic<bool> cancel{false};
  };
  std::shared_ptr<Job> begin();  ///< supersedes the job in flight

  QThreadPool pool_;  ///< the jobs' threads, as many as there are jobs in flight
  std::shared_ptr<Job> job_;
  std::uint64_t jobId_ = 0;  ///< the newest job; results of older ones are dropped
  int jobsEnded_ = 0;
};

}  // namespace voxplore::app
