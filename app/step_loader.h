// Background loading of a series' steps for the main window (io/time_series.h): step t's
// volume, histogram and renderer (its BVH) are made off the UI thread while the step before
// stays on screen; a newer request supersedes the one in flight. While playing, the next step
// is read ahead when the memory budget holds it beside the shown one and the one loading.
#pragma once

#include <QObject>
#include <QString>
#include <QThreadPool>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "core/volume.h"
#include "render/fast_renderer.h"
#include "session/session.h"

namespace voxplore::app {

/// What a step load produces.
struct LoadedStep {
  std::size_t step = 0;
  std::shared_ptr<Volume> volume;
  std::shared_ptr<FastRenderer> renderer;
  Histogram histogram;
  std::string error;  ///< one sentence when the step failed
};

class StepLoader : public QObject {
  Q_OBJECT

 public:
  explicit StepLoader(QObject* parent = nullptr);
  /// Tells the jobs in flight to stop and waits for them to end.
  ~StepLoader() override;

  /// The series whose steps are asked for: `path` read as `spec` says (its time replaced by
  /// the step). Drops whatever was read ahead or is in flight.
  void setSeries(const QString& path, const SessionVolume& spec);
  /// Drops everything (another file opens).
  void clear();
  /// Asks for step t with BVH leaves of `leafSize`: stepReady reports it, at once when it was
  /// read ahead.
  void request(std::size_t t, int leafSize);
  /// Reads step t ahead when `stepBytes` three times over fits the memory budget (the step
  /// shown, the one read ahead, and the one a request may load meanwhile).
  void readAhead(std::size_t t, int leafSize, std::uint64_t stepBytes);
  /// A requested step is in flight.
  bool busy() const { return bool(wanted_); }

 signals:
  void stepReady(const voxplore::app::LoadedStep& step);

 private:
  struct Job {
    std::size_t step = 0;
    int leafSize = 0;
    std::uint64_t series = 0;  ///< the series it belongs to (setSeries counts them)
    std::atomic<bool> cancel{false};
    bool wanted = false;  ///< requested (else read ahead)
    bool done = false;
    LoadedStep result;
  };
  std::shared_ptr<Job> start(std::size_t t, int leafSize);
  void finished(const std::shared_ptr<Job>& job);

  QThreadPool pool_;
  std::string path_;
  SessionVolume spec_;
  std::uint64_t series_ = 0;
  std::shared_ptr<Job> wanted_;  ///< the requested step in flight
  std::shared_ptr<Job> ahead_;   ///< the step read ahead (in flight or done)
};

/// The histogram the window shows for a volume: integer data with fewer than 256 distinct
/// levels gets one bin per level (no empty bins between the levels).
Histogram windowHistogram(const Volume& volume);

}  // namespace voxplore::app
