// The window's rulers: Tools > Measure (M) makes a ruler of two clicks in the 3D view (picked
// points, MeasureTool) or on a slice (the point under the click); a slice drags the end points it
// holds; the Rulers panel lists them with their lengths and deletes them; the 3D view and the
// slices draw them (ViewAnnotations, SliceView). They are kept in session_.rulers, saved with the
// session, and change no image.
#include <QAction>
#include <QDockWidget>
#include <QMenu>
#include <QMenuBar>
#include <glm/geometric.hpp>

#include "main_window.h"
#include "measure_tool.h"
#include "render_view.h"
#include "ruler_panel.h"
#include "scrolled_panel.h"
#include "slice_view.h"
#include "view_annotations.h"

namespace voxplore::app {

void MainWindow::buildMeasure() {
  annotations_ = new widgets::ViewAnnotations(view_);
  annotations_->setObjectName("viewAnnotations");
  measure_ = new MeasureTool(this);
  rulerPanel_ = new widgets::RulerPanel(this);
  auto* dock = new QDockWidget(tr("Rulers"), this);
  dock->setObjectName("rulersDock");
  dock->setWidget(scrolled(rulerPanel_, dock));
  if (auto* cut = findChild<QDockWidget*>("cuttingDock"))
    tabifyDockWidget(cut, dock);
  else
    addDockWidget(Qt::RightDockWidgetArea, dock);
  connect(rulerPanel_, &widgets::RulerPanel::deleteRequested, this, &MainWindow::deleteRuler);
  connect(rulerPanel_, &widgets::RulerPanel::deleteAllRequested, this,
          &MainWindow::deleteAllRulers);
  connect(annotations_, &widgets::ViewAnnotations::clicked, this, [this](QPointF at) {
    if (!volume_) return;
    const FrameParams f = currentFrame();
    const QPoint px = framePixelAt(at, view_->size(), f.width, f.height);
    measure_->clickView(volume_, f, px.x(), px.y());
  });
  for (widgets::SliceView* s : slices_) {
    connect(s, &widgets::SliceView::measured, measure_, &MeasureTool::clickPoint);
    connect(s, &widgets::SliceView::rulerEndMoved, this, &MainWindow::moveRulerEnd);
  }
  connect(measure_, &MeasureTool::progressChanged, this, &MainWindow::showMeasureProgress);
  connect(measure_, &MeasureTool::missed, this, [this] {
    setStatus(StatusKind::Info,
              tr("Measure: nothing there to measure to (the ray shows no point of the volume); "
                 "click where the volume shows"));
  });
  connect(measure_, &MeasureTool::rulerMade, this, [this](const Ruler& r) {
    session_.rulers.push_back(r);
    markModified();
    showRulers();
    setStatus(StatusKind::Info, rulerText(session_.rulers.size() - 1));
  });
  connect(this, &MainWindow::volumeLoaded, this, [this] {
    measure_->cancel();
    showRulers();
  });
}

void MainWindow::buildToolsMenu() {
  QMenu* tools = menuBar()->addMenu(tr("&Tools"));
  measureAction_ = tools->addAction(tr("&Measure"));
  measureAction_->setObjectName("measureAction");
  measureAction_->setCheckable(true);
  measureAction_->setShortcut(QKeySequence(Qt::Key_M));
  measureAction_->setToolTip(
      tr("Make rulers: click two points in the 3D view or on a slice (Esc cancels a half-made "
         "one)"));
  connect(measureAction_, &QAction::toggled, this, [this](bool on) {
    annotations_->setMeasuring(on);
    for (widgets::SliceView* s : slices_) s->setMeasuring(on);
    if (!on) measure_->cancel();
    if (on) {
      if (auto* dock = findChild<QDockWidget*>("rulersDock"); dock && dock->isVisible())
        dock->raise();
      setStatus(StatusKind::Info,
                tr("Measure: click two points in the 3D view or on a slice; Esc cancels"));
    }
  });
  cancelRulerAction_ = tools->addAction(tr("&Cancel Ruler"), this, [this] {
    measure_->cancel();
    setStatus(StatusKind::Info, tr("Measure: ruler cancelled"));
  });
  cancelRulerAction_->setObjectName("cancelRuler");
  cancelRulerAction_->setShortcut(QKeySequence(Qt::Key_Escape));
  cancelRulerAction_->setEnabled(false);
  deleteAllAction_ = tools->addAction(tr("&Delete All Rulers"), this, &MainWindow::deleteAllRulers);
  deleteAllAction_->setEnabled(false);
}

void MainWindow::deleteRuler(int index) {
  if (index < 0 || std::size_t(index) >= session_.rulers.size()) return;
  session_.rulers.erase(session_.rulers.begin() + index);
  markModified();
  showRulers();
}

void MainWindow::moveRulerEnd(int index, int end, glm::dvec3 world) {
  if (index < 0 || std::size_t(index) >= session_.rulers.size()) return;
  Ruler& r = session_.rulers[std::size_t(index)];
  (end == 0 ? r.a : r.b) = world;
  markModified();
  showRulers();
  setStatus(StatusKind::Info, rulerText(std::size_t(index)));
}

QString MainWindow::rulerLength(const Ruler& r) const {
  return widgets::lengthText(glm::distance(r.a, r.b), view_->worldUnit());
}

QString MainWindow::rulerText(std::size_t index) const {
  return tr("Ruler %1: %2").arg(index + 1).arg(rulerLength(session_.rulers[index]));
}

void MainWindow::deleteAllRulers() {
  if (session_.rulers.empty()) return;
  session_.rulers.clear();
  markModified();
  showRulers();
}

void MainWindow::showRulers() {
  std::vector<widgets::RulerMark> marks;
  QStringList entries;
  for (std::size_t i = 0; i < session_.rulers.size(); ++i) {
    const Ruler& r = session_.rulers[i];
    marks.push_back({r.a, r.b, rulerLength(r)});
    entries << rulerText(i);
  }
  rulerPanel_->setRulers(entries);
  annotations_->setRulers(marks);
  for (widgets::SliceView* s : slices_) s->setRulers(marks);
  deleteAllAction_->setEnabled(!marks.empty());
}

void MainWindow::showMeasureProgress() {
  const std::optional<glm::dvec3> first = measure_->pendingPoint();
  annotations_->setPendingPoint(first);
  for (widgets::SliceView* s : slices_) s->setPendingPoint(first);
  cancelRulerAction_->setEnabled(measure_->inProgress());
  if (first) setStatus(StatusKind::Info, tr("Measure: click the second point; Esc cancels"));
}

void MainWindow::annotationsFollowFrame() {
  annotations_->setCamera(session_.frame.camera, view_->frameSize());
}

}  // namespace voxplore::app
