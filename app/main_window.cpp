#include "main_window.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDir>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QLocale>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QStatusBar>
#include <QUrl>
#include <QVBoxLayout>
#include <glm/geometric.hpp>

#include "animation_export.h"
#include "autosave.h"
#include "camera_control.h"
#include "core/orientation.h"
#include "cutting_panel.h"
#include "dataset_browser.h"
#include "file_memory.h"
#include "help.h"
#include "io/dicom.h"
#include "io/raw_import.h"
#include "io/volume_io.h"
#include "kernels/dispatch.h"
#include "kernels/march.h"
#include "lighting_panel.h"
#include "raw_import_dialog.h"
#include "render_view.h"
#include "screenshot_export.h"
#include "scrolled_panel.h"
#include "settings_panel.h"
#include "step_loader.h"
#include "tf_editor.h"
#include "tf_toolbar.h"

namespace voxplore::app {

namespace {

QString qs(const std::string& s) {
  return QString::fromStdString(s);
}

/// The platform's keys for `key`, or `fallback` on a platform that has none for it.
void withShortcut(QAction* action, QKeySequence::StandardKey key, const QKeySequence& fallback) {
  action->setShortcuts(key);
  if (action->shortcuts().isEmpty()) action->setShortcut(fallback);
}

/// Bumped when the docks change, so a layout saved by an older version is not restored.
constexpr int kLayoutVersion = 3;

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Voxplore");
  // The default size, within the screen (a 1280 x 720 laptop screen included).
  QSize size(1280, 860);
  if (const QScreen* s = screen()) size = size.boundedTo(s->availableGeometry().size());
  resize(size);
  view_ = new widgets::RenderView(this);
  view_->setObjectName("renderView");
  buildCentre();
  setAcceptDrops(true);  // a volume or session dropped on the window opens
  loader_ = new VolumeLoader(this);
  connect(loader_, &VolumeLoader::loaded, this, &MainWindow::loadFinished);
  connect(loader_, &VolumeLoader::rebuilt, this, &MainWindow::bvhRebuilt);
  connect(loader_, &VolumeLoader::sized, this, [this](const QString& size) {
    if (state_ == WindowState::Loading && pending_)
      setStatus(StatusKind::Info,
                tr("Loading %1 (%2)...").arg(QFileInfo(pending_->path).fileName(), size));
  });
  export_ = new ScreenshotExport(this);
  connect(export_, &ScreenshotExport::stage, this,
          [this](const QString& text) { setStatus(StatusKind::Info, text); });
  connect(export_, &ScreenshotExport::finished, this,
          [this](ScreenshotExport::Outcome outcome, const QString& message) {
            if (outcome == ScreenshotExport::Outcome::Written)
              setStatus(StatusKind::Info, tr("Exported %1").arg(QFileInfo(message).fileName()));
            else if (outcome == ScreenshotExport::Outcome::Cancelled)
              setStatus(StatusKind::Info, tr("Export: %1").arg(message));
            else
              showError(message);
            emit exportFinished(outcome == ScreenshotExport::Outcome::Written, message);
          });
  setUpAnimationExport();
  buildDocks();
  buildTimeBar();
  buildMenus();
  buildStatusBar();
  connectView();
  buildProbe();
  watchVolumeFile();

