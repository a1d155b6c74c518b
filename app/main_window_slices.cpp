// The window's centre: the 3D view and three slice views (x, y, z) in a grid whose layout the
// View menu chooses (and which slice is large); the shared crosshair point the slice views
// follow, and the slice planes in the 3D view, outlined over its image or drawn into it as opaque
// slices (docs/rendering-model.md, section 12); grey or transfer-function colours per slice; the
// voxel under the cursor of a slice view in the status bar. The layout and these choices are
// remembered between runs.
#include <QAction>
#include <QActionGroup>
#include <QGridLayout>
#include <QLabel>
#include <QMenu>
#include <QSettings>
#include <algorithm>
#include <cmath>

#include "cursor_probe.h"
#include "main_window.h"
#include "render_view.h"
#include "slice_view.h"
#include "view_annotations.h"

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
const char* const kAxisNames[3] = {"X", "Y", "Z"};
/// Where the choices of the View menu are remembered (restoreLayout, saveLayout).
constexpr char kLayoutKey[] = "view/layout", kLargeKey[] = "view/largeSlice",
               kPlanesKey[] = "view/slicePlanes", kColorsKey[] = "view/sliceColors";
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
    connect(s, &widgets::SliceView::cursorPointPicked, this,
            [this](const widgets::VoxelIndex& v) { editSlices([&] { setCursorPoint(v); }); });
    connect(s, &widgets::SliceView::hoverMoved, this, [this](const widgets::VoxelIndex& v) {
      if (!volume_ || !probeLabel_) return;
      Probe p;
      p.hit = p.hasValue = true;
      p.index = glm::dvec3(double(v[0]), double(v[1]), double(v[2]));
      // The world position (model section 1), as the 3D view's probe shows it.
      p.world = volume_->worldPoint(volume_->origin() + p.index * volume_->spacing());
      p.value = volume_->at(v[0], v[1], v[2]);
      hover_.reset();  // the 3D view's answers are not for this position
      probe_->cancel();
      probeLabel_->setText(probeText(p, view_->worldUnit()));
    });
    connect(s, &widgets::SliceView::hoverLeft, this, [this] {
      if (probeLabel_ && !hover_) probeLabel_->clear();
    });
    connect(s, &widgets::SliceView::colorsChosen, this,
            [this, a](widgets::SliceView::Colors c) { editSlices([&] { setSliceColors(a, c); }); });
    connect(s, &widgets::SliceView::largeRequested, this,
            [this](int axis) { setLargeSliceAxis(axis); });
    slices_[std::size_t(a)] = s;
  }
  centreGrid_->addWidget(view_, 0, 0);
  setCentralWidget(centre);
  connect(this, &MainWindow::volumeLoaded, this, &MainWindow::slicesFollowVolume);
  connect(this, &MainWindow::sessionOpened, this, &MainWindow::slicesFollowSession);
  // Opaque slices show each slice's window/level: a new frame as it changes.
  for (widgets::SliceView* s : slices_) {
    connect(s, &widgets::SliceView::windowLevelChanged, this, [this] { showSlicePlanes(); });
    // The user's drag (it has reached the frame through windowLevelChanged already) is an edit
    // to save when the frame shows opaque slices: their windows are in the session.
    connect(s, &widgets::SliceView::windowLevelEdited, this, [this] {
      if (slicesShown_.active()) markModified();
    });
  }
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
  addSliceActions(viewMenu);
}

void MainWindow::addSliceActions(QMenu* viewMenu) {
  QMenu* large = viewMenu->addMenu(tr("&Large Slice"));
  large->setObjectName("largeSliceMenu");
  auto* largeGroup = new QActionGroup(this);
  for (int a = 0; a < 3; ++a) {
    QAction* act = large->addAction(tr("%1 Slice").arg(kAxisNames[a]), this,
                                    [this, a] { setLargeSliceAxis(a); });
    act->setCheckable(true);
    act->setChecked(a == largeAxis_);
    largeGroup->addAction(act);
    largeActions_[a] = act;
  }
  QMenu* planes = viewMenu->addMenu(tr("Slice &Planes in 3D"));
  planes->setObjectName("slicePlanesMenu");
  auto* planeGroup = new QActionGroup(this);
  const std::pair<const char*, SlicePlanes> kPlanes[] = {
      {QT_TR_NOOP("Off"), SlicePlanes::Off},
      {QT_TR_NOOP("Outlines"), SlicePlanes::Outlines},
      {QT_TR_NOOP("Opaque Slices"), SlicePlanes::Opaque}};
  for (std::size_t i = 0; i < std::size(kPlanes); ++i) {
    const SlicePlanes choice = kPlanes[i].second;
    QAction* act =
        planes->addAction(tr(kPlanes[i].first), this, [this, choice] { setSlicePlanes(choice); });
    act->setCheckable(true);
    act->setChecked(choice == slicePlanes_);
    planeGroup->addAction(act);
    planeActions_[i] = act;
  }
  colorSlicesAction_ =
      viewMenu->addAction(tr("Slices in Transfer Function &Colours"), this, [this](bool on) {
        editSlices([&] {
          for (int a = 0; a < 3; ++a)
            setSliceColors(a, on ? widgets::SliceView::Colors::TransferFunction
                                 : widgets::SliceView::Colors::Gray);
        });
      });
  colorSlicesAction_->setObjectName("colorSlices");
  colorSlicesAction_->setToolTip(
      tr("Show every slice in the transfer function's colours (off: grey through its window and "
         "level); a slice's right-click menu sets it alone"));
  colorSlicesAction_->setCheckable(true);
}

