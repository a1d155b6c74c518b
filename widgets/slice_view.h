// A slice view: one axis-aligned slice of the volume at full resolution (one image pixel per
// voxel), drawn as grayscale through its own window/level, or in the transfer function's colours,
// and scaled to fit the view with the volume's spacing respected. The slice's in-plane axes: x
// slice (y, z), y slice (x, z), z slice (x, y); the second one points up. The shared cursor point
// (a voxel index) is drawn as a crosshair; a left click sets it, the wheel (or Page Up / Page
// Down) steps the slice by one, a right drag changes the window (horizontal) and level
// (vertical), a right click opens its menu (grey or colours, show it large). Rulers are drawn on
// it, solid where both end points lie on the slice, faint (their projection) otherwise; while
// measuring a left click reports the world point under it instead of moving the crosshair.
#pragma once

#include <QImage>
#include <QWidget>
#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "annotations.h"
#include "core/transfer_function.h"
#include "core/volume.h"
#include "render/slice.h"

class QAction;
class QMenu;
class QPainter;

namespace voxplore::widgets {

/// A voxel index (i, j, k).
using VoxelIndex = std::array<std::int64_t, 3>;

using voxplore::windowLevelGray;  // (render/slice.h)

/// Slice `index` across `axis` (0 x, 1 y, 2 z) of `volume` through window/level, one pixel per
/// voxel; the in-plane second axis points up (row 0 is its last voxel): sliceGray's image.
QImage sliceImage(const Volume& volume, int axis, std::int64_t index, double width, double level);

/// The slice in `tf`'s colours (transferFunctionPixel, the opacity not applied), one pixel per
/// voxel, laid out as sliceImage.
QImage sliceColorImage(const Volume& volume, int axis, std::int64_t index,
                       const TransferFunction& tf);

class SliceView : public QWidget {
  Q_OBJECT

 public:
  enum class Filter { Nearest, Bilinear };
  /// Grey through the view's window/level, or the transfer function's colours.
  enum class Colors { Gray, TransferFunction };

  explicit SliceView(int axis, QWidget* parent = nullptr);

  int axis() const { return axis_; }
  /// Shows `volume` (or nothing); the window/level resets to its value range.
  void setVolume(std::shared_ptr<const Volume> volume);
  /// The shared cursor point; the slice shown is its component along the axis (clamped).
  void setCursorPoint(const VoxelIndex& point);
  VoxelIndex cursorPoint() const { return cursor_; }
  std::int64_t sliceIndex() const { return cursor_[std::size_t(axis_)]; }
  void setFilter(Filter f);
  Filter filter() const { return filter_; }
  void setWindowLevel(double width, double level);
  double windowWidth() const { return width_; }
  double windowLevel() const { return level_; }
  /// The slice image as computed (one pixel per voxel).
  const QImage& image() const { return image_; }
  /// The voxel under widget position `at`, if it is on the slice.
  std::optional<VoxelIndex> voxelAt(QPointF at) const;
  /// The widget rectangle voxel `v`'s pixel is drawn in (its in-plane position).
  QRectF voxelRect(const VoxelIndex& v) const;
  /// "Z 12 / 63": the axis and slice index, as the view's label shows it.
  QString label() const;

  void setColors(Colors colors);
  Colors colors() const { return colors_; }
  /// The transfer function the colours follow (kept in either mode).
  void setTransferFunction(const TransferFunction& tf);
  /// The world point shown at widget position `at` (in-plane, continuous, on the slice's
  /// plane), if it is on the slice.
  std::optional<glm::dvec3> worldAt(QPointF at) const;
  /// Where world point `p`, projected along the axis onto the slice, is drawn.
  QPointF widgetPoint(glm::dvec3 p) const;
  /// The slice plane's world coordinate along the axis.
  double slicePosition() const;
  /// True when `p` lies on the slice: within half a voxel of its plane.
  bool onSlice(glm::dvec3 p) const;
  void setRulers(std::vector<RulerMark> rulers);
  /// The end point (ruler index, 0 for a and 1 for b) drawn within a few pixels of `at`, among
  /// those on the slice: a left drag there moves it.
  std::optional<std::pair<int, int>> rulerEndAt(QPointF at) const;
  void setPendingPoint(std::optional<glm::dvec3> point);
  /// While measuring, a left click reports `measured` and leaves the crosshair.
  void setMeasuring(bool measuring);
  /// The right-click menu.
  QMenu* menu() const { return menu_; }

 signals:
  /// A click or wheel step moved the cursor point.
  void cursorPointPicked(const voxplore::widgets::VoxelIndex& point);
  /// The mouse is over voxel `voxel` of the slice.
  void hoverMoved(const voxplore::widgets::VoxelIndex& voxel);
  /// The mouse left the slice (or the view).
  void hoverLeft();
  void windowLevelChanged(double width, double level);
  /// The user dragged the window/level (after windowLevelChanged): an edit, where
  /// setWindowLevel's callers may only be following a session.
  void windowLevelEdited(double width, double level);
  /// A left click while measuring, at world point `world` of the slice.
  void measured(glm::dvec3 world);
  /// A drag moved end point `end` (0: a, 1: b) of ruler `ruler` to world point `world`, on the
  /// slice.
  void rulerEndMoved(int ruler, int end, glm::dvec3 world);
  /// The menu chose grey or colours for this view.
  void colorsChosen(voxplore::widgets::SliceView::Colors colors);
  /// The menu asked for this slice to be the large one.
  void largeRequested(int axis);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void wheelEvent(QWheelEvent*) override;
  void keyPressEvent(QKeyEvent*) override;
  void leaveEvent(QEvent*) override;

 private:
  /// The in-plane axes (u right, v up).
  int uAxis() const { return axis_ == 0 ? 1 : 0; }
  int vAxis() const { return axis_ == 2 ? 1 : 2; }
  /// Where the slice image is drawn: fitted, centred, with the spacing's aspect ratio.
  QRectF imageRect() const;
  void recompute();
  void buildMenu();
  void drawRulers(QPainter& p, const QRectF& image) const;
  void pick(QPointF at);
  void step(int delta);  ///< moves the slice by delta and reports the new cursor point

  int axis_;
  std::shared_ptr<const Volume> volume_;
  VoxelIndex cursor_{0, 0, 0};
  Filter filter_ = Filter::Nearest;
  double width_ = 1.0, level_ = 0.5;
  QImage image_;
  std::optional<QPointF> wlDragFrom_;  ///< a right drag in progress
  double wlStartWidth_ = 1.0, wlStartLevel_ = 0.5;
  Colors colors_ = Colors::Gray;
  TransferFunction tf_;
  std::vector<RulerMark> rulers_;
  std::optional<glm::dvec3> pending_;
  /// A ruler end point being dragged (ruler, end) and where the press was.
  std::optional<std::pair<int, int>> grabbed_;
  QPointF grabbedAt_;
  bool grabMoved_ = false;
  bool measuring_ = false;
  QMenu* menu_ = nullptr;
  QAction* grayAction_ = nullptr;
  QAction* colorAction_ = nullptr;
};

}  // namespace voxplore::widgets
