#include "main_window.h"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QLockFile>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressBar>
#include <QProgressDialog>
#include <QPushButton>
#include <QSettings>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QStandardPaths>
#include <QStatusBar>
#include <QToolButton>
#include <QUrl>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <filesystem>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "dataset_browser.h"
#include "io/image_io.h"
#include "io/volume_io.h"
#include "kernels/dispatch.h"
#include "kernels/march.h"
#include "lighting_panel.h"
#include "render_view.h"
#include "settings_panel.h"
#include "tf_editor.h"

namespace voxplore::app {

namespace {

QString qs(const std::string& s) {
  return QString::fromStdString(s);
}

/// Rotates v about the unit axis by `deg` degrees.
glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double deg) {
  const double a = glm::radians(deg), c = std::cos(a), s = std::sin(a);
  return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setWindowTitle("Voxplore");
  resize(1280, 860);
  view_ = new widgets::RenderView(this);
  setCentralWidget(view_);
  setAcceptDrops(true);  // a volume or session dropped on the window opens
  buildDocks();
  buildMenus();

  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  progress_->setMaximumWidth(220);
  progress_->setVisible(false);
  cancelLoad_ = new QPushButton(tr("Cancel"), this);
  cancelLoad_->setVisible(false);
  statusText_ = new QLabel(this);
  statusBar()->addWidget(statusText_, 1);
  statusBar()->addPermanentWidget(progress_);
  statusBar()->addPermanentWidget(cancelLoad_);
  connect(cancelLoad_, &QPushButton::clicked, this, [this] {
    if (loadCancel_) *loadCancel_ = true;
  });

  connect(view_, &widgets::RenderView::orbitRequested, this, &MainWindow::orbit);
  connect(view_, &widgets::RenderView::panRequested, this, &MainWindow::pan);
  connect(view_, &widgets::RenderView::zoomRequested, this, &MainWindow::zoom);
  connect(view_, &widgets::RenderView::resetRequested, this, &MainWindow::resetCamera);
  connect(view_, &widgets::RenderView::fitRequested, this, &MainWindow::resetCamera);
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

  statusTimer_.setInterval(100);
  connect(&statusTimer_, &QTimer::timeout, this, &MainWindow::updateStatus);
  statusTimer_.start();
  autosaveTimer_.setInterval(60000);
  connect(&autosaveTimer_, &QTimer::timeout, this, &MainWindow::autosave);
  autosaveTimer_.start();
  settings_->setInstructionSet(qs(simdTargetName()));
  QSettings prefs;
  browser_->setRecentFiles(prefs.value("recentFiles").toStringList());
  browser_->setRoot(QDir::currentPath());
  updateTitle();
  // One running instance owns the autosave file (a stale lock of a crashed one is taken over).
  autosaveLock_ = std::make_unique<QLockFile>(autosavePath() + ".lock");
  autosaveLock_->setStaleLockTime(0);
  ownsAutosave_ = autosaveLock_->tryLock(0);
  QTimer::singleShot(0, this, &MainWindow::offerRecovery);
}

MainWindow::~MainWindow() {
  progressive_.reset();                        // joins the render threads before the volume goes
  if (auto e = exporter_.lock()) e->cancel();  // it keeps its own volume and renderer alive
  if (loadCancel_) *loadCancel_ = true;        // a load in flight stops; it owns what it reads
}

void MainWindow::buildDocks() {
  // Transfer function: editor plus its toolbar.
  auto* tfBox = new QWidget(this);
  auto* tfLayout = new QVBoxLayout(tfBox);
  tfLayout->setContentsMargins(4, 4, 4, 4);
  auto* bar = new QHBoxLayout;
  tfPreset_ = new QComboBox(tfBox);
  tfPreset_->addItem(tr("Preset..."));
  for (const std::string& n : presetNames()) tfPreset_->addItem(qs(n));
  tfLog_ = new QCheckBox(tr("Log histogram"), tfBox);
  tfLog_->setChecked(true);
  opacityScale_ = new QDoubleSpinBox(tfBox);
  opacityScale_->setRange(0.01, 100);
  opacityScale_->setValue(1.0);
  opacityScale_->setDecimals(2);
  opacityScale_->setSingleStep(0.1);
  opacityScale_->setPrefix(tr("opacity \u00d7"));
  zoomLo_ = new QDoubleSpinBox(tfBox);
  zoomHi_ = new QDoubleSpinBox(tfBox);
  for (QDoubleSpinBox* z : {zoomLo_, zoomHi_}) {
    z->setRange(-1e30, 1e30);
    z->setDecimals(4);
    z->setKeyboardTracking(false);
  }
  auto* undo = new QToolButton(tfBox);
  undo->setText(tr("Undo"));
  auto* redo = new QToolButton(tfBox);
  redo->setText(tr("Redo"));
  auto* load = new QToolButton(tfBox);
  load->setText(tr("Load..."));
  auto* save = new QToolButton(tfBox);
  save->setText(tr("Save..."));
  bar->addWidget(tfPreset_);
  bar->addWidget(tfLog_);
  bar->addWidget(opacityScale_);
  bar->addWidget(new QLabel(tr("values"), tfBox));
  bar->addWidget(zoomLo_);
  bar->addWidget(zoomHi_);
  // Numeric entry for the selected opacity point.
  pointValue_ = new QDoubleSpinBox(tfBox);
  pointValue_->setObjectName("pointValue");
  pointValue_->setRange(-1e30, 1e30);
  pointValue_->setDecimals(4);
  pointValue_->setKeyboardTracking(false);
  pointValue_->setPrefix(tr("point "));
  pointOpacity_ = new QDoubleSpinBox(tfBox);
  pointOpacity_->setObjectName("pointOpacity");
  pointOpacity_->setRange(0, 1);
  pointOpacity_->setDecimals(4);
  pointOpacity_->setSingleStep(0.01);
  pointOpacity_->setKeyboardTracking(false);
  pointOpacity_->setPrefix(tr("opacity "));
  pointValue_->setEnabled(false);
  pointOpacity_->setEnabled(false);
  bar->addWidget(pointValue_);
  bar->addWidget(pointOpacity_);
  bar->addStretch(1);
  bar->addWidget(undo);
  bar->addWidget(redo);
  bar->addWidget(load);
  bar->addWidget(save);
  tfLayout->addLayout(bar);
  tfEditor_ = new widgets::TransferFunctionEditor(tfBox);
  tfLayout->addWidget(tfEditor_, 1);
  auto* tfDock = new QDockWidget(tr("Transfer function"), this);
  tfDock->setObjectName("tfDock");
  tfDock->setWidget(tfBox);
  addDockWidget(Qt::BottomDockWidgetArea, tfDock);

  connect(tfPreset_, &QComboBox::activated, this, [this](int i) {
    if (i <= 0 || !volume_) return;
    TransferFunction tf =
        preset(presetNames()[std::size_t(i - 1)], volume_->minValue(), volume_->maxValue());
    tf.referenceLength = session_.frame.tf.referenceLength;
    tfEditor_->setTransferFunction(tf);
    tfPreset_->setCurrentIndex(0);
  });
  connect(tfLog_, &QCheckBox::toggled, tfEditor_,
          &widgets::TransferFunctionEditor::setLogHistogram);
  auto showPoint = [this] {
    const int i = tfEditor_->selectedOpacityPoint();
    const auto& pts = tfEditor_->transferFunction().opacity;
    const bool on = i >= 0 && i < int(pts.size());
    pointValue_->setEnabled(on);
    pointOpacity_->setEnabled(on);
    if (!on) return;
    const QSignalBlocker b1(pointValue_), b2(pointOpacity_);
    pointValue_->setValue(pts[std::size_t(i)].value);
    pointOpacity_->setValue(pts[std::size_t(i)].opacity);
  };
  connect(tfEditor_, &widgets::TransferFunctionEditor::selectionChanged, this, showPoint);
  connect(tfEditor_, &widgets::TransferFunctionEditor::transferFunctionChanged, this, showPoint);
  // Each box sets its own field; the other keeps its exact value (the boxes show it rounded).
  connect(pointValue_, &QDoubleSpinBox::valueChanged, this, [this](double v) {
    const int i = tfEditor_->selectedOpacityPoint();
    if (i >= 0)
      tfEditor_->setOpacityPoint(i, v,
                                 tfEditor_->transferFunction().opacity[std::size_t(i)].opacity);
  });
  connect(pointOpacity_, &QDoubleSpinBox::valueChanged, this, [this](double a) {
    const int i = tfEditor_->selectedOpacityPoint();
    if (i >= 0)
      tfEditor_->setOpacityPoint(i, tfEditor_->transferFunction().opacity[std::size_t(i)].value, a);
  });
  connect(opacityScale_, &QDoubleSpinBox::editingFinished, this, [this] {
    if (opacityScale_->value() != 1.0) tfEditor_->scaleOpacity(opacityScale_->value());
    opacityScale_->setValue(1.0);
  });
  auto applyZoom = [this] { tfEditor_->setZoom(zoomLo_->value(), zoomHi_->value()); };
  connect(zoomLo_, &QDoubleSpinBox::valueChanged, this, applyZoom);
  connect(zoomHi_, &QDoubleSpinBox::valueChanged, this, applyZoom);
  connect(undo, &QToolButton::clicked, tfEditor_, &widgets::TransferFunctionEditor::undo);
  connect(redo, &QToolButton::clicked, tfEditor_, &widgets::TransferFunctionEditor::redo);
  connect(load, &QToolButton::clicked, this, [this] {
    const QString path = QFileDialog::getOpenFileName(this, tr("Load transfer function"), {},
                                                      tr("Transfer functions (*.json)"));
    if (path.isEmpty()) return;
    try {
      tfEditor_->setTransferFunction(loadTransferFunction(path.toStdString()));
    } catch (const std::exception& e) {
      showError(qs(e.what()));
    }
  });
  connect(save, &QToolButton::clicked, this, [this] {
    const QString path = QFileDialog::getSaveFileName(this, tr("Save transfer function"), "tf.json",
                                                      tr("Transfer functions (*.json)"));
    if (path.isEmpty()) return;
    try {
      saveTransferFunction(tfEditor_->transferFunction(), path.toStdString());
    } catch (const std::exception& e) {
      showError(qs(e.what()));
    }
  });
  connect(tfEditor_, &widgets::TransferFunctionEditor::transferFunctionChanged, this,
          [this](const TransferFunction& tf, bool dragging) {
            session_.frame.tf = tf;
            setInteracting(dragging);
            markModified();
            requestRender();
          });

  lighting_ = new widgets::LightingPanel(this);
  auto* lightDock = new QDockWidget(tr("Lighting"), this);
  lightDock->setObjectName("lightingDock");
  lightDock->setWidget(lighting_);
  addDockWidget(Qt::RightDockWidgetArea, lightDock);
  connect(lighting_, &widgets::LightingPanel::lightingChanged, this, [this](const Lighting& l) {
    session_.frame.lighting = l;
    markModified();
    requestRender();
  });

  settings_ = new widgets::RenderSettingsPanel(this);
  auto* settingsDock = new QDockWidget(tr("Render settings"), this);
  settingsDock->setObjectName("settingsDock");
  settingsDock->setWidget(settings_);
  addDockWidget(Qt::RightDockWidgetArea, settingsDock);
  session_.frame.sampling = settings_->settings().sampling;
  connect(settings_, &widgets::RenderSettingsPanel::settingsChanged, this,
          [this](const widgets::RenderSettings& s) {
            const bool samplingChanged = !(s.sampling == session_.frame.sampling);
            session_.frame.sampling = s.sampling;
            session_.frame.threads = s.threads;
            if (s.leafSize != leafSize_) rebuildBvh(s.leafSize);
            progressiveSettings_.timeBudgetMs = s.timeBudgetMs;
            progressiveSettings_.refinementPasses = s.refinementPasses;
            if (progressive_) progressive_->setPaused(s.paused);
            if (samplingChanged) markModified();
            requestRender();
          });

  browser_ = new widgets::DatasetBrowser(this);
  browser_->setMinimumWidth(220);
  auto* browserDock = new QDockWidget(tr("Datasets"), this);
  browserDock->setObjectName("browserDock");
  browserDock->setWidget(browser_);
  addDockWidget(Qt::LeftDockWidgetArea, browserDock);
  connect(browser_, &widgets::DatasetBrowser::openRequested, this,
          [this](const QString& path, const QString& dataset) { openPath(path, dataset); });
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open..."), this, [this] {
    const QString filter = tr("Volumes and sessions (%1);;All files (*)")
                               .arg(widgets::DatasetBrowser::nameFilters().join(' '));
    const QString path =
        QFileDialog::getOpenFileName(this, tr("Open volume or session"), {}, filter);
    if (!path.isEmpty()) openPath(path);
  });
  open->setShortcut(QKeySequence::Open);
  file->addAction(tr("Open &Sample Volume"), this, [this] { openVolume(kBuiltinSamplePath); });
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
  saveAs->setShortcut(QKeySequence::SaveAs);
  QAction* shot = file->addAction(tr("&Export Screenshot..."), this, [this] {
    QDialog dialog(this);
    dialog.setWindowTitle(tr("Export screenshot"));
    auto* form = new QFormLayout(&dialog);
    auto* w = new QSpinBox(&dialog);
    auto* h = new QSpinBox(&dialog);
    w->setRange(8, 8192);
    h->setRange(8, 8192);
    w->setValue(view_->frameSize().width());
    h->setValue(view_->frameSize().height());
    auto* transparent = new QCheckBox(tr("Transparent background (PNG, TIFF)"), &dialog);
    form->addRow(tr("Width"), w);
    form->addRow(tr("Height"), h);
    form->addRow(transparent);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted) return;
    const QString path = QFileDialog::getSaveFileName(this, tr("Export screenshot"), "voxplore.png",
                                                      tr("Images (*.png *.tif *.tiff *.exr)"));
    if (!path.isEmpty()) exportScreenshot(path, w->value(), h->value(), transparent->isChecked());
  });
  shot->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
  file->addSeparator();
  QAction* quit = file->addAction(tr("&Quit"), this, &QWidget::close);
  quit->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = edit->addAction(tr("&Undo Transfer Function Edit"), tfEditor_,
                                  &widgets::TransferFunctionEditor::undo);
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = edit->addAction(tr("&Redo"), tfEditor_, &widgets::TransferFunctionEditor::redo);
  redo->setShortcut(QKeySequence::Redo);

  QMenu* viewMenu = menuBar()->addMenu(tr("&View"));
  viewMenu->addAction(tr("&Reset Camera"), this, &MainWindow::resetCamera);
  QAction* overlay =
      viewMenu->addAction(tr("&Overlay"), this, [this](bool on) { view_->setOverlayVisible(on); });
  overlay->setCheckable(true);
  overlay->setChecked(true);
  QAction* ortho = orthoAction_ =
      viewMenu->addAction(tr("&Orthographic Projection"), this, [this](bool on) {
        session_.frame.camera.projection = on ? Projection::Orthographic : Projection::Perspective;
        if (on) {
          const double d = glm::length(session_.frame.camera.eye - session_.frame.camera.center);
          session_.frame.camera.height =
              2.0 * d * std::tan(glm::radians(session_.frame.camera.fovY / 2));
        }
        markModified();
        requestRender();
      });
  ortho->setCheckable(true);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&About Voxplore"), this, [this] {
    QMessageBox::about(
        this, tr("About Voxplore"),
        tr("Voxplore %1\nCPU volume rendering with a coherent packet BVH.\nInstruction set: %2")
            .arg(QApplication::applicationVersion(), qs(simdTargetName())));
  });
}