void MainWindow::editSlices(const std::function<void()>& change) {
  // The opaque slices are part of the session (its frame): a user's move or recolouring of them
  // is an edit to save, while the same calls made by a load that follows its session are not
  // (nor are the View menu's display choices, which the window remembers on its own).
  // Against the frame's slices, not opaqueSlices(): a slice view moves its own slice before it
  // tells the window.
  const OpaqueSlices before = slicesShown_;
  change();
  if (!(slicesShown_ == before)) markModified();
}

void MainWindow::setLargeSliceAxis(int axis) {
  largeAxis_ = std::clamp(axis, 0, 2);
  for (int a = 0; a < 3; ++a)
    if (largeActions_[a]) largeActions_[a]->setChecked(a == largeAxis_);
  setViewLayout(ViewLayout::OneSliceLarge);
}

void MainWindow::setSlicePlanes(SlicePlanes planes) {
  slicePlanes_ = planes;
  for (std::size_t i = 0; i < std::size(planeActions_); ++i)
    if (planeActions_[i]) planeActions_[i]->setChecked(i == std::size_t(planes));
  showSlicePlanes();
}

void MainWindow::setSliceColors(int axis, widgets::SliceView::Colors colors) {
  slices_[std::size_t(std::clamp(axis, 0, 2))]->setColors(colors);
  if (colorSlicesAction_)
    colorSlicesAction_->setChecked(std::all_of(slices_.begin(), slices_.end(), [](auto* s) {
      return s->colors() == widgets::SliceView::Colors::TransferFunction;
    }));
  showSlicePlanes();
}

OpaqueSlices MainWindow::opaqueSlices() const {
  OpaqueSlices out;
  if (!volume_ || slicePlanes_ != SlicePlanes::Opaque || layout_ == ViewLayout::ThreeD) return out;
  for (int a = 0; a < 3; ++a) {
    const widgets::SliceView* s = slices_[std::size_t(a)];
    OpaqueSlice p;
    p.axis = a;
    p.index = double(cursorPoint_[std::size_t(a)]);
    p.coloring = s->colors() == widgets::SliceView::Colors::TransferFunction
                     ? SliceColoring::TransferFunction
                     : SliceColoring::Gray;
    // (a window of zero or less is a step at the level, as the slice view draws it)
    p.window = std::isfinite(s->windowWidth()) ? std::max(s->windowWidth(), 1e-300) : 1.0;
    p.level = std::isfinite(s->windowLevel()) ? s->windowLevel() : 0.0;
    out.planes.push_back(p);
  }
  return out;
}

void MainWindow::slicesFollowSession() {
  const OpaqueSlices& saved = session_.frame.slices;
  if (!volume_ || !saved.active()) return;
  widgets::VoxelIndex point = cursorPoint_;
  for (const OpaqueSlice& p : saved.planes) {
    widgets::SliceView* s = slices_[std::size_t(p.axis)];
    point[std::size_t(p.axis)] = std::int64_t(std::llround(p.index));
    setSliceColors(p.axis, p.coloring == SliceColoring::TransferFunction
                               ? widgets::SliceView::Colors::TransferFunction
                               : widgets::SliceView::Colors::Gray);
    if (p.coloring == SliceColoring::Gray) s->setWindowLevel(p.window, p.level);
  }
  if (layout_ == ViewLayout::ThreeD) setViewLayout(ViewLayout::ThreeDAndSlices);
  setSlicePlanes(SlicePlanes::Opaque);
  setCursorPoint(point);
}

