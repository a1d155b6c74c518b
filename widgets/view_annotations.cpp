#include "view_annotations.h"

#include <QEvent>
#include <QMouseEvent>
#include <QPainter>
#include <glm/geometric.hpp>

namespace voxplore::widgets {

ViewAnnotations::ViewAnnotations(QWidget* view) : QWidget(view) {
  setAttribute(Qt::WA_TransparentForMouseEvents);
  setAttribute(Qt::WA_NoSystemBackground);
  setFocusPolicy(Qt::NoFocus);
  setGeometry(view->rect());
  view->installEventFilter(this);
  raise();
}

void ViewAnnotations::setCamera(const Camera& camera, QSize frameSize) {
  if (hasCamera_ && camera == camera_ && frameSize == frameSize_) return;
  camera_ = camera;
  frame_ = cameraFrame(camera);
  frameSize_ = QSize(std::max(1, frameSize.width()), std::max(1, frameSize.height()));
  hasCamera_ = true;
  update();
}

void ViewAnnotations::setRulers(std::vector<RulerMark> rulers) {
  rulers_ = std::move(rulers);
  update();
}

void ViewAnnotations::setPendingPoint(std::optional<glm::dvec3> point) {
  pending_ = point;
  update();
}

void ViewAnnotations::setPlanes(std::vector<PlaneOutline> planes,
                                std::optional<glm::dvec3> crosshair) {
  planes_ = std::move(planes);
  crosshair_ = crosshair;
  update();
}

void ViewAnnotations::setMeasuring(bool measuring) {
  measuring_ = measuring;
  pressAt_.reset();
  if (measuring)
    parentWidget()->setCursor(Qt::CrossCursor);
  else
    parentWidget()->unsetCursor();
}

std::optional<QPointF> ViewAnnotations::widgetPoint(glm::dvec3 p) const {
  double px = 0, py = 0;
  if (!hasCamera_ ||
      !projectPoint(camera_, frame_, p, frameSize_.width(), frameSize_.height(), &px, &py))
    return std::nullopt;
  // Frame pixel px's centre is at px + 0.5; the view scales the frame to its size.
  return QPointF((px + 0.5) * width() / frameSize_.width(),
                 (py + 0.5) * height() / frameSize_.height());
}

std::optional<std::pair<QPointF, QPointF>> ViewAnnotations::segment(glm::dvec3 a,
                                                                    glm::dvec3 b) const {
  if (camera_.projection == Projection::Perspective) {
    // Cut at a plane just in front of the eye, so a part behind it is not drawn mirrored.
    const double near = 1e-6 * std::max(1.0, glm::length(camera_.center - camera_.eye));
    const double da = glm::dot(a - camera_.eye, frame_.forward) - near;
    const double db = glm::dot(b - camera_.eye, frame_.forward) - near;
    if (da <= 0 && db <= 0) return std::nullopt;
    if (da <= 0) a = a + (b - a) * (da / (da - db));
    if (db <= 0) b = b + (a - b) * (db / (db - da));
  }
  const auto pa = widgetPoint(a), pb = widgetPoint(b);
  if (!pa || !pb) return std::nullopt;
  return std::make_pair(*pa, *pb);
}

void ViewAnnotations::paintEvent(QPaintEvent*) {
  if (!hasCamera_) return;
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  for (const PlaneOutline& o : planes_) {
    p.setPen(QPen(o.color, 1.5));
    for (int i = 0; i < 4; ++i)
      if (const auto s = segment(o.corners[std::size_t(i)], o.corners[std::size_t((i + 1) % 4)]))
        p.drawLine(s->first, s->second);
  }
  if (crosshair_)
    if (const auto c = widgetPoint(*crosshair_)) {
      p.setPen(QPen(QColor(255, 200, 0), 2));
      p.drawLine(*c - QPointF(6, 0), *c + QPointF(6, 0));
      p.drawLine(*c - QPointF(0, 6), *c + QPointF(0, 6));
    }
  for (const RulerMark& r : rulers_)
    if (const auto s = segment(r.a, r.b)) drawRuler(p, s->first, s->second, r.label, false);
  if (pending_)
    if (const auto c = widgetPoint(*pending_)) drawRulerPoint(p, *c);
}

bool ViewAnnotations::eventFilter(QObject* watched, QEvent* event) {
  if (watched != parentWidget()) return false;
  switch (event->type()) {
    case QEvent::Resize:
      setGeometry(parentWidget()->rect());
      break;
    case QEvent::MouseButtonPress: {
      const auto* e = static_cast<QMouseEvent*>(event);
      if (measuring_ && e->button() == Qt::LeftButton && e->modifiers() == Qt::NoModifier)
        pressAt_ = e->position();
      break;
    }
    case QEvent::MouseButtonRelease: {
      const auto* e = static_cast<QMouseEvent*>(event);
      if (measuring_ && e->button() == Qt::LeftButton && pressAt_) {
        // A click, not a drag (which orbits): the pointer stayed within a few pixels.
        const QPointF d = e->position() - *pressAt_;
        if (std::abs(d.x()) + std::abs(d.y()) <= 4) emit clicked(e->position());
      }
      if (e->button() == Qt::LeftButton) pressAt_.reset();
      break;
    }
    default:
      break;
  }
  return false;
}

}  // namespace voxplore::widgets
