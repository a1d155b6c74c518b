// File > Export Animation: a turntable of the current scene (app/turntable.h) rendered at full
// quality on its own thread, with a progress dialog and Cancel; frames numbered as
// `name_%04d.png`, and an MP4 beside them when ffmpeg is on the PATH. The frames equal
// `voxplore render --session S --size WxH --turntable N`.
#pragma once

#include <QObject>
#include <QString>
#include <QThreadPool>
#include <atomic>
#include <memory>
#include <optional>

#include "render/fast_renderer.h"
#include "session/session.h"

class QWidget;

namespace voxplore::app {

struct AnimationRequest {
  QString pattern;  ///< the frames' file names, with one frame number (frame_%04d.png)
  int frames = 72;
  int width = 0, height = 0;
};

/// Asks for the frame count and size (starting at `frameSize`), then for the file (the name
/// becomes NAME_%04d.EXT); nothing when the user cancels.
std::optional<AnimationRequest> askAnimation(QWidget* parent, QSize frameSize);

class AnimationExport : public QObject {
  Q_OBJECT

 public:
  enum class Outcome { Written, Cancelled, Failed };

  /// The progress dialog is shown over `dialogParent`.
  explicit AnimationExport(QWidget* dialogParent);
  /// Cancels an export in flight and waits for it.
  ~AnimationExport() override;

  /// Renders the turntable of `session` with `renderer` (built for `volume`, both kept alive
  /// while it runs); returns at once, `finished` reports. Refused (Failed) while another runs.
  void start(std::shared_ptr<FastRenderer> renderer, std::shared_ptr<Volume> volume,
             const Session& session, const AnimationRequest& request);
  bool running() const { return running_; }
  /// Cancels the export in flight, as its dialog's Cancel does.
  void cancel() { cancel_ = true; }

 signals:
  /// Written: `message` says what was written; Cancelled or Failed: one sentence saying why.
  void finished(voxplore::app::AnimationExport::Outcome outcome, const QString& message);
  /// Frames done of the total, for the dialog.
  void progressed(int done, int total);

 private:
  QWidget* dialogParent_;
  bool running_ = false;
  std::atomic<bool> cancel_{false};
  QThreadPool worker_;  ///< one thread: renders and writes the frames
};

}  // namespace voxplore::app
