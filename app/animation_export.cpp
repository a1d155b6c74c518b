#include "animation_export.h"

#include <QDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QProgressDialog>
#include <QSpinBox>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "turntable.h"

namespace voxplore::app {

std::optional<AnimationRequest> askAnimation(QWidget* parent, QSize frameSize) {
  QDialog dialog(parent);
  dialog.setWindowTitle(QObject::tr("Export Animation"));
  auto* form = new QFormLayout(&dialog);
  auto* frames = new QSpinBox(&dialog);
  frames->setObjectName("animationFrames");
  frames->setRange(1, 3600);
  frames->setValue(72);
  frames->setToolTip(QObject::tr("Frames of one turn about the view's up axis"));
  auto* width = new QSpinBox(&dialog);
  auto* height = new QSpinBox(&dialog);
  for (QSpinBox* s : {width, height}) s->setRange(16, 8192);
  width->setValue(std::max(16, frameSize.width()));
  height->setValue(std::max(16, frameSize.height()));
  form->addRow(QObject::tr("Frames"), frames);
  form->addRow(QObject::tr("Width"), width);
  form->addRow(QObject::tr("Height"), height);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
  form->addRow(buttons);
  QObject::connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
  QObject::connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  if (dialog.exec() != QDialog::Accepted) return std::nullopt;
  const QString file = QFileDialog::getSaveFileName(
      parent, QObject::tr("Export Animation"), QStringLiteral("turntable.png"),
      QObject::tr("PNG frames (*.png);;TIFF frames (*.tif);;EXR frames (*.exr)"));
  if (file.isEmpty()) return std::nullopt;
  // NAME.EXT -> NAME_%04d.EXT (a literal percent sign doubled).
  const QFileInfo info(file);
  QString base = info.completeBaseName();
  base.replace('%', "%%");
  const QString suffix = info.suffix().isEmpty() ? QStringLiteral("png") : info.suffix();
  AnimationRequest r;
  r.pattern = info.dir().filePath(base + "_%04d." + suffix);
  r.frames = frames->value();
  r.width = width->value();
  r.height = height->value();
  return r;
}

AnimationExport::AnimationExport(QWidget* dialogParent) : dialogParent_(dialogParent) {
  worker_.setMaxThreadCount(1);
}

AnimationExport::~AnimationExport() {
  cancel_ = true;
  worker_.waitForDone();
}

void AnimationExport::start(std::shared_ptr<FastRenderer> renderer, std::shared_ptr<Volume> volume,
                            const Session& session, const AnimationRequest& r) {
  if (running_ || !renderer) {
    emit finished(Outcome::Failed, tr("An animation is being exported already."));
    return;
  }
  FrameParams f = session.frame;
  f.width = r.width;
  f.height = r.height;
  try {
    f.validate("animation");
    checkFramePattern(r.pattern.toStdString());
  } catch (const Error& e) {
    emit finished(Outcome::Failed, QString::fromStdString(e.what()));
    return;
  }
  running_ = true;
  cancel_ = false;
  auto* dialog = new QProgressDialog(tr("Rendering %1 frames...").arg(r.frames), tr("Cancel"), 0,
                                     r.frames, dialogParent_);
  dialog->setObjectName("animationProgress");
  dialog->setWindowModality(Qt::WindowModal);
  dialog->setMinimumDuration(300);
  connect(dialog, &QProgressDialog::canceled, this, [this] { cancel_ = true; });
  connect(this, &AnimationExport::progressed, dialog, &QProgressDialog::setValue);
  ImageWriteOptions wo;
  wo.background = glm::vec4(session.background);
  Session scene = session;
  scene.frame = f;
  wo.metadata.emplace_back("description", toJson(scene).dump());
  wo.metadata.emplace_back("renderer", "fast");
  const std::string pattern = r.pattern.toStdString();
  const int frames = r.frames;
  worker_.start([this, renderer, volume, f, wo, pattern, frames, dialog] {
    Outcome outcome = Outcome::Written;
    QString message;
    try {
      const TurntableResult done = renderTurntable(
          f, frames, pattern, [&](const FrameParams& g) { return renderer->render(g); }, wo,
          findOnPath("ffmpeg"),
          [this](int i, int n) {
            emit progressed(i, n);
            return !cancel_.load();
          });
      message = tr("Wrote %1 frames (%2 ...)")
                    .arg(done.frames)
                    .arg(QString::fromStdString(frameFileName(pattern, 0)));
      if (!done.video.empty()) message += tr(" and %1").arg(QString::fromStdString(done.video));
    } catch (const Error& e) {
      const bool cancelled = cancel_.load();
      outcome = cancelled ? Outcome::Cancelled : Outcome::Failed;
      message = cancelled ? tr("Animation export cancelled (the frames so far are kept).")
                          : QString::fromStdString(e.what());
    }
    QMetaObject::invokeMethod(this, [this, outcome, message, dialog] {
      running_ = false;
      dialog->deleteLater();
      emit finished(outcome, message);
    });
  });
}

}  // namespace voxplore::app