  statusTimer_.setInterval(100);
  connect(&statusTimer_, &QTimer::timeout, this, &MainWindow::updateStatus);
  statusTimer_.start();
  autosave_ = new Autosave(
      [this]() -> std::optional<Session> {
        if (!isWindowModified() || !volume_) return std::nullopt;
        return sessionToSave();
      },
      this);
  // Autosave is best effort: a failure is an error in the status bar, not a dialog, and a
  // later write that works clears it.
  connect(autosave_, &Autosave::failed, this, [this](const QString& m) {
    setStatus(StatusKind::AutosaveError, tr("Autosave failed: %1").arg(m));
  });
  connect(autosave_, &Autosave::written, this, [this] {
    if (statusKind_ == StatusKind::AutosaveError) setStatus(StatusKind::Info, {});
  });
  settings_->setInstructionSet(qs(simdTargetName()));
  browser_->setRecentFiles(recentFiles());
  const QString folder = lastFolder();
  browser_->setRoot(!folder.isEmpty() && QFileInfo(folder).isDir() ? folder : QDir::currentPath());
  updateTitle();
  QTimer::singleShot(0, this, &MainWindow::offerRecovery);
}

MainWindow::~MainWindow() {
  progressive_.reset();  // joins the render threads before the volume goes
  cancelSeriesRange();   // its job stops at its next progress report
}

void MainWindow::buildTransferFunctionDock() {
  auto* box = new QWidget(this);
  auto* layout = new QVBoxLayout(box);
  layout->setContentsMargins(4, 4, 4, 4);
  tfEditor_ = new widgets::TransferFunctionEditor(box);
  tfToolbar_ = new widgets::TransferFunctionToolbar(tfEditor_, box);
  layout->addWidget(tfToolbar_);
  layout->addWidget(tfEditor_, 1);
  auto* dock = new QDockWidget(tr("Transfer function"), this);
  dock->setObjectName("tfDock");
  dock->setWidget(box);
  addDockWidget(Qt::BottomDockWidgetArea, dock);
  connect(tfToolbar_, &widgets::TransferFunctionToolbar::errorOccurred, this,
          &MainWindow::showError);
  connect(tfToolbar_, &widgets::TransferFunctionToolbar::message, this,
          [this](const QString& text) { setStatus(StatusKind::Info, text); });
  connect(tfEditor_, &widgets::TransferFunctionEditor::transferFunctionChanged, this,
          [this](const TransferFunction& tf, bool dragging) {
            session_.frame.tf = tf;
            setInteracting(dragging);
            markModified();
            requestRender();
          });
}

void MainWindow::buildDocks() {
  buildTransferFunctionDock();

  lighting_ = new widgets::LightingPanel(this);
  auto* lightDock = new QDockWidget(tr("Lighting"), this);
  lightDock->setObjectName("lightingDock");
  lightDock->setWidget(scrolled(lighting_, lightDock));
  addDockWidget(Qt::RightDockWidgetArea, lightDock);
  connect(lighting_, &widgets::LightingPanel::lightingChanged, this, [this](const Lighting& l) {
    session_.frame.lighting = l;
    markModified();
    requestRender();
  });

  settings_ = new widgets::RenderSettingsPanel(this);
  auto* settingsDock = new QDockWidget(tr("Render settings"), this);
  settingsDock->setObjectName("settingsDock");
  settingsDock->setWidget(scrolled(settings_, settingsDock));
  // Tabs: the two tall panels share the right side, so it fits a laptop screen.
  tabifyDockWidget(lightDock, settingsDock);
  cutting_ = new widgets::CuttingPanel(this);
  auto* cutDock = new QDockWidget(tr("Cutting"), this);
  cutDock->setObjectName("cuttingDock");
  cutDock->setWidget(scrolled(cutting_, cutDock));
  tabifyDockWidget(settingsDock, cutDock);
  connectCutting();
  session_.frame.sampling = settings_->settings().sampling;
  connect(settings_, &widgets::RenderSettingsPanel::settingsChanged, this,
          &MainWindow::renderSettingsEdited);

  browser_ = new widgets::DatasetBrowser(this);
  auto* browserDock = new QDockWidget(tr("Datasets"), this);
  browserDock->setObjectName("browserDock");
  browserDock->setWidget(browser_);
  addDockWidget(Qt::LeftDockWidgetArea, browserDock);
  connect(browser_, &widgets::DatasetBrowser::openRequested, this,
          [this](const QString& path, const QString& dataset) { openPath(path, dataset); });
  // The side panels start at a share of the window, so a small one leaves the view room.
  const int w = width();
  resizeDocks({browserDock, lightDock}, {std::clamp(w / 6, 150, 260), std::clamp(w / 5, 200, 300)},
              Qt::Horizontal);
  buildMeasure();
  lightDock->raise();
}

void MainWindow::buildStatusBar() {
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setMaximumWidth(220);
  progress_->setVisible(false);
  cancelLoad_ = new QPushButton(tr("Cancel"), this);
  cancelLoad_->setObjectName("cancelLoad");
  cancelLoad_->setVisible(false);
  statusText_ = new QLabel(this);
  statusText_->setObjectName("statusText");
  // A long message is cut at the window's edge rather than widening the window.
  statusText_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
  statusBar()->addWidget(statusText_, 1);
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(cancelLoad_);
  connect(cancelLoad_, &QPushButton::clicked, loader_, &VolumeLoader::cancel);
  connect(cancelLoad_, &QPushButton::clicked, this, &MainWindow::cancelSeriesRangeAsked);
}

void MainWindow::connectView() {
  connect(view_, &widgets::RenderView::orbitRequested, this, &MainWindow::orbit);
  connect(view_, &widgets::RenderView::panRequested, this, &MainWindow::pan);
  connect(view_, &widgets::RenderView::zoomRequested, this, &MainWindow::zoom);
  connect(view_, &widgets::RenderView::resetRequested, this, &MainWindow::resetCamera);
  connect(view_, &widgets::RenderView::fitRequested, this, &MainWindow::fitToVolume);
  connect(view_, &widgets::RenderView::interactionStarted, this, [this] {
    interactionTimer_.stop();  // a drag right after a wheel step stays coarse
    setInteracting(true);
  });
  connect(view_, &widgets::RenderView::interactionFinished, this,
          [this] { interactionTimer_.start(); });
  connect(view_, &widgets::RenderView::frameSizeChanged, this, [this] { requestRender(); });
  connect(view_, &widgets::RenderView::tileShown, this, [this] {
    if (progressive_) view_->setStatus(progressive_->status(), qs(simdTargetName()));
  });
  interactionTimer_.setSingleShot(true);
  interactionTimer_.setInterval(150);  // full quality resumes when input stops
  connect(&interactionTimer_, &QTimer::timeout, this, [this] { setInteracting(false); });
}

void MainWindow::buildMenus() {
  buildFileMenu();

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = edit->addAction(tr("&Undo Transfer Function Edit"), tfEditor_,
                                  &widgets::TransferFunctionEditor::undo);
  undo->setShortcuts(QKeySequence::Undo);
  QAction* redo = edit->addAction(tr("&Redo"), tfEditor_, &widgets::TransferFunctionEditor::redo);
  redo->setShortcuts(QKeySequence::Redo);

  buildViewMenu();
  buildToolsMenu();

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  QAction* keys =
      help->addAction(tr("&Keyboard Shortcuts"), this, [this] { showShortcuts(this, menuBar()); });
  keys->setShortcut(QKeySequence(Qt::Key_F1));
  help->addAction(tr("&User Guide"), this, [this] { showUserGuide(this); });
  help->addSeparator();
  help->addAction(tr("&About Voxplore"), this, [this] {
    QMessageBox::about(
        this, tr("About Voxplore"),
        tr("Voxplore %1\nCPU volume rendering with a coherent packet BVH.\nInstruction set: %2")
            .arg(QApplication::applicationVersion(), qs(simdTargetName())));
  });
}

void MainWindow::buildFileMenu() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open..."), this, [this] {
    const QString filter = tr("Volumes and sessions (%1);;All files (*)")
                               .arg(widgets::DatasetBrowser::nameFilters().join(' '));
    const QString path =
        QFileDialog::getOpenFileName(this, tr("Open volume or session"), browser_->root(), filter);
    if (!path.isEmpty()) openPath(path);
  });
  open->setShortcut(QKeySequence::Open);
  file->addAction(tr("Open &Sample Volume"), this, [this] { openPath(kBuiltinSamplePath); });
  file->addSeparator();
  QAction* save = file->addAction(tr("&Save Session"), this, [this] {
    QString path = sessionPath_;
    if (path.isEmpty())
      path = QFileDialog::getSaveFileName(this, tr("Save session"), "scene.voxplore",
                                          tr("Sessions (*.voxplore)"));
    if (!path.isEmpty()) saveSessionTo(path);
  });
  save->setShortcut(QKeySequence::Save);
  QAction* saveAs = file->addAction(tr("Save Session &As..."), this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save session"), "scene.voxplore",
                                                      tr("Sessions (*.voxplore)"));
    if (!path.isEmpty()) saveSessionTo(path);
  });
  withShortcut(saveAs, QKeySequence::SaveAs, QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
  QAction* shot = file->addAction(tr("&Export Screenshot..."), this, [this] {
    if (const auto r = askScreenshot(this, view_->frameSize(), legendAction_->isChecked()))
      exportScreenshot(r->path, r->width, r->height, r->transparent, r->legend);
  });
  shot->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
  file->addAction(tr("Export &Animation..."), this, [this] {
    if (const auto r = askAnimation(this, view_->frameSize())) exportAnimation(*r);
  });
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  withShortcut(quit, QKeySequence::Quit, QKeySequence(Qt::CTRL | Qt::Key_Q));
}

