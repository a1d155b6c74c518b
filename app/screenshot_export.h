// Screenshot export: the current scene rendered off-screen at any size up to 8192 x 8192 at full
// quality (a second progressive session of the window's renderer, with a progress dialog and
// Cancel), then encoded and written (PNG, TIFF or EXR, the scene in the metadata) off the UI
// thread (its own thread, not Qt's global pool, which Qt's raster painting needs free). The
// pixels equal `voxplore render --session S --size WxH`, but where the colour legend asked for
// is composited over them.
#pragma once

#include <QImage>
#include <QObject>
#include <QPoint>
#include <QSize>
#include <QString>
#include <QThreadPool>
#include <memory>
#include <optional>
#include <utility>

#include "render/progressive.h"
#include "session/session.h"

class QWidget;

namespace voxplore::app {

/// What the user asked for in the export dialogs.
struct ScreenshotRequest {
  QString path;
  int width = 0, height = 0;
  bool transparent = false;
  bool legend = false;  ///< the colour legend composited into the image, as the view shows it
  /// The values the legend spans, as the view's (a series' over all its steps when the window
  /// uses that range); none: the volume's own range.
  std::optional<std::pair<double, double>> legendSpan;
};

/// Asks for the size (starting at `frameSize`), background and legend (starting at `legend`),
/// then for the file; nothing when the user cancels either.
std::optional<ScreenshotRequest> askScreenshot(QWidget* parent, QSize frameSize, bool legend);

class ScreenshotExport : public QObject {
  Q_OBJECT

 public:
  enum class Outcome { Written, Cancelled, Failed };

  /// Progress dialogs are shown over `dialogParent`.
  explicit ScreenshotExport(QWidget* dialogParent);
  /// Cancels a render in flight (it keeps its own data alive) and waits for a file being written.
  ~ScreenshotExport() override;

  /// Renders `session` with `renderer` (built for `volume`) as `request` says and writes it;
  /// returns at once, `finished` reports. Refused (Failed) while another export runs, or for
  /// a size out of range.
  void start(std::shared_ptr<FastRenderer> renderer, std::shared_ptr<Volume> volume,
             const Session& session, const ScreenshotRequest& request);

 signals:
  /// Written: `message` is the path; Cancelled or Failed: one sentence saying why.
  void finished(voxplore::app::ScreenshotExport::Outcome outcome, const QString& message);
  /// What the export is doing now ("Writing shot.png..."), for the status bar.
  void stage(const QString& text);

 private:
  /// `legend`, when not null, is composited at `legendAt` before the image is written.
  void write(std::shared_ptr<Image> image, const Session& scene, const ScreenshotRequest& r,
             std::shared_ptr<const QImage> legend, QPoint legendAt);
  void end(Outcome outcome, const QString& message);

  QWidget* dialogParent_;
  bool running_ = false;                         ///< an export is rendering or writing
  std::weak_ptr<ProgressiveRenderer> exporter_;  ///< the render in flight
  QThreadPool writer_;                           ///< one thread: encodes and writes the file
};

}  // namespace voxplore::app