void MainWindow::showError(const QString& message) {
  lastError_ = message;
  statusText_->setText(message);
  emit errorShown(message);
  if (!quietErrors_) QMessageBox::warning(this, tr("Voxplore"), message);
}

FrameParams MainWindow::currentFrame() const {
  FrameParams f = session_.frame;
  const QSize s = view_->frameSize();
  f.width = s.width();
  f.height = s.height();
  return f;
}

void MainWindow::openPath(const QString& path, const QString& dataset) {
  if (path.endsWith(".voxplore", Qt::CaseInsensitive))
    openSession(path);
  else
    openVolume(path, dataset);
}

void MainWindow::openVolume(const QString& path, const QString& dataset) {
  SessionVolume sv;
  sv.path = path == kBuiltinSamplePath ? path.toStdString()
                                       : QFileInfo(path).absoluteFilePath().toStdString();
  sv.dataset = dataset.toStdString();
  startLoad(path, sv, std::nullopt);
}

void MainWindow::openSession(const QString& path) {
  Session s;
  try {
    s = loadSession(path.toStdString());
  } catch (const std::exception& e) {
    recoverNext_ = false;
    showError(qs(e.what()));  // the current session stays
    return;
  }
  pendingSessionPath_ = QFileInfo(path).absoluteFilePath();  // the title's once it has loaded
  const QString volumePath = qs(s.resolvedVolumePath(path.toStdString()));
  SessionVolume sv = s.volume;
  startLoad(volumePath, sv, s);
}