void MainWindow::buildViewMenu() {
  QMenu* viewMenu = menuBar()->addMenu(tr("&View"));
  viewMenu->addAction(tr("&Reset Camera"), this, &MainWindow::resetCamera);
  QAction* overlay =
      viewMenu->addAction(tr("&Overlay"), this, [this](bool on) { view_->setOverlayVisible(on); });
  overlay->setCheckable(true);
  overlay->setChecked(view_->overlayVisible());
  connect(view_, &widgets::RenderView::overlayToggled, overlay, &QAction::setChecked);
  orthoAction_ = viewMenu->addAction(tr("&Orthographic Projection"), this, [this](bool on) {
    Camera& c = session_.frame.camera;
    // An orthographic view as high as the perspective one is at the focal point.
    if (on && c.projection == Projection::Perspective) c.height = viewHeight(c);
    c.projection = on ? Projection::Orthographic : Projection::Perspective;
    markModified();
    requestRender();
  });
  orthoAction_->setCheckable(true);
  addViewActions(viewMenu);
  // Every panel, so a closed one can come back.
  viewMenu->addSection(tr("Panels"));
  for (QDockWidget* dock : findChildren<QDockWidget*>())
    viewMenu->addAction(dock->toggleViewAction());
}

void MainWindow::setState(WindowState next) {
  if (!isTransition(state_, next))
    qWarning("voxplore: the window went from %s to %s, not a transition it has", stateName(state_),
             stateName(next));
  state_ = next;
  const bool busy = next == WindowState::Loading || next == WindowState::RebuildingBvh;
  if (busy && !progress_->isVisible()) progress_->setValue(0);
  progress_->setVisible(busy || rangeJob_);
  cancelLoad_->setVisible(busy || rangeJob_);  // a load, a BVH build or the range of all steps
}

