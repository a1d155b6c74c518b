// The render view's crop box: the box and its face handles drawn over the frame (never into it),
// the hovered handle highlighted with a resize cursor, and a left drag on a handle moving its
// face (crop_handles.h has the geometry).
#include <QMouseEvent>
#include <QPainter>

#include "render_view.h"

namespace voxplore::widgets {

namespace {
// The axis colours of the overlay's triad: x red, y green, z blue.
const QColor kAxisColours[3] = {QColor(230, 70, 70), QColor(80, 200, 80), QColor(90, 130, 255)};
}  // namespace

void RenderView::setCropBox(const Camera& camera, const std::optional<CropBox>& box) {
  cropCamera_ = camera;
  cropBox_ = box;
  if (!cropVisible_) return;
  if (drag_ == Drag::None) hoverCropHandle(hoverAt_);  // the handles moved under the mouse
  update();
}

void RenderView::setCropHandlesVisible(bool visible) {
  if (cropVisible_ == visible) return;
  cropVisible_ = visible;
  hoverCropHandle(visible ? hoverAt_ : std::nullopt);
  update();
}

CropOverlay RenderView::cropOverlayShown() const {
  if (!cropVisible_ || !cropBox_) return {};
  return cropOverlay(cropCamera_, *cropBox_, frameSize(), size());
}

void RenderView::drawCropBox(QPainter& p) const {
  if (!cropVisible_ || !cropBox_) return;
  const CropOverlay o = cropOverlayShown();
  p.save();
  p.setRenderHint(QPainter::Antialiasing);
  // Thin lines; those of the faces towards the camera brighter than those behind.
  for (const CropOverlay::Edge& e : o.edges) {
    p.setPen(QPen(e.front ? QColor(255, 230, 120, 230) : QColor(255, 230, 120, 110),
                  e.front ? 1.5 : 1.0));
    p.drawLine(e.a, e.b);
  }
  // Handles: a disc in the axis' colour, larger and outlined in white when hovered or held;
  // those of faces turned away dimmer. A face seen edge on has none.
  for (int i = 0; i < 6; ++i) {
    const CropOverlay::Handle& h = o.handles[std::size_t(i)];
    if (!h.grabbable) continue;
    QColor fill = kAxisColours[i / 2];
    if (!h.front) fill.setAlpha(150);
    const bool hot = i == hovered_;
    p.setPen(QPen(hot ? QColor(255, 255, 255) : QColor(20, 20, 20, 200), hot ? 2.0 : 1.0));
    p.setBrush(fill);
    const double r = hot ? 7.0 : 5.0;
    p.drawEllipse(h.at, r, r);
  }
  p.restore();
}

void RenderView::hoverCropHandle(std::optional<QPointF> position) {
  hoverAt_ = position;
  const CropOverlay o = cropOverlayShown();
  const int h = position ? cropHandleAt(o, *position) : -1;
  if (h >= 0)
    setCursor(resizeCursor(o.handles[std::size_t(h)]));
  else
    unsetCursor();
  if (h == hovered_) return;
  hovered_ = h;
  update();
}

bool RenderView::pressCropHandle(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton || (e->modifiers() & Qt::ShiftModifier)) return false;
  const CropOverlay o = cropOverlayShown();
  const int h = cropHandleAt(o, e->position());
  if (h < 0) return false;
  drag_ = Drag::Face;
  dragFace_ = h;
  dragHandle_ = o.handles[std::size_t(h)];
  dragFrom_ = e->position();
  dragValue_ = dragHandle_.value;
  dragMoved_ = false;
  hovered_ = h;
  setCursor(resizeCursor(dragHandle_));
  update();
  emit interactionStarted();  // coarse passes while the face moves
  return true;
}

}  // namespace voxplore::widgets
