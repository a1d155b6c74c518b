// The ruler tool's clicks: two points make a ruler. A slice view's click gives its point at once;
// a click in the 3D view is picked off the UI thread by a CursorProbe of its own (probePixel's
// point: where the ray's opacity first reaches one half, the MIP/MinIP sample, the isosurface)
// and one that hits nothing is reported and ignored. Clicks are taken in the order made, one pick
// in flight at a time; cancel drops the half-made ruler and any pick still to come.
#pragma once

#include <QObject>
#include <deque>
#include <memory>
#include <optional>

#include "cursor_probe.h"
#include "session/session.h"

namespace voxplore::app {

class MeasureTool : public QObject {
  Q_OBJECT

 public:
  explicit MeasureTool(QObject* parent = nullptr);

  /// A click in the 3D view on pixel (px, py) of `frame`.
  void clickView(std::shared_ptr<const Volume> volume, const FrameParams& frame, int px, int py);
  /// A click on a slice at world point `p`.
  void clickPoint(glm::dvec3 p);
  /// Drops the half-made ruler and the picks not yet answered.
  void cancel();
  /// The first end point of the ruler being made.
  std::optional<glm::dvec3> pendingPoint() const { return first_; }
  /// A ruler is being made: a first point, or clicks still being picked.
  bool inProgress() const { return first_ || !clicks_.empty(); }
  /// Clicks not yet answered (for tests).
  bool picking() const { return !clicks_.empty(); }

 signals:
  void rulerMade(const voxplore::Ruler& ruler);
  /// The first point was placed, or the ruler made or cancelled.
  void progressChanged();
  /// A click in the 3D view that hit nothing.
  void missed();

 private:
  struct Click {
    std::optional<glm::dvec3> point;  ///< known already (a slice's click)
    std::shared_ptr<const Volume> volume;
    FrameParams frame;
    int px = 0, py = 0;
  };
  void next();  ///< places the known points at the front, starts the pick of the next
  void place(glm::dvec3 p);

  std::deque<Click> clicks_;
  bool picking_ = false;  ///< the front click's pick is in flight
  std::optional<glm::dvec3> first_;
  CursorProbe* probe_ = nullptr;
};

}  // namespace voxplore::app