QString MainWindow::statusMessage() const {
  return statusText_->text();
}

void MainWindow::setStatus(StatusKind kind, const QString& text) {
  statusKind_ = kind;
  statusText_->setStyleSheet(kind == StatusKind::Info ? QString() : QString("color: #c0392b"));
  statusText_->setText(text);
  statusText_->setToolTip(text);  // the label cuts a long message at the window's edge
}

void MainWindow::showError(const QString& message) {
  lastError_ = message;
  setStatus(StatusKind::Error, message);
  emit errorShown(message);
  if (!quietErrors_) QMessageBox::warning(this, tr("Voxplore"), message);
}

FrameParams MainWindow::currentFrame() const {
  FrameParams f = session_.frame;
  const QSize s = view_->frameSize();
  f.width = s.width();
  f.height = s.height();
  f.slices = opaqueSlices();
  return f;
}

bool MainWindow::maySessionBeReplaced(const QString& question) {
  if (!isWindowModified()) return true;
  QMessageBox box(QMessageBox::Question, tr("Unsaved changes"), question,
                  QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, this);
  box.setObjectName("unsavedChanges");
  box.setDefaultButton(QMessageBox::Save);
  const int answer = box.exec();
  if (answer == QMessageBox::Discard) return true;
  if (answer != QMessageBox::Save) return false;
  QString path = sessionPath_;
  if (path.isEmpty())
    path = QFileDialog::getSaveFileName(this, tr("Save session"), "scene.voxplore",
                                        tr("Sessions (*.voxplore)"));
  return !path.isEmpty() && saveSessionTo(path);
}

void MainWindow::openPath(const QString& path, const QString& dataset) {
  const QString name =
      path == kBuiltinSamplePath ? tr("the sample volume") : QFileInfo(path).fileName();
  if (!maySessionBeReplaced(tr("Save the changes to the session before opening %1?").arg(name)))
    return;
  if (path.endsWith(".voxplore", Qt::CaseInsensitive)) {
    openSession(path);
    return;
  }
  bool raw = false;
  try {
    raw = needsRawLayout(path.toStdString());
  } catch (const std::exception& e) {
    showError(qs(e.what()));
    return;
  }
  if (raw)
    askRawLayout(path);
  else
    openVolume(path, dataset);
}

