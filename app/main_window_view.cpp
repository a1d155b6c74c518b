// The window's view aids: the value under the cursor in the status bar, the standard axis views
// and fit, and the transfer function's colour legend in the view's overlay; the Render
// settings panel's edits; the watch on a mapped volume's file.
#include <QAction>
#include <QHash>
#include <QLabel>
#include <QMenu>
#include <QSettings>
#include <QStatusBar>
#include <algorithm>
#include <cmath>

#include "camera_control.h"
#include "core/orientation.h"
#include "cursor_probe.h"
#include "main_window.h"
#include "render_view.h"
#include "settings_panel.h"
#include "slice_view.h"

namespace voxplore::app {

namespace {
/// Where the legend's setting is remembered.
constexpr char kLegendKey[] = "view/legend";

struct AxisView {
  const char* text;
  glm::dvec3 forward, up;
  Qt::Key key;
};
// The camera looks along the axis; up is +z, or +y when looking along z.
const AxisView kAxisViews[] = {
    {QT_TRANSLATE_NOOP("MainWindow", "Look Along +&X"), {1, 0, 0}, {0, 0, 1}, Qt::Key_1},
    {QT_TRANSLATE_NOOP("MainWindow", "Look Along -X"), {-1, 0, 0}, {0, 0, 1}, Qt::Key_2},
    {QT_TRANSLATE_NOOP("MainWindow", "Look Along +&Y"), {0, 1, 0}, {0, 0, 1}, Qt::Key_3},
    {QT_TRANSLATE_NOOP("MainWindow", "Look Along -Y"), {0, -1, 0}, {0, 0, 1}, Qt::Key_4},
    {QT_TRANSLATE_NOOP("MainWindow", "Look Along +&Z"), {0, 0, 1}, {0, 1, 0}, Qt::Key_5},
    {QT_TRANSLATE_NOOP("MainWindow", "Look Along -Z"), {0, 0, -1}, {0, 1, 0}, Qt::Key_6},
};
}  // namespace

void MainWindow::watchVolumeFile() {
  fileWatchTimer_.setInterval(2000);
  connect(&fileWatchTimer_, &QTimer::timeout, this, [this] {
    if (!volume_ || !volume_->mapped()) return;
    const QString problem = QString::fromStdString(volume_->fileProblem());
    if (problem.isEmpty() || problem == fileProblemShown_) return;
    fileProblemShown_ = problem;
    showError(problem);
  });
  fileWatchTimer_.start();
}

void MainWindow::buildProbe() {
  probeLabel_ = new QLabel(this);
  probeLabel_->setObjectName("probeText");
  probeLabel_->setToolTip(tr("The point under the cursor: world position, voxel and value"));
  statusBar()->addPermanentWidget(probeLabel_);
  probe_ = new CursorProbe(this);
  connect(probe_, &CursorProbe::probed, this, [this](const Probe& p) {
    if (!hover_) return;
    // The probe's point is in the volume's frame; the status bar shows it in the world.
    Probe shown = p;
    if (volume_) shown.world = volume_->worldPoint(p.world);
    probeLabel_->setText(probeText(shown, view_->worldUnit()));
  });
  connect(view_, &widgets::RenderView::hoverMoved, this, [this](QPointF at) {
    hover_ = at;
    probeCursor();
  });
  connect(view_, &widgets::RenderView::hoverLeft, this, [this] {
    hover_.reset();
    probe_->cancel();
    probeLabel_->clear();
  });
}

QString MainWindow::probeMessage() const {
  return probeLabel_->text();
}

void MainWindow::probeCursor() {
  if (!hover_ || !volume_) return;
  const FrameParams f = currentFrame();
  const QPoint px = framePixelAt(*hover_, view_->size(), f.width, f.height);
  probe_->request(volume_, f, px.x(), px.y());
}

void MainWindow::frameChanged() {
  probeCursor();  // the point under the cursor of the new frame; the old answer is dropped
  const auto [lo, hi] = valueSpan();  // a series' over all its steps, when chosen
  view_->setLegend({session_.frame.tf, lo, hi});
  for (widgets::SliceView* s : slices_) s->setTransferFunction(session_.frame.tf);
  annotationsFollowFrame();
}

void MainWindow::addViewActions(QMenu* viewMenu) {
  QAction* fit = viewMenu->addAction(tr("&Fit to Volume"), this, &MainWindow::fitToVolume);
  fit->setToolTip(tr("Refit the camera to the volume, keeping its direction (F in the view)"));
  QMenu* axes = viewMenu->addMenu(tr("&Standard Views"));
  axisViewActions_.clear();
  for (const AxisView& v : kAxisViews) {
    QAction* a = axes->addAction(tr(v.text), this, [this, v] { showAxisView(v.forward, v.up); });
    a->setShortcut(QKeySequence(Qt::CTRL | v.key));
    axisViewActions_.push_back(a);
  }
  legendAction_ = viewMenu->addAction(tr("Colour &Legend"), this, [this](bool on) {
    view_->setLegendVisible(on);
    QSettings().setValue(kLegendKey, on);
  });
  legendAction_->setObjectName("legendAction");
  legendAction_->setCheckable(true);
  legendAction_->setChecked(QSettings().value(kLegendKey, true).toBool());
  view_->setLegendVisible(legendAction_->isChecked());
  addLayoutActions(viewMenu);
}

void MainWindow::showAxisView(glm::dvec3 forward, glm::dvec3 up) {
  if (!volume_) return;
  // The views look along the world's axes (model section 1); a view along the patient's
  // superior-inferior axis has anterior up, as radiologists read axial images.
  const PatientAxes patient = volume_->patientAxes();
  if (patient != PatientAxes::None && forward.z != 0) up = patientDirection(patient, 'A');
  const QSize s = view_->frameSize();
  setCamera(fitCameraAlong(session_.frame.camera, volume_->frameDirection(forward),
                           volume_->frameDirection(up), volume_->boxMin(), volume_->boxMax(),
                           double(s.width()) / s.height()));
}

void MainWindow::nameAxisViews() {
  const PatientAxes patient = volume_ ? volume_->patientAxes() : PatientAxes::None;
  for (std::size_t i = 0; i < axisViewActions_.size() && i < std::size(kAxisViews); ++i) {
    const AxisView& v = kAxisViews[i];
    QString text = tr(v.text);
    if (patient != PatientAxes::None) {
      // The camera sits on the side the view comes from: looking along +x of LPS is the view
      // from the right.
      static const QHash<QChar, const char*> kSides = {
          {'L', QT_TR_NOOP("From Left")},     {'R', QT_TR_NOOP("From Right")},
          {'A', QT_TR_NOOP("From Anterior")}, {'P', QT_TR_NOOP("From Posterior")},
          {'S', QT_TR_NOOP("From Superior")}, {'I', QT_TR_NOOP("From Inferior")}};
      const std::string side = directionLabel(patient, -v.forward);
      text = tr("%1 (%2)").arg(tr(kSides.value(QChar(side[0]))), text.remove('&'));
    }
    axisViewActions_[i]->setText(text);
  }
  QStringList names;
  for (int a = 0; a < 3; ++a) {
    glm::dvec3 axis(0.0);
    axis[a] = 1.0;
    names << QString::fromStdString(directionLabel(patient, axis));
  }
  view_->setAxisNames(names);
}

void MainWindow::fitToVolume() {
  if (!volume_) return;
  const QSize s = view_->frameSize();
  setCamera(fitCameraToBox(session_.frame.camera, volume_->boxMin(), volume_->boxMax(),
                           double(s.width()) / s.height()));
}

void MainWindow::renderSettingsEdited(const widgets::RenderSettings& s) {
  const bool samplingChanged = !(s.sampling == session_.frame.sampling);
  const bool modeChanged = s.mode != session_.frame.mode ||
                           (s.mode == RenderMode::Iso && !(s.iso == session_.frame.iso));
  session_.frame.sampling = s.sampling;
  session_.frame.threads = s.threads;
  session_.frame.mode = s.mode;
  session_.frame.iso = s.iso;
  if (s.leafSize != leafSize_) rebuildBvh(s.leafSize);
  progressiveSettings_.timeBudgetMs = s.timeBudgetMs;
  progressiveSettings_.refinementPasses = s.refinementPasses;
  if (progressive_) progressive_->setPaused(s.paused);
  if (samplingChanged || modeChanged) markModified();
  requestRender();
}

}  // namespace voxplore::app
