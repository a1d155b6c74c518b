// A slice view: one axis-aligned slice of the volume at full resolution (one image pixel per
// voxel), drawn as grayscale through its own window/level and scaled to fit the view with the
// volume's spacing respected. The slice's in-plane axes: x slice (y, z), y slice (x, z), z slice
// (x, y); the second one points up. The shared cursor point (a voxel index) is drawn as a
// crosshair; a left click sets it, the wheel (or Page Up / Page Down) steps the slice by one, a
// right drag changes the window (horizontal) and level (vertical).
#pragma once

#include <QImage>
#include <QWidget>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "core/volume.h"
#include "render/slice.h"

namespace voxplore::widgets {

/// A voxel index (i, j, k).
using VoxelIndex = std::array<std::int64_t, 3>;

using voxplore::windowLevelGray;  // (render/slice.h)

/// Slice `index` across `axis` (0 x, 1 y, 2 z) of `volume` through window/level, one pixel per
/// voxel; the in-plane second axis points up (row 0 is its last voxel): sliceGray's image.
QImage sliceImage(const Volume& volume, int axis, std::int64_t index, double width, double level);

class SliceView : public QWidget {
  Q_OBJECT

 public:
  enum class Filter { Nearest, Bilinear };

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

 signals:
  /// A click or wheel step moved the cursor point.
  void cursorPointPicked(const voxplore::widgets::VoxelIndex& point);
  /// The mouse is over voxel `voxel` of the slice.
  void hoverMoved(const voxplore::widgets::VoxelIndex& voxel);
  /// The mouse left the slice (or the view).
  void hoverLeft();
  void windowLevelChanged(double width, double level);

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
};

}  // namespace voxplore::widgets
