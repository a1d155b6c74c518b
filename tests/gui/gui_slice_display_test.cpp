// How the slice views show the volume, driven with real mouse and key events: the transfer
// function's colours (a slice's right-click menu, the View menu) following TF edits live, the
// large slice of any axis, the slice planes' outlines and the crosshair point in the 3D view
// (following the slices and the camera), and these choices remembered between runs.
#include <QMenu>
#include <QSettings>
#include <QTemporaryDir>
#include <glm/geometric.hpp>

#include "gui_test_util.h"
#include "gui_tests.h"
#include "io/nrrd.h"
#include "slice_view.h"
#include "test_util.h"
#include "tf_editor.h"
#include "view_annotations.h"

using namespace voxplore;
using test::showSample;
using test::showSlices;
using test::subAction;
using voxplore::app::MainWindow;
using widgets::SliceView;
using widgets::VoxelIndex;

namespace {

/// Opens slice view s's menu with a right click and chooses `text` in it.
bool chooseInSliceMenu(SliceView* s, const QString& text) {
  QTest::mouseClick(s, Qt::RightButton, Qt::NoModifier, s->rect().center());
  if (!QTest::qWaitFor([s] { return s->menu()->isVisible(); }, 5000)) return false;
  for (QAction* a : s->menu()->actions())
    if (a->text().remove('&') == text) {
      a->trigger();
      s->menu()->close();
      return true;
    }
  return false;
}

/// Pixels of slice view s's image that are not the TF's colour of their voxel.
int colorMismatches(const MainWindow& w, const SliceView* s, const TransferFunction& tf) {
  const Volume& vol = *w.volume();
  const QImage& img = s->image();
  const int a = s->axis();
  int bad = 0;
  for (int r = 0; r < img.height(); ++r)
    for (int u = 0; u < img.width(); ++u) {
      VoxelIndex idx = s->cursorPoint();
      idx[std::size_t(a == 0 ? 1 : 0)] = u;
      idx[std::size_t(a == 2 ? 1 : 2)] = img.height() - 1 - r;
      const std::uint32_t want = transferFunctionPixel(tf, vol.at(idx[0], idx[1], idx[2]));
      bad += img.pixel(u, r) != want;
    }
  return bad;
}

}  // namespace

class SliceDisplayTests : public QObject {
  Q_OBJECT

 private slots:
  // Fails on every Qt warning but the offscreen platform's notes that it cannot raise a popup
  // menu or grab the keyboard for it (nor propagate size hints): the test platform's limits.
  void init() {
    QTest::failOnWarning(QRegularExpression(
        "^(?!This plugin does not support (propagateSizeHints|raise|grabbing the keyboard)).*"));
  }

