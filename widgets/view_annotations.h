// The 3D view's annotations: a transparent child of the render view, covering it, that draws the
// rulers, the end point of a ruler being made, and the slice planes' outlines with the shared
// crosshair point, each world point projected with the current camera (projectPoint) into the
// view. Drawn over the image, never into it: screenshots and renders stay the volume's. While
// measuring it reports left clicks (a press and release that did not drag) on the view; drags
// still orbit.
#pragma once

#include <QPointF>
#include <QSize>
#include <QWidget>
#include <array>
#include <optional>
#include <vector>

#include "annotations.h"
#include "core/camera.h"

namespace voxplore::widgets {

/// A slice plane as the 3D view outlines it: its corners round the rectangle and its colour.
struct PlaneOutline {
  std::array<glm::dvec3, 4> corners;
  QColor color;
};

class ViewAnnotations : public QWidget {
  Q_OBJECT

 public:
  /// Covers `view` and follows its size.
  explicit ViewAnnotations(QWidget* view);

  /// The camera of the frame and the frame's size in pixels (the view scales it to its own).
  void setCamera(const Camera& camera, QSize frameSize);
  void setRulers(std::vector<RulerMark> rulers);
  const std::vector<RulerMark>& rulers() const { return rulers_; }
  void setPendingPoint(std::optional<glm::dvec3> point);
  /// The slice planes' outlines and the crosshair point; none to draw nothing.
  void setPlanes(std::vector<PlaneOutline> planes, std::optional<glm::dvec3> crosshair);
  const std::vector<PlaneOutline>& planes() const { return planes_; }
  /// Clicks are reported (clicked) while measuring.
  void setMeasuring(bool measuring);
  /// Where world point `p` is drawn (widget pixels); none for a point at or behind the eye.
  std::optional<QPointF> widgetPoint(glm::dvec3 p) const;

 signals:
  /// A left click on the view at `position` (widget pixels) while measuring.
  void clicked(QPointF position);

 protected:
  void paintEvent(QPaintEvent*) override;
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  /// The part of segment a-b in front of the eye, projected; none when it is all behind.
  std::optional<std::pair<QPointF, QPointF>> segment(glm::dvec3 a, glm::dvec3 b) const;

  Camera camera_;
  CameraFrame frame_{};
  QSize frameSize_{1, 1};
  bool hasCamera_ = false;
  std::vector<RulerMark> rulers_;
  std::optional<glm::dvec3> pending_;
  std::vector<PlaneOutline> planes_;
  std::optional<glm::dvec3> crosshair_;
  bool measuring_ = false;
  std::optional<QPointF> pressAt_;  ///< a left press while measuring
};

}  // namespace voxplore::widgets