void MainWindow::startLoad(const QString& path, const SessionVolume& sv,
                           std::optional<Session> session) {
  // A load in flight is superseded: told to stop, and its result dropped when it comes (no
  // waiting on the UI thread).
  if (loading_ && loadCancel_) *loadCancel_ = true;
  const std::uint64_t id = ++loadId_;
  loading_ = true;
  recovering_ = recoverNext_;  // only the load that recoverAutosave started is a recovery
  recoverNext_ = false;
  pendingSession_ = std::move(session);
  pendingPath_ = path;
  pendingDataset_ = sv.dataset;
  loadProgress_ = std::make_shared<std::atomic<double>>(0.0);
  loadCancel_ = std::make_shared<std::atomic<bool>>(false);
  progress_->setValue(0);
  progress_->setVisible(true);
  cancelLoad_->setVisible(true);
  statusText_->setText(tr("Loading %1...").arg(QFileInfo(path).fileName()));
  const std::string p = path.toStdString();
  auto progress = loadProgress_;
  auto cancel = loadCancel_;
  const SessionVolume volumeSpec = sv;
  const int leafSize = leafSize_;
  auto* watcher = new QFutureWatcher<LoadedVolume>(this);
  connect(watcher, &QFutureWatcher<LoadedVolume>::finished, this, [this, watcher, id, cancel] {
    watcher->deleteLater();
    if (id == loadId_) loadFinished(watcher->result(), cancel->load());
  });
  watcher->setFuture(
      QtConcurrent::run([p, volumeSpec, progress, cancel, leafSize]() -> LoadedVolume {
        LoadedVolume out;
        try {
          LoadOptions o = volumeSpec.loadOptions();
          // Loading is the first 70% of the bar, the BVH the rest.
          o.progress = [&](double f) {
            *progress = 0.7 * f;
            return !*cancel;
          };
          out.volume = std::make_shared<Volume>(loadVolume(p, o));
          if (*cancel) fail("loading was cancelled");
          // Integer data with fewer than 256 distinct levels gets one bin per level (no empty
          // bins between the levels).
          int bins = 256;
          const double levels = out.volume->maxValue() - out.volume->minValue() + 1;
          if (out.volume->type() != VoxelType::Float32 && levels < 256)
            bins = std::max(1, int(levels));
          out.histogram = out.volume->histogram(bins);
          out.renderer = std::make_shared<FastRenderer>(*out.volume, leafSize, [&](double f) {
            *progress = 0.7 + 0.3 * f;
            return !*cancel;
          });
          if (*cancel) fail("loading was cancelled");
        } catch (const std::bad_alloc&) {
          out = LoadedVolume{};
          out.error = "not enough memory to open " + std::filesystem::path(p).filename().string();
        } catch (const std::exception& e) {
          out = LoadedVolume{};
          out.error = e.what();
        }
        return out;
      }));
}