  void aSliceShowsTheTransferFunctionsColoursAndFollowsItsEdits() {
    MainWindow w;
    QVERIFY(showSlices(w));
    SliceView* z = w.sliceView(2);
    QCOMPARE(z->colors(), SliceView::Colors::Gray);
    const double width = z->windowWidth();
    QVERIFY(chooseInSliceMenu(z, "Transfer Function Colours"));
    QCOMPARE(z->colors(), SliceView::Colors::TransferFunction);
    QCOMPARE(w.sliceView(0)->colors(), SliceView::Colors::Gray);  // that view alone
    QCOMPARE(z->image().format(), QImage::Format_RGB32);
    QCOMPARE(colorMismatches(w, z, w.session().frame.tf), 0);
    // And the view draws it: the pixel at a voxel's centre.
    const Dims& d = w.volume()->dims();
    VoxelIndex v = z->cursorPoint();
    v[0] = d[0] / 5, v[1] = d[1] / 3;
    const QImage shown = z->grab().toImage();
    QCOMPARE(shown.pixel(z->voxelRect(v).center().toPoint()),
             QRgb(transferFunctionPixel(w.session().frame.tf, w.volume()->at(v[0], v[1], v[2]))));
    // A right click is a menu, not a window/level change.
    QCOMPARE(z->windowWidth(), width);
    // Dragging a colour stop of the editor recolours the slice while the drag goes on.
    widgets::TransferFunctionEditor* ed = w.tfEditor();
    const TransferFunction before = w.session().frame.tf;
    const QImage image = z->image();
    const ColorPoint& stop = before.color[2];
    const QPoint from(int(ed->toWidget(stop.value, 0).x()), ed->colorBarArea().center().y());
    QTest::mousePress(ed, Qt::LeftButton, Qt::NoModifier, from);
    for (int i = 1; i <= 5; ++i) QTest::mouseMove(ed, from + QPoint(8 * i, 0));
    QVERIFY(!(w.session().frame.tf == before));
    QVERIFY(z->image() != image);
    QCOMPARE(colorMismatches(w, z, w.session().frame.tf), 0);
    QTest::mouseRelease(ed, Qt::LeftButton, Qt::NoModifier, from + QPoint(40, 0));
    QCOMPARE(colorMismatches(w, z, w.session().frame.tf), 0);
    // The View menu's entry colours every slice, and off again greys them.
    QAction* all = test::menuAction(w, "View", "Slices in Transfer Function Colours");
    QVERIFY(all && all->isCheckable() && !all->isChecked());
    all->trigger();
    for (int a = 0; a < 3; ++a) {
      QCOMPARE(w.sliceView(a)->colors(), SliceView::Colors::TransferFunction);
      QCOMPARE(colorMismatches(w, w.sliceView(a), w.session().frame.tf), 0);
    }
    all->trigger();
    for (int a = 0; a < 3; ++a) QCOMPARE(w.sliceView(a)->colors(), SliceView::Colors::Gray);
    QCOMPARE(z->image().format(), QImage::Format_Grayscale8);
    // One view back in colours from its menu: the View entry is unchecked (not all are).
    QVERIFY(chooseInSliceMenu(w.sliceView(1), "Transfer Function Colours"));
    QVERIFY(!all->isChecked());
    QVERIFY(chooseInSliceMenu(w.sliceView(1), "Grey (Window/Level)"));
    QCOMPARE(w.sliceView(1)->colors(), SliceView::Colors::Gray);
  }

  void anySliceCanBeTheLargeOne() {
    MainWindow w;
    QVERIFY(showSlices(w));
    w.orbit(25, 10);
    const Camera camera = w.session().frame.camera;
    const TransferFunction tf = w.session().frame.tf;
    const auto largest = [&w] {
      int best = 0;
      for (int a = 1; a < 3; ++a)
        if (w.sliceView(a)->width() > w.sliceView(best)->width()) best = a;
      return best;
    };
    for (int a : {0, 1, 2}) {
      QAction* choice = subAction(w, "Large Slice", QStringLiteral("%1 Slice").arg(QChar('X' + a)));
      QVERIFY(choice);
      choice->trigger();
      QApplication::processEvents();
      QCOMPARE(w.viewLayout(), MainWindow::ViewLayout::OneSliceLarge);
      QCOMPARE(w.largeSliceAxis(), a);
      QVERIFY(choice->isChecked());
      QCOMPARE(largest(), a);
      QVERIFY(w.sliceView(a)->width() > w.view()->width());
      for (int b = 0; b < 3; ++b) QVERIFY(w.sliceView(b)->isVisible());
      QVERIFY(w.session().frame.camera == camera);
      QVERIFY(w.session().frame.tf == tf);
    }
    // A slice's menu makes it the large one.
    QVERIFY(chooseInSliceMenu(w.sliceView(1), "Show This Slice Large"));
    QApplication::processEvents();
    QCOMPARE(w.largeSliceAxis(), 1);
    QCOMPARE(largest(), 1);
    QVERIFY(w.session().frame.camera == camera);
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
  }

