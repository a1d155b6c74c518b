// The render view: shows the progressive renderer's tiles as they arrive (coarse passes
// upsampled, stale generations dropped) and turns mouse and keys into camera requests: orbit
// (left drag), pan (middle drag or shift + left drag), zoom (wheel), reset (R), fit (F);
// overlays (O) with ms per frame, pass, samples/s, a converged mark, warnings, a scale bar in
// the volume's unit, an axis triad and the transfer function's colour legend; reports where the
// mouse hovers (no button pressed) for the value under the cursor. While crop handles are
// visible it draws the crop box with a handle on each face: hovering one shows a resize cursor,
// and a left drag on it moves that face along its axis (cropFaceDragged) instead of orbiting.
#pragma once

#include <QImage>
#include <QList>
#include <QPoint>
#include <QStringList>
#include <QWidget>
#include <glm/mat3x3.hpp>
#include <glm/vec4.hpp>
#include <optional>

#include "binding.h"
#include "crop_handles.h"
#include "legend.h"
#include "render/clip.h"
#include "render/progressive.h"

class QPainter;

namespace voxplore::widgets {

class RenderView : public QWidget {
  Q_OBJECT

 public:
  explicit RenderView(QWidget* parent = nullptr);

  /// Thread-safe (call from the render threads): queues the tile to the GUI thread, where it
  /// is shown only if its generation is the one expected.
  void postTile(const PassTile& tile);
  /// Tiles of any other generation are dropped from now on.
  void expectGeneration(std::uint64_t generation);
  /// The view's keys and mouse gestures (the key handler reads the same table).
  static QList<Binding> bindings();
  std::uint64_t expectedGeneration() const { return expected_; }

  void setBackground(const glm::vec4& background);
  void setStatus(const ProgressiveStatus& status, const QString& simd);
  /// The camera's rotation (columns right, up, back) for the axis triad.
  void setCameraAxes(const glm::dmat3& axes);
  /// The triad's labels of the world's +x, +y, +z ("x", "y", "z", or the patient's sides).
  void setAxisNames(const QStringList& names);
  /// World units per frame pixel at the focal point, for the scale bar (0 hides it).
  void setWorldPerPixel(double worldPerPixel);
  /// The name of the world unit the scale bar shows ("mm"; empty: "units").
  void setWorldUnit(const QString& unit);
  QString worldUnit() const { return unit_; }
  /// Warnings drawn under the overlay's figures, one a line ("\n" between them); "" for none.
  void setOverlayWarning(const QString& warning);
  QString overlayWarning() const { return warning_; }
  void setOverlayVisible(bool visible);
  bool overlayVisible() const { return overlay_; }
  /// The colour legend of the overlay (shown while the overlay is).
  void setLegend(const LegendData& legend);
  void setLegendVisible(bool visible);
  bool legendVisible() const { return legendVisible_; }
  /// The crop box drawn over the frame as `camera` (the frame's) sees it, with a handle at the
  /// centre of each face; none when absent.
  void setCropBox(const Camera& camera, const std::optional<CropBox>& box);
  /// Whether the crop box and its handles are drawn and can be grabbed (never part of
  /// frameImage(): they are drawn over it).
  void setCropHandlesVisible(bool visible);
  bool cropHandlesVisible() const { return cropVisible_; }
  /// The crop box's edges and handles as drawn now (none while hidden or without a box).
  CropOverlay cropOverlayShown() const;
  /// The handle under the mouse or being dragged (cropFaceIndex), or -1.
  int hoveredCropHandle() const { return hovered_; }

  /// The frame as shown (frame size), and the size frames are rendered at.
  const QImage& frameImage() const { return frame_; }
  QSize frameSize() const;
  /// Tiles shown since construction (for tests and counters).
  int tilesShown() const { return tilesShown_; }
  /// The finest pass scale shown complete in every pixel of the current generation (1 = full).
  int finestScaleShown() const { return finest_; }

 signals:
  void orbitRequested(double dAzimuthDeg, double dElevationDeg);
  void panRequested(double dxFraction, double dyFraction);  ///< of the view height
  void zoomRequested(double factor);                        ///< < 1 moves closer
  void resetRequested();
  void fitRequested();
  void interactionStarted();
  void interactionFinished();
  void frameSizeChanged(QSize size);
  /// A tile of `generation` was drawn into the frame.
  void tileShown(std::uint64_t generation);
  void overlayToggled(bool visible);
  /// A drag of a crop handle moved its face to `value` (world units along `axis`, not clamped to
  /// the volume); `dragging` while the button is held, false once when it is released.
  void cropFaceDragged(int axis, bool high, double value, bool dragging);
  /// The mouse moved over the view with no button pressed (or a drag ended) at `position`
  /// (widget pixels).
  void hoverMoved(QPointF position);
  /// The mouse left the view.
  void hoverLeft();

 protected:
  void paintEvent(QPaintEvent*) override;
  void resizeEvent(QResizeEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void wheelEvent(QWheelEvent*) override;
  void keyPressEvent(QKeyEvent*) override;
  void leaveEvent(QEvent*) override;

 private:
  void showTile(const PassTile& tile);
  void drawCropBox(QPainter& painter) const;
  /// The handle under `position` is highlighted, with a resize cursor (-1: none).
  void hoverCropHandle(std::optional<QPointF> position);
  bool pressCropHandle(QMouseEvent* e);  ///< true when the press grabbed a handle

  QImage frame_;
  std::uint64_t expected_ = 0;
  glm::vec4 background_{0.0f};
  ProgressiveStatus status_;
  QString simd_;
  glm::dmat3 axes_{1.0};
  QStringList axisNames_{"x", "y", "z"};
  double worldPerPixel_ = 0.0;
  QString unit_, warning_;
  bool overlay_ = true;
  LegendData legend_;
  bool legendVisible_ = true, hasLegend_ = false;
  int tilesShown_ = 0;
  int finest_ = 0;
  int passPixels_ = 0, passScale_ = 0;
  enum class Drag { None, Orbit, Pan, Face } drag_ = Drag::None;
  QPoint last_;
  Camera cropCamera_;
  std::optional<CropBox> cropBox_;
  bool cropVisible_ = false;
  int hovered_ = -1;
  std::optional<QPointF> hoverAt_;  ///< the mouse over the view with no button held
  // A face drag: the handle as it was when pressed, where, and the face's value now.
  CropOverlay::Handle dragHandle_;
  int dragFace_ = -1;
  QPointF dragFrom_;
  double dragValue_ = 0.0;
  bool dragMoved_ = false;
};

}  // namespace voxplore::widgets
