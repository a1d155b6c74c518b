// The main window: render view (and, as the View menu lays them out, three slice views) in the
// centre; transfer-function editor, lighting, render
// settings, cutting and dataset browser in docks (the View menu shows and hides each; geometry and
// dock layout are remembered between runs); menus and shortcuts that follow desktop conventions; a
// status bar with progress for loading, BVH build and export. Loading (VolumeLoader), autosave
// and recovery (Autosave) and screenshot export (ScreenshotExport) are objects of their own
// that work off the UI thread; the window keeps what it is doing in one WindowState.
#pragma once

#include <QMainWindow>
#include <QPointF>
#include <QTimer>
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bvh/bvh.h"
#include "io/series_range.h"
#include "render/progressive.h"
#include "session/session.h"
#include "slice_view.h"
#include "volume_loader.h"
#include "window_state.h"

class QAction;
class QGridLayout;
class QLabel;
class QMenu;
class QProgressBar;
class QPushButton;
class QToolBar;

namespace voxplore::widgets {
class RenderView;
class RulerPanel;
class SliceView;
class ViewAnnotations;
class TransferFunctionEditor;
class TransferFunctionToolbar;
class LightingPanel;
class RenderSettingsPanel;
class DatasetBrowser;
class CuttingPanel;
class TimeBar;
struct RenderSettings;
}  // namespace voxplore::widgets

