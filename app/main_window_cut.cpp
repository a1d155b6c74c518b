// The main window's Cutting panel: crop box and clip planes (docs/rendering-model.md,
// section 9), edited like the other panels (the session's frame, markModified, requestRender).
#include <glm/geometric.hpp>

#include "cutting_panel.h"
#include "main_window.h"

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