void MainWindow::askRawLayout(const QString& path) {
  RawDescriptor initial;
  if (const auto remembered = rememberedRawLayout(path))
    initial = *remembered;
  else
    initial = suggestRawLayout(path.toStdString(), std::uint64_t(QFileInfo(path).size()));
  auto* dialog = new widgets::RawImportDialog(path, initial, this);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  connect(dialog, &QDialog::accepted, this,
          [this, dialog] { openVolume(dialog->path(), {}, dialog->descriptor()); });
  dialog->open();  // window-modal; returns at once
}

void MainWindow::openVolume(const QString& path, const QString& dataset,
                            const std::optional<RawDescriptor>& raw,
                            std::optional<std::size_t> channel) {
  PendingLoad load;
  load.path = path;
  load.volume.path = path == kBuiltinSamplePath ? path.toStdString()
                                                : QFileInfo(path).absoluteFilePath().toStdString();
  load.volume.dataset = dataset.toStdString();
  // For DICOM the name is a series (the dataset browser's list, --series), kept by its UID.
  try {
    if (!dataset.isEmpty() && path != kBuiltinSamplePath &&
        detectVolumeFormat(path.toStdString(), raw.has_value()) == VolumeFormat::Dicom) {
      load.volume.series = dicomSeriesUid(path.toStdString(), dataset.toStdString());
      load.volume.dataset.clear();
    }
  } catch (const std::exception& e) {
    showError(qs(e.what()));
    return;
  }
  load.volume.raw = raw;
  load.volume.channel = channel;
  // The layout (typed in the import dialog, or given on the command line) is offered when the
  // file is opened again; remembered now, so the user's typing stays when the load fails.
  if (raw) rememberRawLayout(path, *raw);
  startLoad(std::move(load));
}

void MainWindow::openSession(const QString& path) {
  loadSessionFile(path, PendingLoad::Kind::Session);
}

void MainWindow::recoverAutosave() {
  loadSessionFile(autosavePath(), PendingLoad::Kind::Recovery);
}

void MainWindow::loadSessionFile(const QString& path, PendingLoad::Kind kind) {
  PendingLoad load;
  load.kind = kind;
  try {
    load.session = loadSession(path.toStdString());
  } catch (const std::exception& e) {
    showError(qs(e.what()));  // the current session stays
    return;
  }
  load.sessionPath = QFileInfo(path).absoluteFilePath();  // the title's once it has loaded
  load.path = qs(load.session->resolvedVolumePath(path.toStdString()));
  load.volume = load.session->volume;
  startLoad(std::move(load));
}

void MainWindow::startLoad(PendingLoad load) {
  // A load or BVH build in flight is superseded: told to stop, its result dropped when it
  // comes (no waiting on the UI thread).
  setState(WindowState::Loading);
  setStatus(StatusKind::Info, tr("Loading %1...").arg(QFileInfo(load.path).fileName()));
  steps_->clear();  // steps of the series shown are not wanted any more
  loader_->load(load.path, load.volume, leafSize_);
  pending_ = std::move(load);
}

