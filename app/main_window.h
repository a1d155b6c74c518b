// The main window: render view in the centre; transfer-function editor, lighting, render
// settings and dataset browser in docks; menus and shortcuts that follow desktop conventions;
// a status bar with progress for loading, BVH build and export. Loading and exporting run off
// the UI thread; sessions save atomically, autosave every 60 s while modified, and are offered
// back after a crash.
#pragma once

#include <QFutureWatcher>
#include <QMainWindow>
#include <QTimer>
#include <atomic>
#include <memory>

#include "bvh/bvh.h"
#include "render/progressive.h"
#include "session/session.h"

class QAction;
class QLockFile;
class QLabel;
class QProgressBar;
class QPushButton;
class QComboBox;
class QCheckBox;
class QDoubleSpinBox;

namespace voxplore::widgets {
class RenderView;
class TransferFunctionEditor;
class LightingPanel;
class RenderSettingsPanel;
class DatasetBrowser;
struct RenderSettings;
}  // namespace voxplore::widgets

namespace voxplore::app {

/// What a background load produces.
struct LoadedVolume {
  std::shared_ptr<Volume> volume;
  std::shared_ptr<FastRenderer> renderer;
  Histogram histogram;
  std::string error;  ///< one sentence when loading failed
};

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens a volume file (or the built-in sample, kBuiltinSamplePath) in the background;
  /// `dataset` names the dataset of an HDF5 file.
  void openVolume(const QString& path, const QString& dataset = {});
  /// Opens a session file; a broken or newer file is refused and the current session kept.
  void openSession(const QString& path);
  /// Opens a session or a volume by its name.
  void openPath(const QString& path, const QString& dataset = {});
  bool saveSessionTo(const QString& path);
  /// Renders the current scene at width x height at full quality off-screen and writes it.
  /// Returns at once; exportFinished reports the outcome.
  void exportScreenshot(const QString& path, int width, int height, bool transparent);

  /// Errors go to errorShown (and lastError) instead of a dialog: for tests and scripts.
  void setQuietErrors(bool quiet) { quietErrors_ = quiet; }
  QString lastError() const { return lastError_; }

  const Session& session() const { return session_; }
  /// The session file the current session was opened from or saved to ("" when untitled).
  QString sessionPath() const { return sessionPath_; }
  FrameParams currentFrame() const;
  bool isLoading() const { return loading_; }
  bool hasVolume() const { return bool(volume_); }
  const ProgressiveRenderer* progressive() const { return progressive_.get(); }
  std::shared_ptr<FastRenderer> renderer() const { return renderer_; }
  widgets::RenderView* view() const { return view_; }
  widgets::TransferFunctionEditor* tfEditor() const { return tfEditor_; }
  widgets::LightingPanel* lightingPanel() const { return lighting_; }
  widgets::RenderSettingsPanel* settingsPanel() const { return settings_; }
  widgets::DatasetBrowser* browser() const { return browser_; }
  /// Camera edits the view makes (also used by tests).
  void orbit(double dAzimuthDeg, double dElevationDeg);
  void setCamera(const Camera& camera);
  void setInteracting(bool interacting);

  static QString autosavePath();
  /// Writes the session to autosavePath() when modified (the 60 s timer calls it); true when
  /// written.
  bool autosave();
  /// Opens the autosaved session as an untitled, modified session (after a crash).
  void recoverAutosave();
  /// Refreshes the overlay and progress bar from the renderer's status (also every 100 ms).
  void updateStatus();

 signals:
  void volumeLoaded();
  void sessionOpened();
  void errorShown(const QString& message);
  void exportFinished(bool ok, const QString& message);

 protected:
  void closeEvent(QCloseEvent*) override;
  void dragEnterEvent(QDragEnterEvent*) override;
  void dropEvent(QDropEvent*) override;

 private:
  void buildMenus();
  void buildDocks();
  void showError(const QString& message);
  void startLoad(const QString& path, const SessionVolume& sv, std::optional<Session> session);
  void loadFinished(LoadedVolume result, bool cancelled);
  void requestRender();
  void markModified();
  void updateTitle();
  void offerRecovery();
  void addRecent(const QString& path);
  void pan(double dx, double dy);
  void rebuildBvh(int leafSize);
  /// A new progressive session on `renderer` (built for `volume`), replacing the current one.
  void useRenderer(std::shared_ptr<FastRenderer> renderer, std::shared_ptr<Volume> volume);
  void zoom(double factor);
  void resetCamera();

  widgets::RenderView* view_ = nullptr;
  widgets::TransferFunctionEditor* tfEditor_ = nullptr;
  widgets::LightingPanel* lighting_ = nullptr;
  widgets::RenderSettingsPanel* settings_ = nullptr;
  widgets::DatasetBrowser* browser_ = nullptr;
  QComboBox* tfPreset_ = nullptr;
  QCheckBox* tfLog_ = nullptr;
  QDoubleSpinBox *zoomLo_ = nullptr, *zoomHi_ = nullptr, *opacityScale_ = nullptr;
  QDoubleSpinBox *pointValue_ = nullptr, *pointOpacity_ = nullptr;  ///< the selected point
  QProgressBar* progress_ = nullptr;
  QPushButton* cancelLoad_ = nullptr;
  QLabel* statusText_ = nullptr;
  QTimer statusTimer_, autosaveTimer_, interactionTimer_;

  Session session_;
  QString sessionPath_;
  std::shared_ptr<Volume> volume_;
  std::shared_ptr<FastRenderer> renderer_;
  std::unique_ptr<ProgressiveRenderer> progressive_;
  std::weak_ptr<ProgressiveRenderer> exporter_;  ///< a screenshot being rendered
  ProgressiveSettings progressiveSettings_;
  bool interacting_ = false;
  bool loading_ = false;
  bool quietErrors_ = false;
  QString lastError_;
  std::shared_ptr<std::atomic<double>> loadProgress_, rebuildProgress_;
  std::shared_ptr<std::atomic<bool>> loadCancel_;
  std::uint64_t loadId_ = 0;  ///< the newest load; older ones are superseded
  std::optional<Session> pendingSession_;
  QString pendingPath_;
  std::string pendingDataset_;
  bool exporting_ = false;
  bool recovering_ = false, recoverNext_ = false;
  QString pendingSessionPath_;
  std::string lastRenderError_;
  std::unique_ptr<QLockFile> autosaveLock_;
  bool ownsAutosave_ = false;
  QAction* orthoAction_ = nullptr;
  bool rebuilding_ = false;
  int leafSize_ = kDefaultLeafSize;
};

}  // namespace voxplore::app
