// The ruler tool of the real window, driven with real mouse and key events: Tools > Measure (M),
// two clicks on a slice (the world points of those pixels) or in the 3D view (probePixel's picked
// points; a click that hits nothing said so and ignored), Escape cancelling a half-made ruler,
// the Rulers panel listing, deleting one and all, the rulers drawn in the 3D view (following the
// camera) and on the slices, and saved with the session without changing its image.
#include <QListWidget>
#include <QPushButton>
#include <QTemporaryDir>
#include <glm/geometric.hpp>

#include "cursor_probe.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "measure_tool.h"
#include "ruler_panel.h"
#include "slice_view.h"
#include "view_annotations.h"

using namespace voxplore;
using test::showSample;
using test::showSlices;
using voxplore::app::MainWindow;
using widgets::SliceView;
using widgets::VoxelIndex;

namespace {

/// Presses M, as the user turns the ruler tool on or off.
void pressM(MainWindow& w) {
  QTest::keyClick(w.view(), Qt::Key_M);
}

/// The widget point of voxel v's centre on slice view s (rounded to a whole pixel).
QPoint at(const SliceView* s, const VoxelIndex& v) {
  return s->voxelRect(v).center().toPoint();
}

/// The world point of the pixel a click on voxel v of slice view s clicks: voxel v's position,
/// within half a voxel in the plane.
glm::dvec3 worldOf(const SliceView* s, const VoxelIndex& v) {
  return *s->worldAt(QPointF(at(s, v)));
}

bool near(glm::dvec3 a, glm::dvec3 b, double eps = 1e-6) {
  return glm::length(a - b) <= eps * (1 + glm::length(b));
}

/// A pixel of the 3D view whose ray shows a point of the volume (hit) or none (miss), searched
/// on a grid of widget positions.
std::optional<QPoint> viewPixel(const MainWindow& w, bool hit, QPoint avoid = {-100, -100}) {
  const FrameParams f = w.currentFrame();
  const QSize size = w.view()->size();
  for (int gy = 1; gy < 12; ++gy)
    for (int gx = 1; gx < 12; ++gx) {
      const QPoint p(size.width() * gx / 12, size.height() * gy / 12);
      if ((p - avoid).manhattanLength() < 40) continue;
      const QPoint px = app::framePixelAt(p, size, f.width, f.height);
      if (probePixel(*w.volume(), f, px.x(), px.y()).hit == hit) return p;
    }
  return std::nullopt;
}

/// What the window should pick for a click at widget position p of the 3D view.
Probe picked(const MainWindow& w, QPoint p) {
  const FrameParams f = w.currentFrame();
  const QPoint px = app::framePixelAt(p, w.view()->size(), f.width, f.height);
  return probePixel(*w.volume(), f, px.x(), px.y());
}

/// Makes a ruler on the z slice between voxels a and b.
void rulerOnZ(MainWindow& w, const VoxelIndex& a, const VoxelIndex& b) {
  SliceView* z = w.sliceView(2);
  QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, at(z, a));
  QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, at(z, b));
}

/// The colour distance of two pixels (the largest channel difference).
int difference(QRgb a, QRgb b) {
  return std::max({std::abs(qRed(a) - qRed(b)), std::abs(qGreen(a) - qGreen(b)),
                   std::abs(qBlue(a) - qBlue(b))});
}

/// The smallest difference to `color` of the pixels within one of `p`.
int closest(const QImage& image, QPoint p, const QColor& color) {
  int best = 255;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      best = std::min(best, difference(image.pixel(p + QPoint(dx, dy)), color.rgb()));
  return best;
}

}  // namespace

class MeasureTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void twoClicksOnASliceMakeARulerOfTheirWorldDistance() {
    MainWindow w;
    QVERIFY(showSlices(w));
    QAction* measure = test::menuAction(w, "Tools", "Measure");
    QVERIFY(measure && measure->isCheckable());
    QCOMPARE(measure->shortcut(), QKeySequence(Qt::Key_M));
    pressM(w);
    QVERIFY(measure->isChecked());
    SliceView* z = w.sliceView(2);
    QCOMPARE(w.view()->cursor().shape(), Qt::CrossCursor);
    QCOMPARE(z->cursor().shape(), Qt::CrossCursor);
    const VoxelIndex cursor = w.cursorPoint();
    const QImage before = z->grab().toImage();
    const Dims& d = w.volume()->dims();
    VoxelIndex a = cursor, b = cursor;
    a[0] = d[0] / 5, a[1] = d[1] / 4;
    b[0] = d[0] * 3 / 4, b[1] = d[1] * 2 / 3;
    QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, at(z, a));
    // The first point is drawn and waits for the second; the crosshair did not move.
    QVERIFY(w.measureTool()->pendingPoint().has_value());
    const Volume& vol = *w.volume();
    const glm::dvec3 voxelA =
        vol.origin() + glm::dvec3(double(a[0]), double(a[1]), double(a[2])) * vol.spacing();
    QVERIFY(glm::length(worldOf(z, a) - voxelA) <= 0.5 * glm::length(vol.spacing()));
    QCOMPARE(worldOf(z, a).z, voxelA.z);  // on the slice's plane
    QVERIFY(near(*w.measureTool()->pendingPoint(), worldOf(z, a)));
    QCOMPARE(w.cursorPoint(), cursor);
    QVERIFY(w.statusMessage().contains("second point"));
    QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, at(z, b));
    QCOMPARE(w.cursorPoint(), cursor);
    QVERIFY(!w.measureTool()->pendingPoint());
    QCOMPARE(w.session().rulers.size(), std::size_t(1));
    const Ruler r = w.session().rulers[0];
    QVERIFY(near(r.a, worldOf(z, a)) && near(r.b, worldOf(z, b)));
    QVERIFY(w.isWindowModified());
    // Listed with its length in the volume's unit, and said in the status bar.
    const QString length =
        widgets::lengthText(glm::distance(worldOf(z, a), worldOf(z, b)), w.view()->worldUnit());
    QCOMPARE(w.rulerPanel()->entries(), QStringList{"Ruler 1: " + length});
    QVERIFY2(w.statusMessage().contains(length), qPrintable(w.statusMessage()));
    // Drawn on the z slice in the ruler's colour (both ends lie on it): at its middle.
    const QPointF mid = (z->widgetPoint(r.a) + z->widgetPoint(r.b)) / 2;
    QVERIFY(closest(z->grab().toImage(), mid.toPoint(), widgets::rulerColor()) <= 30);
    QVERIFY(closest(before, mid.toPoint(), widgets::rulerColor()) > 30);
    // And the 3D view draws it where the camera projects it.
    QCOMPARE(w.annotations()->rulers().size(), std::size_t(1));
    const auto pa = w.annotations()->widgetPoint(r.a);
    QVERIFY(pa.has_value());
    double px = 0, py = 0;
    const FrameParams f = w.currentFrame();
    QVERIFY(projectPoint(f.camera, cameraFrame(f.camera), r.a, f.width, f.height, &px, &py));
    QVERIFY(std::abs(pa->x() - (px + 0.5) * w.view()->width() / f.width) < 1e-6);
    const QImage view = w.view()->grab().toImage();
    const QPointF vmid = (*pa + *w.annotations()->widgetPoint(r.b)) / 2;
    QVERIFY(closest(view, vmid.toPoint(), widgets::rulerColor()) <= 30);
    // The rendered frame itself is the volume's alone.
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), test::freshImage(w));
    // M again turns the tool off: a click moves the crosshair again.
    pressM(w);
    QVERIFY(!measure->isChecked());
    QVERIFY(!w.view()->testAttribute(Qt::WA_SetCursor));  // the view's own cursor again
    QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, at(z, a));
    QCOMPARE(w.cursorPoint()[0], a[0]);
    QCOMPARE(w.session().rulers.size(), std::size_t(1));
  }

  void aRulerIsDrawnFaintlyOnASliceThatDoesNotHoldIt() {
    MainWindow w;
    QVERIFY(showSlices(w));
    pressM(w);
    SliceView* z = w.sliceView(2);
    const Dims& d = w.volume()->dims();
    VoxelIndex a = w.cursorPoint(), b = w.cursorPoint();
    a[0] = d[0] / 5, a[1] = d[1] / 4;
    b[0] = d[0] * 3 / 4, b[1] = d[1] / 3;
    rulerOnZ(w, a, b);
    QCOMPARE(w.session().rulers.size(), std::size_t(1));
    const Ruler r = w.session().rulers[0];
    const QPoint mid = ((z->widgetPoint(r.a) + z->widgetPoint(r.b)) / 2).toPoint();
    QVERIFY(closest(z->grab().toImage(), mid, widgets::rulerColor()) <= 30);
    // Two slices on, the slice holds neither end: its projection is drawn faintly (changed
    // pixels, none of the solid colour).
    test::wheel(z, z->rect().center(), 120);
    test::wheel(z, z->rect().center(), 120);
    QVERIFY(!z->onSlice(r.a) && !z->onSlice(r.b));
    const QImage faint = z->grab().toImage();
    QVERIFY(closest(faint, mid, widgets::rulerColor()) > 30);
    z->setRulers({});
    const QImage none = z->grab().toImage();
    int changed = 0;
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        changed += faint.pixel(mid + QPoint(dx, dy)) != none.pixel(mid + QPoint(dx, dy));
    QVERIFY2(changed > 0, "the faint ruler is drawn");
  }

  void aSliceDragsTheEndPointsOfTheRulersItHolds() {
    MainWindow w;
    QVERIFY(showSlices(w));
    pressM(w);
    SliceView* z = w.sliceView(2);
    const Dims& d = w.volume()->dims();
    VoxelIndex a = w.cursorPoint(), b = a, c = a;
    a[0] = d[0] / 5, a[1] = d[1] / 4;
    b[0] = d[0] * 3 / 4, b[1] = d[1] / 3;
    c[0] = d[0] / 2, c[1] = d[1] * 3 / 4;
    rulerOnZ(w, a, b);
    pressM(w);  // the tool off: a drag on an end point moves it all the same
    const Ruler before = w.session().rulers.at(0);
    QCOMPARE(z->rulerEndAt(z->widgetPoint(before.b)), std::optional(std::pair{0, 1}));
    const VoxelIndex cursor = w.cursorPoint();
    test::drag(z, Qt::LeftButton, Qt::NoModifier, z->widgetPoint(before.b).toPoint(), at(z, c));
    QCOMPARE(w.session().rulers.size(), std::size_t(1));
    const Ruler after = w.session().rulers[0];
    QCOMPARE(after.a, before.a);
    QVERIFY(near(after.b, worldOf(z, c)));
    QCOMPARE(w.cursorPoint(), cursor);  // the crosshair stayed
    QVERIFY(w.isWindowModified());
    const QString length =
        widgets::lengthText(glm::distance(after.a, after.b), w.view()->worldUnit());
    QCOMPARE(w.rulerPanel()->entries(), QStringList{"Ruler 1: " + length});
    QCOMPARE(w.annotations()->rulers().at(0).b, after.b);
    // A press on an end point that does not move is the click it would have been.
    QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, z->widgetPoint(after.a).toPoint());
    QCOMPARE(w.session().rulers[0].a, after.a);
    QCOMPARE(w.cursorPoint()[0], a[0]);
    // Two slices on, the slice holds neither end: a drag there moves the crosshair instead.
    test::wheel(z, z->rect().center(), 120);
    test::wheel(z, z->rect().center(), 120);
    QVERIFY(!z->rulerEndAt(z->widgetPoint(after.a)));
    test::drag(z, Qt::LeftButton, Qt::NoModifier, z->widgetPoint(after.a).toPoint(), at(z, c));
    QCOMPARE(w.session().rulers[0].a, after.a);
    QCOMPARE(w.cursorPoint()[0], c[0]);
  }

  void aClickInThe3DViewPicksTheProbedPointAndAMissIsSaidAndIgnored() {
    MainWindow w;
    QVERIFY(showSlices(w));
    const auto hit = viewPixel(w, true);
    const auto miss = viewPixel(w, false);
    QVERIFY(hit && miss);
    const auto hit2 = viewPixel(w, true, *hit);
    QVERIFY(hit2);
    pressM(w);
    widgets::RenderView* view = w.view();
    QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, *miss);
    QTRY_VERIFY_WITH_TIMEOUT(!w.measureTool()->picking(), 10000);
    QVERIFY(!w.measureTool()->pendingPoint());
    QVERIFY2(w.statusMessage().contains("nothing there"), qPrintable(w.statusMessage()));
    const Probe first = picked(w, *hit);
    QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, *hit);
    QTRY_VERIFY_WITH_TIMEOUT(w.measureTool()->pendingPoint().has_value(), 10000);
    QCOMPARE(*w.measureTool()->pendingPoint(), first.world);
    // A miss between the two does not end the ruler.
    QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, *miss);
    const Probe second = picked(w, *hit2);
    QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, *hit2);
    QTRY_COMPARE_WITH_TIMEOUT(w.session().rulers.size(), std::size_t(1), 10000);
    QCOMPARE(w.session().rulers[0], (Ruler{first.world, second.world}));
    // The click did not orbit the camera; a drag still does, and the drawing follows.
    const Camera camera = w.session().frame.camera;
    const auto before = w.annotations()->widgetPoint(first.world);
    test::drag(view, Qt::LeftButton, Qt::NoModifier, view->rect().center(),
               view->rect().center() + QPoint(60, 0));
    QVERIFY(!(w.session().frame.camera == camera));
    QCOMPARE(w.session().rulers.size(), std::size_t(1));  // a drag is not a click
    const FrameParams f = w.currentFrame();
    double px = 0, py = 0;
    QVERIFY(
        projectPoint(f.camera, cameraFrame(f.camera), first.world, f.width, f.height, &px, &py));
    const auto after = w.annotations()->widgetPoint(first.world);
    QVERIFY(after && before && (*after - *before).manhattanLength() > 1);
    QVERIFY(std::abs(after->x() - (px + 0.5) * view->width() / f.width) < 1e-6);
    QVERIFY(std::abs(after->y() - (py + 0.5) * view->height() / f.height) < 1e-6);
  }

  void escapeCancelsAHalfMadeRuler() {
    MainWindow w;
    QVERIFY(showSlices(w));
    pressM(w);
    SliceView* z = w.sliceView(2);
    const VoxelIndex c = w.cursorPoint();
    VoxelIndex a = c;
    a[0] = 2;
    QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, at(z, a));
    QVERIFY(w.measureTool()->pendingPoint().has_value());
    QTest::keyClick(z, Qt::Key_Escape);
    QVERIFY(!w.measureTool()->pendingPoint());
    QVERIFY(w.statusMessage().contains("cancelled"));
    // Still measuring: the next two clicks make one ruler from the next click on.
    VoxelIndex b = c;
    b[1] = 3;
    rulerOnZ(w, c, b);
    QCOMPARE(w.session().rulers.size(), std::size_t(1));
    QVERIFY(near(w.session().rulers[0].a, worldOf(z, c)));
  }

  void rulersAreDeletedOneAtATimeOrAll() {
    MainWindow w;
    QVERIFY(showSlices(w));
    pressM(w);
    const VoxelIndex c = w.cursorPoint();
    for (int i = 1; i <= 3; ++i) {
      VoxelIndex b = c;
      b[0] = c[0] + 2 * i;
      rulerOnZ(w, c, b);
    }
    QCOMPARE(w.session().rulers.size(), std::size_t(3));
    const std::vector<Ruler> made = w.session().rulers;
    widgets::RulerPanel* panel = w.rulerPanel();
    QCOMPARE(panel->entries().size(), 3);
    QVERIFY(panel->entries()[2].startsWith("Ruler 3: "));
    // Select the second in the list and press Delete.
    QListWidget* list = panel->list();
    list->raise();
    panel->window()->activateWindow();
    QTest::mouseClick(list->viewport(), Qt::LeftButton, Qt::NoModifier,
                      list->visualItemRect(list->item(1)).center());
    QCOMPARE(list->currentRow(), 1);
    auto* remove = panel->findChild<QPushButton*>("deleteRuler");
    QVERIFY(remove && remove->isEnabled());
    QTest::mouseClick(remove, Qt::LeftButton);
    QCOMPARE(w.session().rulers, (std::vector<Ruler>{made[0], made[2]}));
    QCOMPARE(panel->entries().size(), 2);
    QCOMPARE(w.annotations()->rulers().size(), std::size_t(2));
    // The Delete key in the list deletes the selected one.
    list->setFocus();
    list->setCurrentRow(0);
    QTest::keyClick(list, Qt::Key_Delete);
    QCOMPARE(w.session().rulers, (std::vector<Ruler>{made[2]}));
    // Delete All, from the panel.
    auto* all = panel->findChild<QPushButton*>("deleteAllRulers");
    QTest::mouseClick(all, Qt::LeftButton);
    QVERIFY(w.session().rulers.empty());
    QVERIFY(panel->entries().isEmpty());
    QVERIFY(w.annotations()->rulers().empty());
    QVERIFY(!all->isEnabled());
    QVERIFY(!test::menuAction(w, "Tools", "Delete All Rulers")->isEnabled());
  }

  void rulersAreSavedWithTheSessionAndComeBackWithoutChangingTheImage() {
    QTemporaryDir dir;
    const QString path = dir.filePath("measured.voxplore");
    std::vector<Ruler> made;
    {
      MainWindow w;
      QVERIFY(showSlices(w));
      pressM(w);
      const VoxelIndex c = w.cursorPoint();
      VoxelIndex b = c;
      b[0] = 1, b[1] = 2;
      rulerOnZ(w, c, b);
      made = w.session().rulers;
      QCOMPARE(made.size(), std::size_t(1));
      QVERIFY(w.saveSessionTo(path));
    }
    MainWindow w;
    QVERIFY(test::showWindow(w, 1000, 760));
    test::openAndConverge(w, path);
    QCOMPARE(w.session().rulers, made);
    QCOMPARE(w.rulerPanel()->entries().size(), 1);
    QCOMPARE(w.annotations()->rulers().size(), std::size_t(1));
    // A session without rulers opens without any.
    MainWindow plain;
    QVERIFY(test::showSample(plain, 1000, 760));
    QVERIFY(plain.session().rulers.empty());
    QVERIFY(plain.rulerPanel()->entries().isEmpty());
    // The rulers change no pixel: the image is the render of the frame alone.
    QCOMPARE(w.view()->frameImage(), test::freshImage(w));
  }
};

std::unique_ptr<QObject> voxplore::test::makeMeasureTests() {
  return std::make_unique<MeasureTests>();
}

#include "gui_measure_test.moc"