void MainWindow::loadFinished(const LoadedVolume& r) {
  const PendingLoad load = std::move(*pending_);
  pending_.reset();
  if (!r.error.empty()) {
    setState(volume_ ? WindowState::Ready : WindowState::Empty);  // the current volume stays
    if (r.cancelled)
      setStatus(StatusKind::Info, tr("Loading cancelled"));  // the user asked: no error dialog
    else
      showError(qs(r.error));
    // A build dropped for this load, or a leaf size chosen meanwhile.
    if (renderer_ && renderer_->bvh().leafSize() != leafSize_) rebuildBvh(leafSize_);
    return;
  }
  useRenderer(r.renderer, r.volume);
  setState(WindowState::Ready);
  tfToolbar_->setHistogram(r.histogram);
  view_->setWorldUnit(qs(r.unit));
  QString warnings;
  if (load.session) {
    session_ = *load.session;
    session_.volume.path = load.path.toStdString();
    sessionPath_ = load.kind == PendingLoad::Kind::Session ? load.sessionPath : QString();
    QStringList keys;
    for (const std::string& w : session_.warnings) keys << qs(w);
    if (!keys.isEmpty()) warnings = tr("; ignored unknown session keys: %1").arg(keys.join(", "));
  } else {
    Session s;
    s.volume = load.volume;
    s.frame.tf = load.path == kBuiltinSamplePath
                     ? potentialTransferFunction(volume_->minValue(), volume_->maxValue())
                     : defaultTransferFunction(*volume_);
    s.frame.lighting = session_.frame.lighting;
    s.frame.sampling = session_.frame.sampling;
    s.frame.threads = session_.frame.threads;
    s.frame.mode = session_.frame.mode;  // a render setting; the cut is the volume's
    s.frame.iso.opacity = session_.frame.iso.opacity;
    s.frame.iso.value = defaultIsovalue(s.frame.tf, *volume_);
    session_ = s;
    sessionPath_.clear();
    resetCamera();
  }
  showSeries(load.path, r);
  showLoadedSession();
  // A recovered session is untitled and unsaved: saving asks for a name, never overwrites the
  // autosave file.
  setWindowModified(load.kind == PendingLoad::Kind::Recovery);
  if (load.kind == PendingLoad::Kind::Session) {
    fileOpened(load.sessionPath);
  } else if (load.kind == PendingLoad::Kind::Volume && load.path != kBuiltinSamplePath) {
    fileOpened(load.path);
  }
  updateTitle();
  requestRender();
  // The reader's notes (conversions, replaced voxels), as `info` prints them.
  for (const std::string& n : volume_->notes()) warnings += tr("; %1").arg(qs(n));
  setStatus(StatusKind::Info,
            tr("%1: %2 x %3 x %4 %5")
                    .arg(load.path == kBuiltinSamplePath ? tr("Sample volume")
                                                         : QFileInfo(load.path).fileName())
                    .arg(volume_->dims()[0])
                    .arg(volume_->dims()[1])
                    .arg(volume_->dims()[2])
                    .arg(voxelTypeName(volume_->type())) +
                warnings);
  // A leaf size chosen while loading: the load built the BVH with the one before.
  if (renderer_->bvh().leafSize() != leafSize_) rebuildBvh(leafSize_);
  emit volumeLoaded();
  if (load.session) emit sessionOpened();
}

void MainWindow::showLoadedSession() {
  tfEditor_->setTransferFunction(session_.frame.tf, true);
  lighting_->setLighting(session_.frame.lighting);
  widgets::RenderSettings rs = settings_->settings();
  rs.sampling = session_.frame.sampling;
  rs.threads = session_.frame.threads;
  rs.mode = session_.frame.mode;
  rs.iso = session_.frame.iso;
  const auto [lo, hi] = valueSpan();  // a series' over all its steps, when chosen and known
  settings_->setValueRange(lo, hi);
  settings_->setSettings(rs);
  settings_->setReferenceLength(
      referenceLength(session_.frame, *volume_));  // after: it reads the new rda
  view_->setBackground(glm::vec4(session_.background));
  orthoAction_->setChecked(session_.frame.camera.projection == Projection::Orthographic);
  showCut();
}

void MainWindow::fileOpened(const QString& path) {
  browser_->setRecentFiles(addRecentFile(path));
  // The dataset browser follows the file's folder.
  const QString folder = QFileInfo(canonicalPath(path)).absolutePath();
  browser_->setRoot(folder);
  setLastFolder(folder);
}

void MainWindow::useRenderer(std::shared_ptr<FastRenderer> renderer,
                             std::shared_ptr<Volume> volume) {
  progressive_.reset();  // the old session's threads stop before its renderer and volume go
  renderer_ = std::move(renderer);
  volume_ = std::move(volume);
  nameAxisViews();
  auto* view = view_;
  progressive_ = std::make_unique<ProgressiveRenderer>(
      renderer_, [view](const PassTile& t) { view->postTile(t); });
  progressive_->setPaused(settings_->settings().paused);
}

void MainWindow::rebuildBvh(int leafSize) {
  leafSize_ = leafSize;
  // A load, or a build, in flight picks the new size up when it finishes.
  if (state_ != WindowState::Ready) return;
  setState(WindowState::RebuildingBvh);
  setStatus(StatusKind::Info, tr("Building the BVH (leaf size %1)...").arg(leafSize));
  loader_->rebuild(volume_, leafSize);
}

