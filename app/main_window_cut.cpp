// The main window's Cutting panel: crop box and clip planes (docs/rendering-model.md,
// section 9), edited like the other panels (the session's frame, markModified, requestRender).
// While the panel is on screen the 3D view draws the crop box with a handle on each face, and
// dragging a handle moves that face through the panel, as its sliders do.
#include <QDockWidget>
#include <glm/geometric.hpp>

#include "cutting_panel.h"
#include "main_window.h"
#include "render_view.h"

namespace voxplore::app {

void MainWindow::connectCutting() {
  cutting_->setEnabled(false);  // until a volume gives it a box
  connect(cutting_, &widgets::CuttingPanel::clipChanged, this, [this](bool dragging) {
    session_.frame.clip = cutting_->clip();
    session_.disabledPlanes = cutting_->disabledPlanes();
    setInteracting(dragging);
    markModified();
    requestRender();
  });
  connect(cutting_, &widgets::CuttingPanel::clipHereRequested, this, &MainWindow::clipHere);
  // The box's handles are shown exactly while the Cutting dock is on screen: open, and its tab
  // in front when it shares the side with other panels.
  auto* dock = findChild<QDockWidget*>("cuttingDock");
  connect(dock, &QDockWidget::visibilityChanged, view_,
          &widgets::RenderView::setCropHandlesVisible);
  connect(view_, &widgets::RenderView::cropFaceDragged, cutting_,
          &widgets::CuttingPanel::moveCropFace);
}

void MainWindow::showCropBoxInView(const FrameParams& f) {
  const CropBox box = clippedBox(f.clip, volume_->boxMin(), volume_->boxMax());
  const bool meets = box.lo.x <= box.hi.x && box.lo.y <= box.hi.y && box.lo.z <= box.hi.z;
  view_->setCropBox(f.camera, meets ? std::optional<CropBox>(box) : std::nullopt);
}

void MainWindow::showCut() {
  cutting_->setEnabled(bool(volume_));
  if (volume_) cutting_->setVolumeBox(volume_->boxMin(), volume_->boxMax());
  cutting_->setClip(session_.frame.clip, session_.disabledPlanes);
}

void MainWindow::clipHere() {
  if (!volume_) return;
  // n = -forward through the focal point: n . x <= d keeps what lies beyond it.
  const Camera& c = session_.frame.camera;
  const glm::dvec3 n = -cameraFrame(c).forward;
  cutting_->addPlane(glm::dvec4(n, glm::dot(n, c.center)));
}

}  // namespace voxplore::app
