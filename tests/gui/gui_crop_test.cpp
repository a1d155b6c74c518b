// The crop box's handles in the 3D view, driven with real mouse events on the render view: they
// show while the Cutting panel is on screen, a hovered handle shows a resize cursor, dragging
// one moves its face (the panel's sliders, the frame and a saved session follow), a drag
// elsewhere still orbits, and neither the frame nor an exported screenshot contains them.
#include <QDockWidget>
#include <QSlider>
#include <QTemporaryDir>
#include <cmath>
#include <glm/geometric.hpp>
#include <sstream>

#include "cli.h"
#include "crop_handles.h"
#include "cutting_panel.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "io/image_io.h"
#include "session/session.h"

using namespace voxplore;
using test::converged;
using test::freshImage;
using voxplore::app::MainWindow;
using widgets::cropFaceIndex;
using widgets::CropOverlay;
using widgets::CuttingPanel;

namespace {

QDockWidget* cuttingDock(MainWindow& w) {
  return w.findChild<QDockWidget*>("cuttingDock");
}

/// Brings the dock's tab to the front, as a click on its tab does.
void raiseDock(MainWindow& w, const char* name) {
  auto* dock = w.findChild<QDockWidget*>(name);
  QVERIFY(dock);
  dock->raise();
  QTRY_VERIFY_WITH_TIMEOUT(!dock->visibleRegion().isEmpty(), 10000);
}

/// The sample open and converged with the Cutting panel in front (the handles shown).
bool showWithHandles(MainWindow& w) {
  if (!test::showSample(w, 900, 640)) return false;
  raiseDock(w, "cuttingDock");
  // Converged again, should the panel's tab have changed the view's size.
  [&] {
    QTRY_VERIFY_WITH_TIMEOUT(w.view()->cropHandlesVisible(), 10000);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
  }();
  return !QTest::currentTestFailed();
}

/// Where `world` shows in the view (widget pixels), by projectPoint with the window's camera.
QPointF onScreen(const MainWindow& w, glm::dvec3 world) {
  const Camera& c = w.session().frame.camera;
  const QSize fs = w.view()->frameSize();
  double px = 0, py = 0;
  if (!projectPoint(c, cameraFrame(c), world, fs.width(), fs.height(), &px, &py)) return {-1, -1};
  return QPointF((px + 0.5) * w.view()->width() / fs.width(),
                 (py + 0.5) * w.view()->height() / fs.height());
}

/// The centre of the crop box's face (within the volume), as the session has it.
glm::dvec3 faceCentre(const MainWindow& w, int axis, bool high) {
  const glm::dvec3 lo = w.volume()->boxMin(), hi = w.volume()->boxMax();
  const CropBox b = clippedBox(w.session().frame.clip, lo, hi);
  glm::dvec3 c = 0.5 * (b.lo + b.hi);
  c[axis] = high ? b.hi[axis] : b.lo[axis];
  return c;
}

/// The handle of the face as the view draws it.
CropOverlay::Handle handle(const MainWindow& w, int axis, bool high) {
  return w.view()->cropOverlayShown().handles[std::size_t(cropFaceIndex(axis, high))];
}

/// The screen direction of +axis at the face's centre, widget pixels per world unit, from the
/// face's centre and a point one unit along the axis.
QPointF axisOnScreen(const MainWindow& w, int axis, bool high) {
  const glm::dvec3 c = faceCentre(w, axis, high);
  glm::dvec3 unit(0.0);
  unit[axis] = 1.0;
  return onScreen(w, c + unit) - onScreen(w, c);
}

double length(QPointF p) {
  return std::hypot(p.x(), p.y());
}

/// A point of the view at least 40 pixels from every handle.
QPoint awayFromHandles(const MainWindow& w) {
  const CropOverlay o = w.view()->cropOverlayShown();
  for (int y = 40; y < w.view()->height() - 40; y += 20) {
    for (int x = 40; x < w.view()->width() - 40; x += 20) {
      bool far = true;
      for (const CropOverlay::Handle& h : o.handles)
        if (h.shown && length(h.at - QPointF(x, y)) < 40) far = false;
      if (far) return QPoint(x, y);
    }
  }
  return QPoint(5, 5);
}

bool isResizeCursor(Qt::CursorShape s) {
  return s == Qt::SizeHorCursor || s == Qt::SizeVerCursor || s == Qt::SizeBDiagCursor ||
         s == Qt::SizeFDiagCursor;
}

/// The colour the view shows at `at` (widget pixels), drawn handles included.
QRgb shownPixel(widgets::RenderView* view, QPoint at) {
  return view->grab().toImage().pixel(at);
}

}  // namespace

class CropHandleTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void hoveringAHandleShowsAResizeCursor() {
    MainWindow w;
    QVERIFY(showWithHandles(w));
    widgets::RenderView* view = w.view();
    const CropOverlay::Handle h = handle(w, 0, true);
    QVERIFY(h.shown && h.grabbable);
    // Drawn where projectPoint puts the face's centre.
    QVERIFY(length(h.at - onScreen(w, faceCentre(w, 0, true))) < 0.5);
    const QPoint at = h.at.toPoint();
    QTest::mouseMove(view, at);
    QCOMPARE(view->hoveredCropHandle(), cropFaceIndex(0, true));
    QVERIFY(isResizeCursor(view->cursor().shape()));
    QTest::mouseMove(view, awayFromHandles(w));
    QCOMPARE(view->hoveredCropHandle(), -1);
    QCOMPARE(view->cursor().shape(), Qt::ArrowCursor);
  }

  void draggingTheHighXHandleMovesTheFace() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(showWithHandles(w));
    widgets::RenderView* view = w.view();
    const QImage whole = view->frameImage();
    const Camera camera = w.session().frame.camera;
    const glm::dvec3 lo = w.volume()->boxMin(), hi = w.volume()->boxMax();
    QVERIFY(!w.session().frame.clip.box);
    // 80 pixels against +x's direction on screen shrinks x1 by 80 pixels' worth of x.
    const QPointF s = axisOnScreen(w, 0, true);
    QVERIFY(length(s) > 0);
    const QPoint from = handle(w, 0, true).at.toPoint();
    const QPoint to = from - (80.0 * s / length(s)).toPoint();
    QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, from);
    for (int i = 1; i <= 10; ++i) QTest::mouseMove(view, from + (to - from) * i / 10);
    // While the button is held the face has moved, and only the coarse passes render.
    QVERIFY(w.session().frame.clip.box.has_value());
    QVERIFY(w.session().frame.clip.box->hi.x < hi.x);
    QTRY_VERIFY_WITH_TIMEOUT(w.progressive()->status().generation == w.frameGeneration() &&
                                 !w.progressive()->status().running,
                             60000);
    QVERIFY(!w.progressive()->status().fullResolution);
    QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, to);
    const double expected =
        hi.x + QPointF::dotProduct(QPointF(to - from), s) / (length(s) * length(s));
    QVERIFY(w.session().frame.clip.box.has_value());
    const CropBox b = *w.session().frame.clip.box;
    QVERIFY2(std::abs(b.hi.x - expected) < 0.02 * (hi.x - expected),
             qPrintable(QString("x1 %1, expected %2").arg(b.hi.x).arg(expected)));
    QVERIFY(b.lo == lo);
    QVERIFY(b.hi.y == hi.y && b.hi.z == hi.z);
    QVERIFY(w.session().frame.camera == camera);  // no orbit
    QVERIFY(w.isWindowModified());
    // The handle followed the mouse along the axis' direction on screen (to within the
    // perspective's change of scale over the move: the drag is linear at the press).
    const QPointF towards = s / length(s);
    const QPointF now = onScreen(w, faceCentre(w, 0, true));
    const double followed = QPointF::dotProduct(now - QPointF(from), towards),
                 moved = QPointF::dotProduct(QPointF(to - from), towards);
    QVERIFY2(
        std::abs(followed - moved) < 0.1 * std::abs(moved),
        qPrintable(QString("the handle moved %1 pixels, the mouse %2").arg(followed).arg(moved)));
    // The slider shows it.
    CuttingPanel* cut = w.cuttingPanel();
    const int position = int(std::lround((b.hi.x - lo.x) / (hi.x - lo.x) * CuttingPanel::kSteps));
    QVERIFY(position < CuttingPanel::kSteps);
    QCOMPARE(cut->cropSlider(0, true)->value(), position);
    QCOMPARE(cut->cropSlider(0, false)->value(), 0);
    // Full quality follows, the cut frame.
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(view->frameImage(), freshImage(w));
    QVERIFY(view->frameImage() != whole);
    // The session saved holds it.
    const QString path = dir.filePath("crop.voxplore");
    QVERIFY(w.saveSessionTo(path));
    const Session saved = loadSession(path.toStdString());
    QVERIFY(saved.frame.clip.box.has_value());
    QCOMPARE(saved.frame.clip.box->hi.x, b.hi.x);
    // Towards +x it grows again: part of the way, then past the volume's side, where it stops.
    const QPoint back = handle(w, 0, true).at.toPoint();
    test::drag(view, Qt::LeftButton, Qt::NoModifier, back, back + (30.0 * s / length(s)).toPoint());
    const double grown = w.session().frame.clip.box->hi.x;
    QVERIFY(grown > b.hi.x && grown < hi.x);
    QCOMPARE(cut->cropSlider(0, true)->value(),
             int(std::lround((grown - lo.x) / (hi.x - lo.x) * CuttingPanel::kSteps)));
    const QPoint again = handle(w, 0, true).at.toPoint();
    test::drag(view, Qt::LeftButton, Qt::NoModifier, again,
               again + (400.0 * s / length(s)).toPoint());
    QVERIFY(!w.session().frame.clip.box.has_value());  // the whole volume again
    QCOMPARE(cut->cropSlider(0, true)->value(), CuttingPanel::kSteps);
    QVERIFY(w.session().frame.camera == camera);
    // The low face dragged past the high one stops a slider step short of it.
    const QPoint low = handle(w, 0, false).at.toPoint();
    test::drag(view, Qt::LeftButton, Qt::NoModifier, low, low + (2000.0 * s / length(s)).toPoint(),
               20);
    const CropBox thin = *w.session().frame.clip.box;
    QVERIFY(std::abs((thin.hi.x - thin.lo.x) - (hi.x - lo.x) / CuttingPanel::kSteps) <
            1e-9 * (hi.x - lo.x));
    QCOMPARE(thin.hi.x, hi.x);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(view->frameImage(), freshImage(w));
  }

  void aDragElsewhereStillOrbitsAndShiftOnAHandlePans() {
    MainWindow w;
    QVERIFY(showWithHandles(w));
    widgets::RenderView* view = w.view();
    const Camera before = w.session().frame.camera;
    const QPoint from = awayFromHandles(w);
    test::drag(view, Qt::LeftButton, Qt::NoModifier, from, from + QPoint(40, 10));
    const Camera orbited = w.session().frame.camera;
    QVERIFY(glm::length(orbited.eye - before.eye) > 1e-3);
    QCOMPARE(orbited.center, before.center);
    QVERIFY(!w.session().frame.clip.box.has_value());
    // Shift + left drag pans, also from a handle.
    const QPoint at = handle(w, 1, true).at.toPoint();
    QVERIFY(handle(w, 1, true).grabbable);
    test::drag(view, Qt::LeftButton, Qt::ShiftModifier, at, at + QPoint(30, 20));
    QVERIFY(glm::length(w.session().frame.camera.center - orbited.center) > 1e-3);
    QVERIFY(!w.session().frame.clip.box.has_value());
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(view->frameImage(), freshImage(w));
  }

  void handlesShowOnlyWhileTheCuttingPanelIsOnScreen() {
    MainWindow w;
    QVERIFY(test::showSample(w, 900, 640));
    widgets::RenderView* view = w.view();
    // The Lighting tab is in front: no box, no handles, and a drag from where the +x handle
    // would be orbits.
    QVERIFY(!view->cropHandlesVisible());
    QVERIFY(view->cropOverlayShown().edges.empty());
    const QPoint at = onScreen(w, faceCentre(w, 0, true)).toPoint();
    QTest::mouseMove(view, at);
    QCOMPARE(view->hoveredCropHandle(), -1);
    QCOMPARE(view->cursor().shape(), Qt::ArrowCursor);
    QCOMPARE(shownPixel(view, at), view->frameImage().pixel(at));
    const Camera before = w.session().frame.camera;
    test::drag(view, Qt::LeftButton, Qt::NoModifier, at, at + QPoint(-30, 0));
    QVERIFY(!(w.session().frame.camera == before));
    QVERIFY(!w.session().frame.clip.box.has_value());
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    // The Cutting tab in front: the box's twelve edges and its handles, drawn over the frame
    // (which stays the renderer's image).
    raiseDock(w, "cuttingDock");
    QTRY_VERIFY_WITH_TIMEOUT(view->cropHandlesVisible(), 10000);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(view->cropOverlayShown().edges.size(), std::size_t(12));
    const QPoint h = handle(w, 0, true).at.toPoint();
    QVERIFY(shownPixel(view, h) != view->frameImage().pixel(h));
    QCOMPARE(view->frameImage(), freshImage(w));
    // The dock closed hides them, opened again shows them.
    cuttingDock(w)->close();
    QTRY_VERIFY_WITH_TIMEOUT(!view->cropHandlesVisible(), 10000);
    QCOMPARE(shownPixel(view, h), view->frameImage().pixel(h));
    cuttingDock(w)->show();
    raiseDock(w, "cuttingDock");
    QTRY_VERIFY_WITH_TIMEOUT(view->cropHandlesVisible(), 10000);
    // Looking along +x the x axis is seen end on: the x faces' handles cannot be grabbed (a drag
    // there orbits), the others can.
    w.showAxisView({1, 0, 0}, {0, 0, 1});
    QVERIFY(!handle(w, 0, true).grabbable && !handle(w, 0, false).grabbable);
    for (int a = 1; a < 3; ++a) QVERIFY(handle(w, a, true).grabbable);
    const QPoint end = onScreen(w, faceCentre(w, 0, false)).toPoint();
    QTest::mouseMove(view, end);
    QCOMPARE(view->hoveredCropHandle(), -1);
    const Camera along = w.session().frame.camera;
    test::drag(view, Qt::LeftButton, Qt::NoModifier, end, end + QPoint(0, 25));
    QVERIFY(!(w.session().frame.camera == along));
    QVERIFY(!w.session().frame.clip.box.has_value());
  }

  void theExportedScreenshotHasNoHandles() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(showWithHandles(w));
    widgets::RenderView* view = w.view();
    const QPoint from = handle(w, 2, true).at.toPoint();
    test::drag(view, Qt::LeftButton, Qt::NoModifier, from, from + QPoint(0, 40));
    QVERIFY(w.session().frame.clip.box.has_value());
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    const QPoint h = handle(w, 0, true).at.toPoint();
    QVERIFY(shownPixel(view, h) != view->frameImage().pixel(h));  // drawn in the view
    const QSize size = view->frameSize();
    const QString shot = dir.filePath("shot.png");
    QSignalSpy done(&w, &MainWindow::exportFinished);
    w.exportScreenshot(shot, size.width(), size.height(), false);
    QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 60000);
    QVERIFY2(done.at(0).at(0).toBool(), qPrintable(done.at(0).at(1).toString()));
    // Exactly `voxplore render --session` of the scene: no handle, no edge.
    const QString session = dir.filePath("s.voxplore");
    QVERIFY(w.saveSessionTo(session));
    const QString headless = dir.filePath("headless.png");
    std::ostringstream out, err;
    const int rc =
        cli::run({"render", "--session", session.toStdString(), "--size",
                  QStringLiteral("%1x%2").arg(size.width()).arg(size.height()).toStdString(), "-o",
                  headless.toStdString()},
                 out, err);
    QVERIFY2(rc == 0, err.str().c_str());
    const Image exported = readImage(shot.toStdString()),
                reference = readImage(headless.toStdString());
    QCOMPARE(exported.width, size.width());
    QVERIFY(exported.pixels == reference.pixels);
    // And the view's frame is that image too.
    QCOMPARE(view->frameImage(), freshImage(w));
  }
};

std::unique_ptr<QObject> voxplore::test::makeCropHandleTests() {
  return std::make_unique<CropHandleTests>();
}

#include "gui_crop_test.moc"