void MainWindow::loadFinished(LoadedVolume r, bool cancelled) {
  loading_ = false;
  progress_->setVisible(false);
  cancelLoad_->setVisible(false);
  if (!r.error.empty() && cancelled) {
    recovering_ = false;
    statusText_->setText(tr("Loading cancelled"));  // the user asked: no error dialog
    return;
  }
  if (!r.error.empty()) {
    recovering_ = false;
    statusText_->clear();
    showError(qs(r.error));
    return;  // the current volume and session stay
  }
  useRenderer(r.renderer, r.volume);
  tfEditor_->setHistogram(r.histogram);
  zoomLo_->blockSignals(true);
  zoomHi_->blockSignals(true);
  zoomLo_->setValue(r.histogram.lo);
  zoomHi_->setValue(r.histogram.hi);
  zoomLo_->blockSignals(false);
  zoomHi_->blockSignals(false);
  QString warnings;
  if (pendingSession_) {
    session_ = *pendingSession_;
    session_.volume.path = pendingPath_.toStdString();
    sessionPath_ = pendingSessionPath_;
    QStringList keys;
    for (const std::string& w : session_.warnings) keys << qs(w);
    if (!keys.isEmpty()) warnings = tr("; ignored unknown session keys: %1").arg(keys.join(", "));
  } else {
    Session s;
    s.volume.dataset = pendingDataset_;
    s.volume.path = pendingPath_ == kBuiltinSamplePath
                        ? pendingPath_.toStdString()
                        : QFileInfo(pendingPath_).absoluteFilePath().toStdString();
    s.frame.tf = pendingPath_ == kBuiltinSamplePath
                     ? potentialTransferFunction(volume_->minValue(), volume_->maxValue())
                     : defaultTransferFunction(*volume_);
    s.frame.lighting = session_.frame.lighting;
    s.frame.sampling = session_.frame.sampling;
    s.frame.threads = session_.frame.threads;
    session_ = s;
    sessionPath_.clear();
    resetCamera();
  }
  tfEditor_->setTransferFunction(session_.frame.tf, true);
  lighting_->setLighting(session_.frame.lighting);
  widgets::RenderSettings rs = settings_->settings();
  rs.sampling = session_.frame.sampling;
  rs.threads = session_.frame.threads;
  settings_->setSettings(rs);
  settings_->setReferenceLength(
      referenceLength(session_.frame, *volume_));  // after: it reads the new rda
  view_->setBackground(glm::vec4(session_.background));
  setWindowModified(false);
  if (recovering_) {
    // A recovered session is untitled and unsaved: saving asks for a name, never overwrites
    // the autosave file.
    recovering_ = false;
    sessionPath_.clear();
    setWindowModified(true);
  } else if (pendingSession_) {
    addRecent(sessionPath_);
  } else if (pendingPath_ != kBuiltinSamplePath) {
    addRecent(pendingPath_);
  }
  orthoAction_->setChecked(session_.frame.camera.projection == Projection::Orthographic);
  updateTitle();
  requestRender();
  statusText_->setText(tr("%1: %2 x %3 x %4 %5")
                           .arg(QFileInfo(pendingPath_).fileName())
                           .arg(volume_->dims()[0])
                           .arg(volume_->dims()[1])
                           .arg(volume_->dims()[2])
                           .arg(voxelTypeName(volume_->type())) +
                       warnings);
  // A leaf size chosen while loading: the load built the BVH with the one before.
  if (renderer_->bvh().leafSize() != leafSize_) rebuildBvh(leafSize_);
  emit volumeLoaded();
  if (pendingSession_) emit sessionOpened();
  pendingSession_.reset();
}

