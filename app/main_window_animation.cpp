// The window's animation export (File > Export Animation): a turntable of the current scene.
#include <QFileInfo>

#include "animation_export.h"
#include "main_window.h"

namespace voxplore::app {

void MainWindow::setUpAnimationExport() {
  animation_ = new AnimationExport(this);
  connect(animation_, &AnimationExport::finished, this,
          [this](AnimationExport::Outcome outcome, const QString& message) {
            if (outcome == AnimationExport::Outcome::Failed)
              showError(message);
            else
              setStatus(StatusKind::Info, message);
            emit animationFinished(outcome == AnimationExport::Outcome::Written, message);
          });
}

void MainWindow::exportAnimation(const AnimationRequest& request) {
  animation_->start(renderer_, volume_, session_, request);
}

}  // namespace voxplore::app
