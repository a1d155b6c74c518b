// The window's centre: the 3D view and three slice views (x, y, z) in a grid whose layout the
// View menu chooses; the shared crosshair point the slice views follow; the voxel under the
// cursor of a slice view in the status bar.
#include <QAction>
#include <QActionGroup>
#include <QGridLayout>
#include <QLabel>
#include <QMenu>

#include "cursor_probe.h"
#include "main_window.h"
#include "render_view.h"
#include "slice_view.h"

namespace voxplore::app {

namespace {
struct LayoutChoice {
  const char* text;
  const char* name;
  MainWindow::ViewLayout layout;
};
const LayoutChoice kLayouts[] = {
    {QT_TRANSLATE_NOOP("MainWindow", "3D Only"), "layout3D", MainWindow::ViewLayout::ThreeD},
    {QT_TRANSLATE_NOOP("MainWindow", "3D and Slices"), "layoutSlices",
     MainWindow::ViewLayout::ThreeDAndSlices},
    {QT_TRANSLATE_NOOP("MainWindow", "One Slice Large"), "layoutOneSlice",
     MainWindow::ViewLayout::OneSliceLarge},
};
}  // namespace

void MainWindow::buildCentre() {
  auto* centre = new QWidget(this);
  centre->setObjectName("centre");
  centreGrid_ = new QGridLayout(centre);
  centreGrid_->setContentsMargins(0, 0, 0, 0);
  centreGrid_->setSpacing(2);
  for (int a = 0; a < 3; ++a) {
    auto* s = new widgets::SliceView(a, centre);
    s->setObjectName(QStringLiteral("sliceView%1").arg(QChar('X' + a)));
    s->hide();
    connect(s, &widgets::SliceView::cursorPointPicked, this, &MainWindow::setCursorPoint);
    connect(s, &widgets::SliceView::hoverMoved, this, [this](const widgets::VoxelIndex& v) {
      if (!volume_ || !probeLabel_) return;
      Probe p;
      p.hit = p.hasValue = true;
      p.index = glm::dvec3(double(v[0]), double(v[1]), double(v[2]));
      p.world = volume_->origin() + p.index * volume_->spacing();
      p.value = volume_->at(v[0], v[1], v[2]);
      hover_.reset();  // the 3D view's answers are not for this position
      probe_->cancel();
      probeLabel_->setText(probeText(p, view_->worldUnit()));
    });
    connect(s, &widgets::SliceView::hoverLeft, this, [this] {
      if (probeLabel_ && !hover_) probeLabel_->clear();
    });
    slices_[std::size_t(a)] = s;
  }
  centreGrid_->addWidget(view_, 0, 0);
  setCentralWidget(centre);
  connect(this, &MainWindow::volumeLoaded, this, &MainWindow::slicesFollowVolume);
}

void MainWindow::addLayoutActions(QMenu* viewMenu) {
  viewMenu->addSection(tr("Layout"));
  auto* group = new QActionGroup(this);
  for (std::size_t i = 0; i < std::size(kLayouts); ++i) {
    const LayoutChoice& c = kLayouts[i];
    QAction* a = viewMenu->addAction(tr(c.text), this, [this, c] { setViewLayout(c.layout); });
    a->setObjectName(c.name);
    a->setCheckable(true);
    a->setChecked(c.layout == layout_);
    group->addAction(a);
    layoutActions_[i] = a;
  }
  bilinearAction_ = viewMenu->addAction(tr("&Bilinear Slices"), this, [this](bool on) {
    for (widgets::SliceView* s : slices_)
      s->setFilter(on ? widgets::SliceView::Filter::Bilinear : widgets::SliceView::Filter::Nearest);
  });
  bilinearAction_->setObjectName("bilinearSlices");
  bilinearAction_->setToolTip(tr("Filter the slice images bilinearly (off: nearest voxel)"));
  bilinearAction_->setCheckable(true);
}

void MainWindow::setViewLayout(ViewLayout layout) {
  layout_ = layout;
  for (std::size_t i = 0; i < std::size(kLayouts); ++i)
    if (layoutActions_[i]) layoutActions_[i]->setChecked(kLayouts[i].layout == layout);
  // Only the places change: the 3D view is the same widget, with its camera and frame.
  centreGrid_->removeWidget(view_);
  for (widgets::SliceView* s : slices_) centreGrid_->removeWidget(s);
  for (int i = 0; i < 3; ++i) {
    centreGrid_->setRowStretch(i, 0);
    centreGrid_->setColumnStretch(i, 0);
  }
  widgets::SliceView *x = slices_[0], *y = slices_[1], *z = slices_[2];
  switch (layout) {
    case ViewLayout::ThreeD:
      centreGrid_->addWidget(view_, 0, 0);
      break;
    case ViewLayout::ThreeDAndSlices:
      centreGrid_->addWidget(view_, 0, 0);
      centreGrid_->addWidget(z, 0, 1);
      centreGrid_->addWidget(y, 1, 0);
      centreGrid_->addWidget(x, 1, 1);
      for (int i = 0; i < 2; ++i) {
        centreGrid_->setRowStretch(i, 1);
        centreGrid_->setColumnStretch(i, 1);
      }
      break;
    case ViewLayout::OneSliceLarge:
      centreGrid_->addWidget(z, 0, 0, 3, 1);
      centreGrid_->addWidget(view_, 0, 1);
      centreGrid_->addWidget(y, 1, 1);
      centreGrid_->addWidget(x, 2, 1);
      centreGrid_->setColumnStretch(0, 3);
      centreGrid_->setColumnStretch(1, 1);
      for (int i = 0; i < 3; ++i) centreGrid_->setRowStretch(i, 1);
      break;
  }
  for (widgets::SliceView* s : slices_) s->setVisible(layout != ViewLayout::ThreeD);
}

void MainWindow::setCursorPoint(const widgets::VoxelIndex& point) {
  cursorPoint_ = point;
  if (volume_)
    for (std::size_t a = 0; a < 3; ++a)
      cursorPoint_[a] = std::clamp<std::int64_t>(cursorPoint_[a], 0, volume_->dims()[a] - 1);
  for (widgets::SliceView* s : slices_) s->setCursorPoint(cursorPoint_);
}

void MainWindow::slicesFollowVolume() {
  for (widgets::SliceView* s : slices_) s->setVolume(volume_);
  const Dims& d = volume_->dims();
  setCursorPoint({d[0] / 2, d[1] / 2, d[2] / 2});
}

}  // namespace voxplore::app