namespace voxplore::app {

class AnimationExport;
class Autosave;
class CursorProbe;
class MeasureTool;
class ScreenshotExport;
class StepLoader;
struct LoadedStep;
struct AnimationRequest;

/// The axis along which a volume is one voxel thick while the other two are not (a single
/// image, which the slice view across that axis shows), or -1.
int flatAxis(const Volume& volume);

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  /// What the centre shows (View menu): the 3D view alone, the 3D view and the three slices
  /// in a 2 x 2 grid, or one slice (largeSliceAxis) large beside the 3D view and the other two.
  enum class ViewLayout { ThreeD, ThreeDAndSlices, OneSliceLarge };

  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens a file as the user asks for it (File > Open, the dataset browser, recent files, a
  /// drop, the command line): asks whether to save unsaved changes, asks for a raw file's
  /// layout when it has no header format, then loads the volume or session in the background.
  void openPath(const QString& path, const QString& dataset = {});
  /// Loads a volume file (or the built-in sample, kBuiltinSamplePath) in the background, as
  /// given, asking nothing; `dataset` names an HDF5 file's dataset, `raw` a raw file's layout,
  /// `channel` a multi-channel TIFF stack's channel.
  void openVolume(const QString& path, const QString& dataset = {},
                  const std::optional<RawDescriptor>& raw = std::nullopt,
                  std::optional<std::size_t> channel = std::nullopt);
  /// Loads a session file, asking nothing; a broken or newer file is refused and the current
  /// session kept.
  void openSession(const QString& path);
  bool saveSessionTo(const QString& path);
  /// Renders the current scene at width x height at full quality off-screen and writes it.
  /// Returns at once; exportFinished reports the outcome.
  /// With `legend`, the colour legend is composited into the image as the view's overlay
  /// shows it.
  void exportScreenshot(const QString& path, int width, int height, bool transparent,
                        bool legend = false);
  /// Renders the turntable of the current scene (app/animation_export.h) and writes its frames;
  /// returns at once, animationFinished reports.
  void exportAnimation(const AnimationRequest& request);
  AnimationExport* animationExport() const { return animation_; }

  /// Errors go to errorShown (and lastError) instead of a dialog, and no recovery is offered at
  /// start: for tests and scripts. Questions (unsaved changes) are still asked.
  void setQuietErrors(bool quiet) { quietErrors_ = quiet; }
  QString lastError() const { return lastError_; }
  /// The status bar's message.
  QString statusMessage() const;
  /// Restores the window's geometry and dock layout of the last run; closing saves them.
  void restoreLayout();

  WindowState state() const { return state_; }
  bool isLoading() const { return state_ == WindowState::Loading; }
  const Session& session() const { return session_; }
  /// The session file the current session was opened from or saved to ("" when untitled).
  QString sessionPath() const { return sessionPath_; }
  FrameParams currentFrame() const;
  bool hasVolume() const { return bool(volume_); }
  std::shared_ptr<const Volume> volume() const { return volume_; }
  /// The value under the cursor as the status bar shows it ("" while the mouse is not over
  /// the view).
  QString probeMessage() const;
  const CursorProbe* cursorProbe() const { return probe_; }
  const ProgressiveRenderer* progressive() const { return progressive_.get(); }
  std::shared_ptr<FastRenderer> renderer() const { return renderer_; }
  /// The generation of the newest frame the window started (0 before the first).
  std::uint64_t frameGeneration() const { return generation_; }
  widgets::RenderView* view() const { return view_; }
  widgets::TransferFunctionEditor* tfEditor() const { return tfEditor_; }
  widgets::TransferFunctionToolbar* tfToolbar() const { return tfToolbar_; }
  widgets::LightingPanel* lightingPanel() const { return lighting_; }
  widgets::RenderSettingsPanel* settingsPanel() const { return settings_; }
  widgets::DatasetBrowser* browser() const { return browser_; }
  widgets::CuttingPanel* cuttingPanel() const { return cutting_; }
  Autosave* autosaver() const { return autosave_; }
  /// The background loader of volumes and BVHs (tests count the jobs it has seen end).
  const VolumeLoader* loader() const { return loader_; }

  /// Camera edits (the view's mouse and keys make them).
  void orbit(double dAzimuthDeg, double dElevationDeg);
  void setCamera(const Camera& camera);
  /// While interacting only the coarse passes render; full quality follows when it ends.
  void setInteracting(bool interacting);
  /// The camera looking along `forward` at the volume's centre with `up`, fitted to it.
  void showAxisView(glm::dvec3 forward, glm::dvec3 up);
  /// Names the standard views by the patient's sides when the volume has patient axes.
  void nameAxisViews();
  /// Refits the camera to the volume keeping its direction.
  void fitToVolume();

  /// The layout of the centre; the 3D view and its state stay as they are (main_window_slices.cpp).
  void setViewLayout(ViewLayout layout);
  ViewLayout viewLayout() const { return layout_; }
  /// The slice view across `axis` (0 x, 1 y, 2 z).
  widgets::SliceView* sliceView(int axis) const { return slices_[std::size_t(axis)]; }
  /// The shared crosshair point (a voxel index) the slice views follow.
  widgets::VoxelIndex cursorPoint() const { return cursorPoint_; }
  void setCursorPoint(const widgets::VoxelIndex& point);
  /// The slice shown large in the One Slice Large layout (0 x, 1 y, 2 z); choosing one shows
  /// that layout.
  void setLargeSliceAxis(int axis);
  int largeSliceAxis() const { return largeAxis_; }
  /// What the 3D view draws of the slice planes while the slices are shown (View menu):
  /// nothing, their outlines over the image, or opaque slices in the image
  /// (docs/rendering-model.md, section 12).
  enum class SlicePlanes { Off, Outlines, Opaque };
  void setSlicePlanes(SlicePlanes planes);
  SlicePlanes slicePlanes() const { return slicePlanes_; }
  /// Grey or transfer-function colours in the slice view across `axis`.
  void setSliceColors(int axis, widgets::SliceView::Colors colors);
  /// The opaque slices the frame carries: the three slice views' slices, colours and
  /// window/levels with Opaque Slices chosen while the slices are shown, else none.
  OpaqueSlices opaqueSlices() const;

  /// The ruler tool (Tools > Measure, main_window_measure.cpp).
  MeasureTool* measureTool() const { return measure_; }
  QAction* measureAction() const { return measureAction_; }
  widgets::ViewAnnotations* annotations() const { return annotations_; }
  widgets::RulerPanel* rulerPanel() const { return rulerPanel_; }
  void deleteRuler(int index);
  /// Moves end point `end` (0: a, 1: b) of ruler `index` to `world`.
  void moveRulerEnd(int index, int end, glm::dvec3 world);
  void deleteAllRulers();

  static QString autosavePath();
  /// Queues the session for the autosave file when modified (the 60 s timer calls it); true
  /// when a write was queued.
  bool autosave();
  /// Opens the autosaved session as an untitled, modified session (after a crash).
  void recoverAutosave();
  /// Refreshes the overlay and progress bar from the renderer's status (also every 100 ms).
  void updateStatus();

  /// A series' time bar (main_window_time.cpp); shown for a series only.
  widgets::TimeBar* timeBar() const { return timeBar_; }
  /// The steps of the volume's series (1: a volume) and the step on screen.
  std::size_t timeSteps() const { return timeSteps_; }
  std::size_t shownTimeStep() const { return shownStep_; }
  /// Shows step t of the series: loaded and its BVH built in the background while the step
  /// before stays on screen; the session keeps t (and is modified). timeStepShown follows.
  void setTimeStep(std::size_t t);
  /// "Range over all steps": the histogram and the value range (presets, iso value, legend) of
  /// all the series' steps, computed in the background once per series (progress and Cancel in
  /// the status bar), or (off) of the step shown. The session keeps the choice.
  void setRangeOverAllSteps(bool on);
  /// The values the histogram, presets, iso value and legend span now.
  std::pair<double, double> valueSpan() const;
  /// The all-steps range is being computed.
  bool computingSeriesRange() const { return bool(rangeJob_); }

 signals:
  void volumeLoaded();
  void sessionOpened();
  /// A step of the series is on screen (its first frame requested).
  void timeStepShown(int step);
  void errorShown(const QString& message);
  void exportFinished(bool ok, const QString& message);
  void animationFinished(bool ok, const QString& message);

 protected:
  void closeEvent(QCloseEvent*) override;
  void dragEnterEvent(QDragEnterEvent*) override;
  void dropEvent(QDropEvent*) override;

 private:
  /// What the load in flight becomes when it succeeds.
  struct PendingLoad {
    enum class Kind { Volume, Session, Recovery } kind = Kind::Volume;
    QString path;                    ///< the volume file (for sessions, resolved)
    SessionVolume volume;            ///< how it is read
    std::optional<Session> session;  ///< Session and Recovery: the session to show
    QString sessionPath;             ///< Session: the file it came from
  };
  /// What the status bar shows: a message, or an error (in red); the last two kinds clear
  /// themselves when their cause is past (an autosave written, a frame that renders again).
  enum class StatusKind { Info, Error, AutosaveError, RenderError };

  void buildDocks();
  /// The Cutting panel edits session_.frame.clip and session_.disabledPlanes (main_window_cut.cpp).
  void connectCutting();
  /// The Render settings panel's edits into the session and the frame (main_window_view.cpp).
  void renderSettingsEdited(const widgets::RenderSettings& s);
  void showCut();  ///< the Cutting panel follows the volume and session_
  /// "Clip here": a plane through the view's centre facing the camera (docs/rendering-model.md,
  /// section 9).
  void clipHere();
  /// The 3D view draws the crop box (within the volume) as the frame's camera sees it.
  void showCropBoxInView(const FrameParams& frame);
  void buildTransferFunctionDock();
  void buildMenus();
  void buildFileMenu();
  void buildViewMenu();
  void buildStatusBar();
  void connectView();
  /// The value under the cursor, the standard views and the legend (main_window_view.cpp).
  void buildProbe();
  /// Says once, when a volume's mapped file is cut short or changed on disk (checked every
  /// few seconds), that the view no longer shows the file (Volume::fileProblem).
  void watchVolumeFile();
  /// A ruler's length in the view's unit ("12.35 mm").
  QString rulerLength(const Ruler& r) const;
  /// "Ruler 2: 12.35 mm" for session_.rulers[index], as the panel and the status bar say it.
  QString rulerText(std::size_t index) const;
  void addViewActions(QMenu* viewMenu);
  void probeCursor();   ///< probes the hovered pixel of the current frame, if any
  void frameChanged();  ///< the probe and the legend follow a new frame
  /// The centre: the 3D view and the slice views in a grid (main_window_slices.cpp).
  void buildCentre();
  void addLayoutActions(QMenu* viewMenu);
  /// Runs a user's change to the slice views; marks the session modified when it changed the
  /// opaque slices the frame carries.
  void editSlices(const std::function<void()>& change);
  void slicesFollowVolume();  ///< a new volume: the slices show it, the point at its centre
  /// The 3D view's outlines, or its opaque slices (a new frame when they change), follow the
  /// slices, layout and option.
  void showSlicePlanes();
  /// A session with opaque slices: Opaque Slices, the slices at its planes and in their colours.
  void slicesFollowSession();
  void addSliceActions(QMenu* viewMenu);
  /// The layout, large slice, slice planes and slice colours of the last run (restoreLayout and
  /// saveLayout).
  void restoreViewChoices();
  void saveViewChoices() const;
  /// The ruler tool, its panel and the 3D view's annotations (main_window_measure.cpp).
  void buildMeasure();
  void buildToolsMenu();
  void showRulers();              ///< the panel, the 3D view and the slices follow session_.rulers
  void showMeasureProgress();     ///< the half-made ruler and the Cancel action
  void annotationsFollowFrame();  ///< the 3D view's annotations follow the camera and frame size
  void setState(WindowState next);
  /// The one way the status bar changes: `text` replaces what it showed, in red for an error,
  /// in full in its tooltip.
  void setStatus(StatusKind kind, const QString& text);
  /// An error: in the status bar (setStatus), errorShown, and a dialog unless errors are quiet.
  void showError(const QString& message);
  /// Asks Save / Discard / Cancel when the session has unsaved changes; true to go on.
  bool maySessionBeReplaced(const QString& question);
  void askRawLayout(const QString& path);
  void loadSessionFile(const QString& path, PendingLoad::Kind kind);
  void startLoad(PendingLoad load);
  void loadFinished(const LoadedVolume& result);
  void showLoadedSession();  ///< the panels follow session_
  void fileOpened(const QString& path);
  void rebuildBvh(int leafSize);
  void bvhRebuilt(std::shared_ptr<FastRenderer> renderer, const QString& error);
  /// A new progressive session on `renderer` (built for `volume`), replacing the current one.
  void useRenderer(std::shared_ptr<FastRenderer> renderer, std::shared_ptr<Volume> volume);
  void requestRender();
  void markModified();
  void updateTitle();
  void offerRecovery();
  void pan(double dx, double dy);
  void zoom(double factor);
  void resetCamera();
  /// The session with the view's frame size, as a file should hold it.
  Session sessionToSave() const;
  void saveLayout();

  widgets::RenderView* view_ = nullptr;
  widgets::TransferFunctionEditor* tfEditor_ = nullptr;
  widgets::TransferFunctionToolbar* tfToolbar_ = nullptr;
  widgets::LightingPanel* lighting_ = nullptr;
  widgets::RenderSettingsPanel* settings_ = nullptr;
  widgets::DatasetBrowser* browser_ = nullptr;
  widgets::CuttingPanel* cutting_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QPushButton* cancelLoad_ = nullptr;
  QLabel* statusText_ = nullptr;
  QAction* orthoAction_ = nullptr;
  QAction* legendAction_ = nullptr;
  std::vector<QAction*> axisViewActions_;  ///< the standard views, in kAxisViews' order
  QLabel* probeLabel_ = nullptr;
  CursorProbe* probe_ = nullptr;
  std::optional<QPointF> hover_;  ///< the mouse over the view (widget pixels)
  std::array<widgets::SliceView*, 3> slices_{};
  QGridLayout* centreGrid_ = nullptr;
  QAction* layoutActions_[3] = {};
  QAction* bilinearAction_ = nullptr;
  QAction* largeActions_[3] = {};
  QAction* planeActions_[3] = {};
  QAction* colorSlicesAction_ = nullptr;
  int largeAxis_ = 2;
  SlicePlanes slicePlanes_ = SlicePlanes::Outlines;
  OpaqueSlices slicesShown_;  ///< the opaque slices of the last frame requested
  MeasureTool* measure_ = nullptr;
  widgets::ViewAnnotations* annotations_ = nullptr;
  widgets::RulerPanel* rulerPanel_ = nullptr;
  QAction* measureAction_ = nullptr;
  QAction* cancelRulerAction_ = nullptr;
  QAction* deleteAllAction_ = nullptr;
  ViewLayout layout_ = ViewLayout::ThreeD;
  widgets::VoxelIndex cursorPoint_{0, 0, 0};
  QTimer statusTimer_, interactionTimer_, fileWatchTimer_;
  QString fileProblemShown_;  ///< the last file problem said (each is said once)
  VolumeLoader* loader_ = nullptr;
  Autosave* autosave_ = nullptr;
  ScreenshotExport* export_ = nullptr;
  AnimationExport* animation_ = nullptr;
  void setUpAnimationExport();                                  ///< (main_window_animation.cpp)
  void buildTimeBar();                                          ///< (main_window_time.cpp)
  void showSeries(const QString& path, const LoadedVolume& r);  ///< a load's series, if any
  void stepLoaded(const LoadedStep& r);
  void timeStepAfterRebuild();  ///< the slider's step follows once a BVH rebuild ends
  /// The all-steps range of the series shown, when it is chosen and known; else null.
  const SeriesRange* allStepsRange() const;
  std::string seriesKey() const;       ///< the series shown, as seriesRanges_ knows it
  void startSeriesRange();             ///< computes the all-steps range in the background
  void cancelSeriesRange();            ///< drops the computation in flight, if any (no message)
  void cancelSeriesRangeAsked();       ///< the status bar's Cancel: the step's range again
  double seriesRangeProgress() const;  ///< its progress, 0 to 1
  /// The histogram and value range follow the choice: all steps' when known, else the step's.
  void showValueRange();
  struct RangeJob;
  std::shared_ptr<RangeJob> rangeJob_;
  std::map<std::string, SeriesRange> seriesRanges_;  ///< per series, computed once
  QString seriesPath_;                               ///< the series shown
  widgets::TimeBar* timeBar_ = nullptr;
  QToolBar* timeToolBar_ = nullptr;
  StepLoader* steps_ = nullptr;
  std::size_t timeSteps_ = 1, shownStep_ = 0;

  WindowState state_ = WindowState::Empty;
  std::optional<PendingLoad> pending_;  ///< while Loading
  Session session_;
  QString sessionPath_;
  std::shared_ptr<Volume> volume_;
  std::shared_ptr<FastRenderer> renderer_;
  std::unique_ptr<ProgressiveRenderer> progressive_;
  std::uint64_t generation_ = 0;
  ProgressiveSettings progressiveSettings_;
  int leafSize_ = kDefaultLeafSize;  ///< asked for; the renderer's may lag while building
  bool interacting_ = false;         ///< a drag is in progress (not the window's state)
  bool quietErrors_ = false;
  StatusKind statusKind_ = StatusKind::Info;
  QString lastError_;
  std::string lastRenderError_;
  QString samplingNote_;  ///< why the step is not the one asked for, or ""
};

}  // namespace voxplore::app