void MainWindow::showSlicePlanes() {
  if (!annotations_) return;
  std::vector<widgets::PlaneOutline> outlines;
  std::optional<glm::dvec3> crosshair;
  if (volume_ && layout_ != ViewLayout::ThreeD && slicePlanes_ == SlicePlanes::Outlines) {
    for (int a = 0; a < 3; ++a)
      outlines.push_back({widgets::sliceCorners(*volume_, a, cursorPoint_[std::size_t(a)]),
                          widgets::axisColor(a)});
    const glm::dvec3 index{double(cursorPoint_[0]), double(cursorPoint_[1]),
                           double(cursorPoint_[2])};
    crosshair = volume_->origin() + index * volume_->spacing();
  }
  annotations_->setPlanes(std::move(outlines), crosshair);
  // Opaque slices are part of the frame: a new one when they change.
  const OpaqueSlices now = opaqueSlices();
  if (!(now == slicesShown_)) {
    slicesShown_ = now;
    requestRender();
  }
}

void MainWindow::restoreViewChoices() {
  const QSettings settings;
  const QStringList colors = settings.value(kColorsKey).toString().split(',');
  for (int a = 0; a < 3 && a < colors.size(); ++a)
    setSliceColors(a, colors[a] == "tf" ? widgets::SliceView::Colors::TransferFunction
                                        : widgets::SliceView::Colors::Gray);
  const int planes = settings.value(kPlanesKey, int(SlicePlanes::Outlines)).toInt();
  setSlicePlanes(planes == int(SlicePlanes::Off)      ? SlicePlanes::Off
                 : planes == int(SlicePlanes::Opaque) ? SlicePlanes::Opaque
                                                      : SlicePlanes::Outlines);
  largeAxis_ = std::clamp(settings.value(kLargeKey, 2).toInt(), 0, 2);
  for (int a = 0; a < 3; ++a) largeActions_[a]->setChecked(a == largeAxis_);
  const int layout = settings.value(kLayoutKey, int(ViewLayout::ThreeD)).toInt();
  setViewLayout(ViewLayout(std::clamp(layout, 0, int(std::size(kLayouts)) - 1)));
}

void MainWindow::saveViewChoices() const {
  QSettings settings;
  settings.setValue(kLayoutKey, int(layout_));
  settings.setValue(kLargeKey, largeAxis_);
  settings.setValue(kPlanesKey, int(slicePlanes_));
  QStringList colors;
  for (const widgets::SliceView* s : slices_)
    colors << (s->colors() == widgets::SliceView::Colors::TransferFunction ? "tf" : "gray");
  settings.setValue(kColorsKey, colors.join(','));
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
    case ViewLayout::OneSliceLarge: {
      // The large slice on the left, the 3D view and the other two slices (in axis order) in a
      // column beside it.
      centreGrid_->addWidget(slices_[std::size_t(largeAxis_)], 0, 0, 3, 1);
      centreGrid_->addWidget(view_, 0, 1);
      int row = 1;
      for (int a = 0; a < 3; ++a)
        if (a != largeAxis_) centreGrid_->addWidget(slices_[std::size_t(a)], row++, 1);
      centreGrid_->setColumnStretch(0, 3);
      centreGrid_->setColumnStretch(1, 1);
      for (int i = 0; i < 3; ++i) centreGrid_->setRowStretch(i, 1);
      break;
    }
  }
  for (widgets::SliceView* s : slices_) s->setVisible(layout != ViewLayout::ThreeD);
  showSlicePlanes();
}

void MainWindow::setCursorPoint(const widgets::VoxelIndex& point) {
  cursorPoint_ = point;
  if (volume_)
    for (std::size_t a = 0; a < 3; ++a)
      cursorPoint_[a] = std::clamp<std::int64_t>(cursorPoint_[a], 0, volume_->dims()[a] - 1);
  for (widgets::SliceView* s : slices_) s->setCursorPoint(cursorPoint_);
  showSlicePlanes();
}

int flatAxis(const Volume& volume) {
  const Dims& d = volume.dims();
  for (int a = 0; a < 3; ++a)
    if (d[std::size_t(a)] == 1 && d[std::size_t(a + 1) % 3] > 1 && d[std::size_t(a + 2) % 3] > 1)
      return a;
  return -1;
}

void MainWindow::slicesFollowVolume() {
  for (widgets::SliceView* s : slices_) s->setVolume(volume_);
  const Dims& d = volume_->dims();
  setCursorPoint({d[0] / 2, d[1] / 2, d[2] / 2});
  // A volume of one slice has a box of no thickness and renders nothing in 3D
  // (docs/rendering-model.md, section 1): its image is the slice view across that axis, shown
  // large unless the user already shows the slices.
  if (const int axis = flatAxis(*volume_); axis >= 0 && layout_ == ViewLayout::ThreeD)
    setLargeSliceAxis(axis);
}

}  // namespace voxplore::app