  void theSlicePlanesAreOutlinedInThe3DViewAndFollowTheSlicesAndTheCamera() {
    MainWindow w;
    QVERIFY(showSample(w, 1000, 760));
    QVERIFY(w.annotations()->planes().empty());  // the 3D view alone: no slices to outline
    test::menuAction(w, "View", "3D and Slices")->trigger();
    QApplication::processEvents();
    QCOMPARE(w.slicePlanes(), MainWindow::SlicePlanes::Outlines);
    const auto& planes = w.annotations()->planes();
    QCOMPARE(planes.size(), std::size_t(3));
    const Volume& vol = *w.volume();
    const auto planeAt = [&vol](int axis, std::int64_t k) {
      return vol.origin()[axis] + double(k) * vol.spacing()[axis];
    };
    for (int a = 0; a < 3; ++a) {
      QCOMPARE(planes[std::size_t(a)].color, widgets::axisColor(a));
      for (const glm::dvec3& c : planes[std::size_t(a)].corners)
        QCOMPARE(c[a], planeAt(a, w.cursorPoint()[std::size_t(a)]));
    }
    // The corners span the volume's box.
    const auto& zc = planes[2].corners;
    QCOMPARE(glm::dvec2(zc[0]), glm::dvec2(vol.boxMin()));
    QCOMPARE(glm::dvec2(zc[2]), glm::dvec2(vol.boxMax()));
    // Drawn in the 3D view: the middle of the z outline's first edge has its colour.
    const auto edgeMiddle = [&w] {
      const auto& c = w.annotations()->planes()[2].corners;
      return *w.annotations()->widgetPoint(0.5 * (c[0] + c[1]));
    };
    const QImage shown = w.view()->grab().toImage();
    const QColor blue = widgets::axisColor(2);
    int best = 255;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy) {
        const QRgb p = shown.pixel(edgeMiddle().toPoint() + QPoint(dx, dy));
        best = std::min(
            best, std::max({std::abs(qRed(p) - blue.red()), std::abs(qGreen(p) - blue.green()),
                            std::abs(qBlue(p) - blue.blue())}));
      }
    QVERIFY2(best <= 40, qPrintable(QString::number(best)));
    // A wheel step on the z slice moves its outline by one spacing.
    SliceView* z = w.sliceView(2);
    const std::int64_t k = z->sliceIndex();
    test::wheel(z, z->rect().center(), 120);
    QCOMPARE(w.annotations()->planes()[2].corners[0].z, planeAt(2, k + 1));
    // A click on the x slice moves the crosshair: the outlines of y and z follow.
    SliceView* x = w.sliceView(0);
    VoxelIndex target = w.cursorPoint();
    target[1] = 3, target[2] = vol.dims()[2] - 4;
    QTest::mouseClick(x, Qt::LeftButton, Qt::NoModifier, x->voxelRect(target).center().toPoint());
    QCOMPARE(w.annotations()->planes()[1].corners[0].y, planeAt(1, 3));
    QCOMPARE(w.annotations()->planes()[2].corners[0].z, planeAt(2, vol.dims()[2] - 4));
    // The camera turns: the outline is drawn where the new camera projects it.
    const QPointF before = edgeMiddle();
    test::drag(w.view(), Qt::LeftButton, Qt::NoModifier, w.view()->rect().center(),
               w.view()->rect().center() + QPoint(50, 20));
    const FrameParams f = w.currentFrame();
    const auto& c = w.annotations()->planes()[2].corners;
    double px = 0, py = 0;
    QVERIFY(projectPoint(f.camera, cameraFrame(f.camera), 0.5 * (c[0] + c[1]), f.width, f.height,
                         &px, &py));
    QVERIFY((edgeMiddle() - before).manhattanLength() > 1);
    QVERIFY(std::abs(edgeMiddle().x() - (px + 0.5) * w.view()->width() / f.width) < 1e-6);
    // Off in the View menu, and back.
    QAction* off = subAction(w, "Slice Planes in 3D", "Off");
    QVERIFY(off);
    off->trigger();
    QCOMPARE(w.slicePlanes(), MainWindow::SlicePlanes::Off);
    QVERIFY(w.annotations()->planes().empty());
    subAction(w, "Slice Planes in 3D", "Outlines")->trigger();
    QCOMPARE(w.annotations()->planes().size(), std::size_t(3));
    test::menuAction(w, "View", "3D Only")->trigger();
    QVERIFY(w.annotations()->planes().empty());
  }

  void aVolumeOfOneSliceOpensWithItsSliceViewLargeAndSaysWhy() {
    QSettings().remove("view");
    QTemporaryDir dir;
    for (const auto& [dims, axis] :
         {std::pair{Dims{24, 1, 20}, 1}, std::pair{Dims{24, 20, 1}, 2}}) {
      const QString path = dir.filePath(QString("flat%1.nrrd").arg(axis));
      writeNrrd(voxplore::test::makeVolume(dims, [](int i, int j, int k) { return i + j + k; }),
                path.toStdString());
      MainWindow w;
      QVERIFY(test::showWindow(w, 900, 640));
      QCOMPARE(w.viewLayout(), MainWindow::ViewLayout::ThreeD);
      test::openAndConverge(w, path);
      QCOMPARE(w.viewLayout(), MainWindow::ViewLayout::OneSliceLarge);
      QCOMPARE(w.largeSliceAxis(), axis);
      QTRY_VERIFY_WITH_TIMEOUT(w.view()->overlayWarning().contains("One slice thick"), 10000);
      // A volume of depth goes on in the layout the user has now, without the warning.
      test::openAndConverge(w, QString::fromStdString(kBuiltinSamplePath));
      QCOMPARE(w.viewLayout(), MainWindow::ViewLayout::OneSliceLarge);
      QTRY_VERIFY_WITH_TIMEOUT(!w.view()->overlayWarning().contains("One slice thick"), 10000);
      w.setWindowModified(false);
    }
    QSettings().remove("view");
  }

  void theLayoutAndSliceChoicesAreRememberedBetweenRuns() {
    QSettings().remove("view");
    QSettings().remove("window");
    {
      MainWindow w;
      QVERIFY(showSlices(w));
      subAction(w, "Large Slice", "Y Slice")->trigger();
      subAction(w, "Slice Planes in 3D", "Off")->trigger();
      QVERIFY(chooseInSliceMenu(w.sliceView(0), "Transfer Function Colours"));
      QVERIFY(w.close());
    }
    MainWindow w;
    w.setQuietErrors(true);
    w.restoreLayout();
    QCOMPARE(w.viewLayout(), MainWindow::ViewLayout::OneSliceLarge);
    QCOMPARE(w.largeSliceAxis(), 1);
    QVERIFY(subAction(w, "Large Slice", "Y Slice")->isChecked());
    QCOMPARE(w.slicePlanes(), MainWindow::SlicePlanes::Off);
    QVERIFY(subAction(w, "Slice Planes in 3D", "Off")->isChecked());
    QCOMPARE(w.sliceView(0)->colors(), SliceView::Colors::TransferFunction);
    QCOMPARE(w.sliceView(1)->colors(), SliceView::Colors::Gray);
    // A window that restores nothing starts with the defaults.
    QSettings().remove("view");
    MainWindow fresh;
    fresh.restoreLayout();
    QCOMPARE(fresh.viewLayout(), MainWindow::ViewLayout::ThreeD);
    QCOMPARE(fresh.largeSliceAxis(), 2);
    QCOMPARE(fresh.slicePlanes(), MainWindow::SlicePlanes::Outlines);
    QSettings().remove("window");
  }
};

std::unique_ptr<QObject> voxplore::test::makeSliceDisplayTests() {
  return std::make_unique<SliceDisplayTests>();
}

#include "gui_slice_display_test.moc"