void MainWindow::bvhRebuilt(std::shared_ptr<FastRenderer> renderer, const QString& error) {
  setState(WindowState::Ready);
  if (!renderer) {
    // Failed or cancelled: the current renderer stays, and the leaf size asked for (in the
    // window and the panel) goes back to its BVH's, so the next load or build does not ask
    // for the size that just failed.
    leafSize_ = renderer_->bvh().leafSize();
    widgets::RenderSettings rs = settings_->settings();
    rs.leafSize = leafSize_;
    settings_->setSettings(rs);
    if (!error.isEmpty()) showError(tr("Could not rebuild the BVH: %1").arg(error));
    return;
  }
  useRenderer(renderer, volume_);
  setStatus(StatusKind::Info,
            tr("BVH rebuilt with leaf size %1 (%2)")
                .arg(renderer_->bvh().leafSize())
                .arg(QLocale().formattedDataSize(qint64(renderer_->bvh().bytes()))));
  if (renderer_->bvh().leafSize() != leafSize_) rebuildBvh(leafSize_);  // changed meanwhile
  requestRender();
  timeStepAfterRebuild();
}

void MainWindow::requestRender() {
  if (!progressive_ || !volume_) return;
  const FrameParams f = currentFrame();
  ProgressiveSettings s = progressiveSettings_;
  s.interacting = interacting_;
  // The step the full-resolution pass takes: raised, and said so, where the volume's floor
  // is above the one asked for (docs/rendering-model.md, section 8).
  const SampleSpacing spacing = sampleSpacing(f, *volume_);
  samplingNote_ = spacing.raised ? qs(stepRaisedNote(f, spacing)) : QString();
  settings_->setStepNote(samplingNote_);
  showCropBoxInView(f);
  try {
    generation_ = progressive_->start(f, s);
    view_->expectGeneration(generation_);
    const CameraFrame cf = cameraFrame(f.camera);
    // Rows: camera right / up components of each world axis (in the volume's frame, R^T e_a).
    glm::dmat3 screen;
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 axis(0.0);
      axis[a] = 1.0;
      if (volume_) axis = volume_->frameDirection(axis);
      screen[0][a] = glm::dot(cf.right, axis);
      screen[1][a] = glm::dot(cf.up, axis);
      screen[2][a] = -glm::dot(cf.forward, axis);
    }
    view_->setCameraAxes(screen);
    view_->setWorldPerPixel(viewHeight(f.camera) / f.height);
    frameChanged();
  } catch (const std::exception& e) {
    showError(qs(e.what()));
  }
}

void MainWindow::setInteracting(bool interacting) {
  if (interacting_ == interacting) return;
  interacting_ = interacting;
  if (!interacting) requestRender();  // the same frame: only the finer passes follow
}

void MainWindow::setCamera(const Camera& camera) {
  session_.frame.camera = camera;
  markModified();
  requestRender();
}

void MainWindow::orbit(double dAz, double dEl) {
  // Azimuth turns about the world's up axis, +z (model section 1).
  setCamera(orbitCamera(session_.frame.camera, dAz, dEl,
                        volume_ ? volume_->frameDirection({0, 0, 1}) : glm::dvec3(0, 0, 1)));
}

void MainWindow::pan(double dx, double dy) {
  setCamera(panCamera(session_.frame.camera, dx, dy));
}

void MainWindow::zoom(double factor) {
  setCamera(zoomCamera(session_.frame.camera, factor));
}

void MainWindow::resetCamera() {
  if (!volume_) return;
  const QSize s = view_->frameSize();
  setCamera(
      cameraInFrame(fitCamera(volume_->boxMin(), volume_->boxMax(), 30, 20,
                              double(s.width()) / s.height(), session_.frame.camera.projection),
                    *volume_));
}

void MainWindow::markModified() {
  // Also while a load runs: the edit is of the session shown, which stays when the load fails
  // or is cancelled. A load that succeeds sets the flag for its own session after showing it
  // (loadFinished), so the panels following the new session do not count as edits.
  if (!volume_) return;
  setWindowModified(true);
}

void MainWindow::updateTitle() {
  QString name = sessionPath_.isEmpty() ? (volume_ ? QFileInfo(qs(session_.volume.path)).fileName()
                                                   : QString("Voxplore"))
                                        : QFileInfo(sessionPath_).fileName();
  if (session_.volume.path == kBuiltinSamplePath) name = tr("Sample volume");
  setWindowTitle(QStringLiteral("%1[*] - Voxplore").arg(name));
}