void MainWindow::useRenderer(std::shared_ptr<FastRenderer> renderer,
                             std::shared_ptr<Volume> volume) {
  progressive_.reset();  // the old session's threads stop before its renderer and volume go
  renderer_ = std::move(renderer);
  volume_ = std::move(volume);
  auto* view = view_;
  progressive_ = std::make_unique<ProgressiveRenderer>(
      renderer_, [view](const PassTile& t) { view->postTile(t); });
  progressive_->setPaused(settings_->settings().paused);
}

void MainWindow::rebuildBvh(int leafSize) {
  leafSize_ = leafSize;
  // A load in flight, or a rebuild, picks the new size up when it finishes.
  if (!volume_ || rebuilding_ || loading_) return;
  rebuilding_ = true;
  statusText_->setText(tr("Building the BVH (leaf size %1)...").arg(leafSize));
  progress_->setValue(0);
  progress_->setVisible(true);
  rebuildProgress_ = std::make_shared<std::atomic<double>>(0.0);
  auto progress = rebuildProgress_;
  const std::shared_ptr<Volume> volume = volume_;
  using Result = std::pair<std::shared_ptr<FastRenderer>, std::string>;
  auto* watcher = new QFutureWatcher<Result>(this);
  connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher, volume, leafSize] {
    watcher->deleteLater();
    rebuilding_ = false;
    rebuildProgress_.reset();
    if (!loading_) progress_->setVisible(false);
    const Result r = watcher->result();
    if (volume != volume_) return;  // another volume was opened meanwhile (it has its own BVH)
    if (!r.first) {
      showError(tr("Could not rebuild the BVH: %1").arg(qs(r.second)));
      return;  // the current renderer stays
    }
    useRenderer(r.first, volume_);
    statusText_->setText(tr("BVH rebuilt with leaf size %1 (%2)")
                             .arg(leafSize)
                             .arg(QLocale().formattedDataSize(qint64(renderer_->bvh().bytes()))));
    if (leafSize_ != leafSize) rebuildBvh(leafSize_);  // changed again meanwhile
    requestRender();
  });
  watcher->setFuture(QtConcurrent::run([volume, leafSize, progress]() -> Result {
    try {
      return {std::make_shared<FastRenderer>(*volume, leafSize,
                                             [progress](double f) {
                                               *progress = f;
                                               return true;
                                             }),
              {}};
    } catch (const std::bad_alloc&) {
      return {nullptr, "not enough memory"};
    } catch (const std::exception& e) {
      return {nullptr, e.what()};
    }
  }));
}

