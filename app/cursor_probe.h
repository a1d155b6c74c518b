// The value under the cursor: probePixel (the reference renderer's ray of one pixel, in double
// precision) run off the UI thread on a thread of its own, at most one probe in flight; a
// request made meanwhile waits, replacing any older waiting one (the latest position wins), and
// only the answer to the newest request is reported (one for a stale frame or position is
// dropped).
#pragma once

#include <QObject>
#include <QPoint>
#include <QSize>
#include <QString>
#include <QThreadPool>
#include <memory>
#include <optional>

#include "render/reference_renderer.h"

namespace voxplore::app {

/// The status bar's text for a probe: the world position with `unit` ("" : "units"), the voxel
/// index and the value; the mean alone for the average; "—" where the pixel shows nothing.
QString probeText(const Probe& probe, const QString& unit);

/// The frame pixel shown at widget position `at` of a view of `widget` size that scales a
/// width x height frame to itself (clamped into the frame).
QPoint framePixelAt(QPointF at, QSize widget, int width, int height);

class CursorProbe : public QObject {
  Q_OBJECT

 public:
  explicit CursorProbe(QObject* parent = nullptr);
  /// Waits for the probe in flight (a few milliseconds at most).
  ~CursorProbe() override;

  /// Probes pixel (px, py) of `frame` of `volume`; returns at once, `probed` reports.
  void request(std::shared_ptr<const Volume> volume, const FrameParams& frame, int px, int py);
  /// Drops the waiting request and the answer to the one in flight.
  void cancel();
  /// Probes started (for tests: coalescing runs fewer than requested).
  int started() const { return started_; }
  bool busy() const { return busy_; }

 signals:
  void probed(const voxplore::Probe& probe);

 private:
  struct Job {
    std::shared_ptr<const Volume> volume;
    FrameParams frame;
    int px = 0, py = 0;
    std::uint64_t id = 0;
  };
  void launch();

  std::optional<Job> waiting_;
  bool busy_ = false;
  std::uint64_t latest_ = 0;  ///< the id of the newest request (or cancel)
  int started_ = 0;
  QThreadPool pool_;  ///< one thread: not Qt's global pool, which Qt's raster painting needs
};

}  // namespace voxplore::app