void MainWindow::updateStatus() {
  if (state_ == WindowState::Loading || state_ == WindowState::RebuildingBvh)
    progress_->setValue(int(1000 * loader_->progress()));
  else if (rangeJob_)
    progress_->setValue(int(1000 * seriesRangeProgress()));
  if (!progressive_) return;
  const ProgressiveStatus st = progressive_->status();
  view_->setStatus(st, qs(simdTargetName()));
  // The overlay's warnings: why the frame cannot render, and what the view is rendered with
  // that the user did not ask for (a raised step, the scalar kernel).
  const QString message = st.error.empty() ? QString() : tr("Cannot render: %1").arg(qs(st.error));
  QStringList warnings;
  if (!message.isEmpty()) warnings << message;
  if (!samplingNote_.isEmpty()) warnings << samplingNote_;
  if (!renderer_->simdKernels()) warnings << qs(scalarFallbackNote(*volume_));
  if (flatAxis(*volume_) >= 0)
    warnings << tr("One slice thick: nothing to render in 3D; the slice view shows the image");
  view_->setOverlayWarning(warnings.join('\n'));
  if (st.error == lastRenderError_) return;
  lastRenderError_ = st.error;
  if (!st.error.empty())
    setStatus(StatusKind::RenderError, message);
  else if (statusKind_ == StatusKind::RenderError)
    setStatus(StatusKind::Info, {});  // the frame renders again: the error is past
}

Session MainWindow::sessionToSave() const {
  Session s = session_;
  const QSize fs = view_->frameSize();
  s.frame.width = fs.width();
  s.frame.height = fs.height();
  s.frame.slices = opaqueSlices();
  return s;
}

bool MainWindow::saveSessionTo(const QString& path) {
  if (!volume_) {
    showError(tr("Open a volume before saving a session."));
    return false;
  }
  if (QFileInfo(path).absoluteFilePath() == QFileInfo(autosavePath()).absoluteFilePath()) {
    showError(tr("Choose another file: %1 is the autosave file.").arg(path));
    return false;
  }
  try {
    saveSession(sessionToSave(), path.toStdString());
  } catch (const std::exception& e) {
    showError(qs(e.what()));
    return false;
  }
  sessionPath_ = QFileInfo(path).absoluteFilePath();
  setWindowModified(false);
  autosave_->discard();
  browser_->setRecentFiles(addRecentFile(sessionPath_));
  updateTitle();
  setStatus(StatusKind::Info, tr("Saved %1").arg(QFileInfo(path).fileName()));
  return true;
}

void MainWindow::exportScreenshot(const QString& path, int width, int height, bool transparent,
                                  bool legend) {
  // The legend as the view shows it: over a series' steps when the window uses their range.
  export_->start(renderer_, volume_, session_,
                 {path, width, height, transparent, legend, valueSpan()});
}

QString MainWindow::autosavePath() {
  return Autosave::path();
}

bool MainWindow::autosave() {
  return autosave_->saveNow();
}

void MainWindow::offerRecovery() {
  if (quietErrors_ || !autosave_->hasRecovery()) return;
  const auto answer =
      QMessageBox::question(this, tr("Recover session"),
                            tr("Voxplore did not close normally. Recover the unsaved session?"),
                            QMessageBox::Yes | QMessageBox::No);
  if (answer == QMessageBox::Yes)
    recoverAutosave();
  else
    autosave_->discard();
}

void MainWindow::restoreLayout() {
  QSettings settings;
  restoreGeometry(settings.value("window/geometry").toByteArray());
  restoreState(settings.value("window/state").toByteArray(), kLayoutVersion);
  restoreViewChoices();
}

void MainWindow::saveLayout() {
  QSettings settings;
  settings.setValue("window/geometry", saveGeometry());
  settings.setValue("window/state", saveState(kLayoutVersion));
  saveViewChoices();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
  const QList<QUrl> urls = e->mimeData()->urls();
  if (!urls.isEmpty() && urls.front().isLocalFile()) e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
  const QList<QUrl> urls = e->mimeData()->urls();
  if (urls.isEmpty() || !urls.front().isLocalFile()) return;
  e->acceptProposedAction();
  // Opened once the drop is over: opening may ask questions, which a drop must not wait for.
  const QString path = urls.front().toLocalFile();
  QTimer::singleShot(0, this, [this, path] { openPath(path); });
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (!maySessionBeReplaced(tr("Save the session before quitting?"))) {
    e->ignore();
    return;
  }
  saveLayout();
  autosave_->discard();  // a clean exit: nothing to recover
  e->accept();
}

}  // namespace voxplore::app