void MainWindow::requestRender() {
  if (!progressive_ || !volume_) return;
  const FrameParams f = currentFrame();
  ProgressiveSettings s = progressiveSettings_;
  s.interacting = interacting_;
  try {
    const std::uint64_t g = progressive_->start(f, s);
    view_->expectGeneration(g);
    const CameraFrame cf = cameraFrame(f.camera);
    // Rows: camera right / up components of each world axis.
    glm::dmat3 screen;
    for (int a = 0; a < 3; ++a) {
      screen[0][a] = cf.right[a];
      screen[1][a] = cf.up[a];
      screen[2][a] = -cf.forward[a];
    }
    view_->setCameraAxes(screen);
    const Camera& c = f.camera;
    view_->setWorldPerPixel(c.projection == Projection::Orthographic
                                ? c.height / f.height
                                : 2.0 * glm::length(c.eye - c.center) *
                                      std::tan(glm::radians(c.fovY / 2)) / f.height);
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
  Camera c = session_.frame.camera;
  const glm::dvec3 up(0, 0, 1);
  glm::dvec3 v = c.eye - c.center;
  v = rotate(v, up, dAz);
  glm::dvec3 u = rotate(c.up, up, dAz);
  const glm::dvec3 right = glm::normalize(glm::cross(-v, u));
  const glm::dvec3 v2 = rotate(v, right, dEl);
  // Stop short of the poles so up never becomes parallel to the view.
  if (std::abs(glm::dot(glm::normalize(v2), up)) < 0.995) {
    v = v2;
    u = rotate(u, right, dEl);
  }
  c.eye = c.center + v;
  c.up = u;
  setCamera(c);
}

void MainWindow::pan(double dx, double dy) {
  Camera c = session_.frame.camera;
  const CameraFrame cf = cameraFrame(c);
  const double extent =
      c.projection == Projection::Orthographic
          ? c.height
          : 2.0 * glm::length(c.eye - c.center) * std::tan(glm::radians(c.fovY / 2));
  const glm::dvec3 shift = (dx * cf.right + dy * cf.up) * extent;
  c.eye += shift;
  c.center += shift;
  setCamera(c);
}

void MainWindow::zoom(double factor) {
  Camera c = session_.frame.camera;
  if (c.projection == Projection::Orthographic)
    c.height *= factor;
  else
    c.eye = c.center + (c.eye - c.center) * factor;
  setCamera(c);
}

void MainWindow::resetCamera() {
  if (!volume_) return;
  const QSize s = view_->frameSize();
  Camera c = fitCamera(volume_->boxMin(), volume_->boxMax(), 30, 20, double(s.width()) / s.height(),
                       session_.frame.camera.projection);
  setCamera(c);
}

void MainWindow::markModified() {
  if (!volume_ || loading_) return;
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
  if (loading_ && loadProgress_)
    progress_->setValue(int(1000 * loadProgress_->load()));
  else if (rebuilding_ && rebuildProgress_)
    progress_->setValue(int(1000 * rebuildProgress_->load()));
  if (!progressive_) return;
  const ProgressiveStatus st = progressive_->status();
  view_->setStatus(st, qs(simdTargetName()));
  if (!st.error.empty() && lastRenderError_ != st.error) {
    lastRenderError_ = st.error;
    statusText_->setText(tr("Cannot render: %1").arg(qs(st.error)));
  }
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
  Session s = session_;
  const QSize fs = view_->frameSize();
  s.frame.width = fs.width();
  s.frame.height = fs.height();
  try {
    saveSession(s, path.toStdString());
  } catch (const std::exception& e) {
    showError(qs(e.what()));
    return false;
  }
  sessionPath_ = QFileInfo(path).absoluteFilePath();
  setWindowModified(false);
  if (ownsAutosave_) QFile::remove(autosavePath());
  addRecent(sessionPath_);
  updateTitle();
  statusText_->setText(tr("Saved %1").arg(QFileInfo(path).fileName()));
  return true;
}

void MainWindow::exportScreenshot(const QString& path, int width, int height, bool transparent) {
  if (!renderer_ || exporting_) {
    emit exportFinished(false, tr("nothing to export"));
    return;
  }
  FrameParams f = session_.frame;
  f.width = width;
  f.height = height;
  try {
    f.validate("screenshot");
    if (width > 8192 || height > 8192) fail("screenshots are at most 8192 x 8192 pixels");
  } catch (const std::exception& e) {
    showError(qs(e.what()));
    emit exportFinished(false, qs(e.what()));
    return;
  }
  std::shared_ptr<Image> image;
  try {
    image = std::make_shared<Image>(width, height);
  } catch (const std::bad_alloc&) {
    const QString m = tr("not enough memory for a %1 x %2 screenshot").arg(width).arg(height);
    showError(m);
    emit exportFinished(false, m);
    return;
  }
  exporting_ = true;
  // A second progressive session of the same renderer, full resolution only. Its sink keeps
  // the volume alive: a volume opened meanwhile, or closing the window, cannot free it under
  // the export's threads.
  auto mutex = std::make_shared<std::mutex>();
  const std::shared_ptr<Volume> volume = volume_;
  auto exporter =
      std::make_shared<ProgressiveRenderer>(renderer_, [image, mutex, volume](const PassTile& t) {
        std::lock_guard lk(*mutex);
        for (int y = 0; y < t.pixels.height; ++y)
          std::copy_n(&t.pixels.at(0, y), t.pixels.width, &image->at(t.x, t.y + y));
      });
  exporter_ = exporter;
  ProgressiveSettings ps;
  ps.scales = {1};
  exporter->start(f, ps);
  auto* dialog = new QProgressDialog(tr("Rendering %1 x %2...").arg(width).arg(height),
                                     tr("Cancel"), 0, 1000, this);
  dialog->setWindowModality(Qt::WindowModal);
  dialog->setMinimumDuration(300);
  auto* timer = new QTimer(dialog);
  Session s = session_;
  s.frame = f;
  const glm::vec4 bg(session_.background);
  connect(dialog, &QProgressDialog::canceled, this, [exporter] { exporter->cancel(); });
  connect(timer, &QTimer::timeout, this, [=, this] {
    const ProgressiveStatus st = exporter->status();
    dialog->setValue(int(1000 * st.progress));
    if (st.running) return;
    timer->stop();
    dialog->deleteLater();
    exporter_.reset();
    if (!st.converged) {
      exporting_ = false;
      const QString why = st.error.empty() ? tr("cancelled") : qs(st.error);
      statusText_->setText(tr("Export: %1").arg(why));
      emit exportFinished(false, why);
      return;
    }
    // Encoding a large image takes a while: off the UI thread too.
    statusText_->setText(tr("Writing %1...").arg(QFileInfo(path).fileName()));
    auto* writer = new QFutureWatcher<QString>(this);
    connect(writer, &QFutureWatcher<QString>::finished, this, [this, writer, path] {
      writer->deleteLater();
      exporting_ = false;
      const QString error = writer->result();
      if (!error.isEmpty()) {
        showError(error);
        emit exportFinished(false, error);
        return;
      }
      statusText_->setText(tr("Exported %1").arg(QFileInfo(path).fileName()));
      emit exportFinished(true, path);
    });
    writer->setFuture(QtConcurrent::run([image, path, bg, transparent, s]() -> QString {
      try {
        ImageWriteOptions wo;
        wo.background = bg;
        wo.transparent = transparent;
        wo.metadata.emplace_back("description", toJson(s).dump());
        wo.metadata.emplace_back("renderer", "fast");
        wo.metadata.emplace_back("simd", simdTargetName());
        writeImage(*image, path.toStdString(), wo);
        return {};
      } catch (const std::exception& e) {
        return QString::fromStdString(e.what());
      }
    }));
  });
  timer->start(30);
}

QString MainWindow::autosavePath() {
  const QString dir = QStandardPaths::writableLocation(QStandardPaths::AppDataLocation);
  QDir().mkpath(dir);
  return dir + "/autosave.voxplore";
}

bool MainWindow::autosave() {
  if (!ownsAutosave_) return false;  // another running instance owns the autosave file
  if (!isWindowModified() || !volume_) return false;
  Session s = session_;
  const QSize fs = view_->frameSize();
  s.frame.width = fs.width();
  s.frame.height = fs.height();
  try {
    saveSession(s, autosavePath().toStdString());
  } catch (const std::exception& e) {
    statusText_->setText(tr("Autosave failed: %1").arg(qs(e.what())));  // best effort, no dialog
    return false;
  }
  return true;
}

void MainWindow::recoverAutosave() {
  recoverNext_ = true;
  openSession(autosavePath());
}

void MainWindow::offerRecovery() {
  if (!ownsAutosave_) return;  // the autosave belongs to another running instance
  const QString path = autosavePath();
  if (quietErrors_ || !QFileInfo::exists(path)) return;
  const auto answer =
      QMessageBox::question(this, tr("Recover session"),
                            tr("Voxplore did not close normally. Recover the unsaved session?"),
                            QMessageBox::Yes | QMessageBox::No);
  if (answer == QMessageBox::Yes)
    recoverAutosave();
  else
    QFile::remove(path);
}

void MainWindow::addRecent(const QString& path) {
  QSettings prefs;
  QStringList recent = prefs.value("recentFiles").toStringList();
  recent.removeAll(path);
  recent.prepend(path);
  while (recent.size() > 10) recent.removeLast();
  prefs.setValue("recentFiles", recent);
  browser_->setRecentFiles(recent);
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
  const QList<QUrl> urls = e->mimeData()->urls();
  if (!urls.isEmpty() && urls.front().isLocalFile()) e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
  const QList<QUrl> urls = e->mimeData()->urls();
  if (urls.isEmpty() || !urls.front().isLocalFile()) return;
  openPath(urls.front().toLocalFile());
  e->acceptProposedAction();
}

void MainWindow::closeEvent(QCloseEvent* e) {
  if (isWindowModified() && !quietErrors_) {
    const auto answer =
        QMessageBox::question(this, tr("Unsaved changes"), tr("Save the session before quitting?"),
                              QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
    if (answer == QMessageBox::Cancel) {
      e->ignore();
      return;
    }
    if (answer == QMessageBox::Save) {
      QString path = sessionPath_;
      if (path.isEmpty())
        path = QFileDialog::getSaveFileName(this, tr("Save session"), "scene.voxplore",
                                            tr("Sessions (*.voxplore)"));
      if (path.isEmpty() || !saveSessionTo(path)) {
        e->ignore();
        return;
      }
    }
  }
  if (ownsAutosave_) QFile::remove(autosavePath());  // a clean exit: nothing to recover
  e->accept();
}

}  // namespace voxplore::app
