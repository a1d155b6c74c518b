// The slice views of the real window, driven with real mouse and wheel events: the View menu's
// layouts (the 3D view and its camera and transfer function kept), the wheel stepping a slice,
// a click moving the shared crosshair, the slice image against the volume's voxels, the
// window/level drag, and the voxel under the cursor in the status bar.
#include <QStatusBar>
#include <algorithm>
#include <cmath>

#include "cursor_probe.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "ruler_panel.h"
#include "slice_view.h"

using namespace voxplore;
using test::showSample;
using test::showSlices;
using voxplore::app::MainWindow;
using widgets::SliceView;
using widgets::VoxelIndex;

namespace {

/// A voxel of the slice at fractions (fu, fv) of its in-plane axes.
VoxelIndex voxelOf(const MainWindow& w, int axis, double fu, double fv) {
  const Dims& d = w.volume()->dims();
  VoxelIndex v = w.cursorPoint();
  const int ua = axis == 0 ? 1 : 0, va = axis == 2 ? 1 : 2;
  v[std::size_t(ua)] = std::int64_t(fu * double(d[std::size_t(ua)] - 1));
  v[std::size_t(va)] = std::int64_t(fv * double(d[std::size_t(va)] - 1));
  return v;
}

/// The default window/level's grey of voxel v.
int defaultGray(const Volume& vol, const VoxelIndex& v) {
  const double lo = vol.minValue(), hi = vol.maxValue();
  return widgets::windowLevelGray(vol.at(v[0], v[1], v[2]), hi - lo, 0.5 * (lo + hi));
}

}  // namespace

class SliceTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void theLayoutsShowTheSlicesAndKeepThe3DView() {
    MainWindow w;
    QVERIFY(showSample(w, 1000, 760));
    QCOMPARE(w.viewLayout(), MainWindow::ViewLayout::ThreeD);
    for (int a = 0; a < 3; ++a) QVERIFY(!w.sliceView(a)->isVisible());
    // The point starts at the volume's centre.
    const Dims& d = w.volume()->dims();
    QCOMPARE(w.cursorPoint(), (VoxelIndex{d[0] / 2, d[1] / 2, d[2] / 2}));
    widgets::RenderView* view = w.view();
    w.orbit(30, 10);
    const Camera camera = w.session().frame.camera;
    const TransferFunction tf = w.session().frame.tf;
    const QSize before = view->size();
    QAction* slices = test::menuAction(w, "View", "3D and Slices");
    QVERIFY(slices);
    slices->trigger();
    QCOMPARE(w.viewLayout(), MainWindow::ViewLayout::ThreeDAndSlices);
    QApplication::processEvents();
    QCOMPARE(w.view(), view);
    QVERIFY(view->isVisible());
    QVERIFY(view->width() < before.width() && view->height() < before.height());
    for (int a = 0; a < 3; ++a) {
      QVERIFY(w.sliceView(a)->isVisible());
      QCOMPARE(w.sliceView(a)->sliceIndex(), d[std::size_t(a)] / 2);
      QVERIFY(!w.sliceView(a)->image().isNull());
    }
    QCOMPARE(w.findChildren<SliceView*>().size(), 3);
    QVERIFY(w.session().frame.camera == camera);
    QVERIFY(w.session().frame.tf == tf);
    // The 3D view renders again at its new size and converges.
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
    QCOMPARE(w.currentFrame().width, view->frameSize().width());
    QAction* large = test::menuAction(w, "View", "One Slice Large");
    QVERIFY(large);
    large->trigger();
    QApplication::processEvents();
    QVERIFY(w.sliceView(2)->width() > view->width());
    QVERIFY(w.session().frame.camera == camera);
    // Another axis large (View > Large Slice), and a ruler: both layouts keep camera, TF and
    // rulers.
    QAction* largeMenu = test::menuAction(w, "View", "Large Slice");
    QVERIFY(largeMenu && largeMenu->menu());
    QAction* xLarge = largeMenu->menu()->actions().value(0);
    QVERIFY(xLarge && xLarge->text().remove('&') == "X Slice");
    xLarge->trigger();
    QApplication::processEvents();
    QVERIFY(w.sliceView(0)->width() > view->width());
    QVERIFY(w.sliceView(0)->width() > w.sliceView(2)->width());
    QCOMPARE(w.view(), view);
    QVERIFY(w.session().frame.camera == camera);
    QVERIFY(w.session().frame.tf == tf);
    w.measureAction()->trigger();
    SliceView* xs = w.sliceView(0);
    QTest::mouseClick(xs, Qt::LeftButton, Qt::NoModifier, xs->rect().center());
    QTest::mouseClick(xs, Qt::LeftButton, Qt::NoModifier, xs->rect().center() + QPoint(30, 20));
    w.measureAction()->trigger();
    QCOMPARE(w.session().rulers.size(), std::size_t(1));
    const std::vector<Ruler> rulers = w.session().rulers;
    test::menuAction(w, "View", "3D Only")->trigger();
    QApplication::processEvents();
    for (int a = 0; a < 3; ++a) QVERIFY(!w.sliceView(a)->isVisible());
    QVERIFY(view->isVisible());
    QVERIFY(w.session().frame.camera == camera);
    QVERIFY(w.session().frame.tf == tf);
    QCOMPARE(w.session().rulers, rulers);
    QCOMPARE(w.rulerPanel()->entries().size(), 1);
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
  }

  void theWheelStepsTheSliceByOne() {
    MainWindow w;
    QVERIFY(showSlices(w));
    SliceView* z = w.sliceView(2);
    const std::int64_t k = z->sliceIndex();
    const QPoint at = z->rect().center();
    test::wheel(z, at, 120);
    QCOMPARE(z->sliceIndex(), k + 1);
    QCOMPARE(w.cursorPoint()[2], k + 1);
    QVERIFY2(z->label().contains(QString::number(k + 1)), qPrintable(z->label()));
    test::wheel(z, at, -120);
    test::wheel(z, at, -120);
    QCOMPARE(z->sliceIndex(), k - 1);
    // The other slices stay where they are.
    QCOMPARE(w.sliceView(0)->sliceIndex(), w.volume()->dims()[0] / 2);
    // Page Up and Page Down step it too, once the view has the focus.
    QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, at);
    QTRY_VERIFY(z->hasFocus());
    QTest::keyClick(z, Qt::Key_PageUp);
    QCOMPARE(z->sliceIndex(), k);
    QTest::keyClick(z, Qt::Key_PageDown);
    QCOMPARE(z->sliceIndex(), k - 1);
  }

  void bilinearSmoothsTheDrawingOnly() {
    MainWindow w;
    QVERIFY(showSlices(w));
    test::menuAction(w, "View", "One Slice Large")->trigger();  // larger voxels
    QApplication::processEvents();
    SliceView* z = w.sliceView(2);
    const QImage image = z->image();
    const QImage nearest = z->grab().toImage();
    QAction* bilinear = test::menuAction(w, "View", "Bilinear Slices");
    QVERIFY(bilinear);
    bilinear->trigger();
    QCOMPARE(z->filter(), SliceView::Filter::Bilinear);
    QCOMPARE(z->image(), image);
    const QImage smooth = z->grab().toImage();
    QVERIFY(smooth != nearest);
    // Along a row of pixels the nearest drawing changes only from one voxel to the next; the
    // bilinear one changes within voxels too.
    const QRect r = z->voxelRect(voxelOf(w, 2, 0.0, 0.4)).toAlignedRect();
    const int y = r.center().y(), voxels = int(w.volume()->dims()[0]);
    int nearestSteps = 0, smoothSteps = 0;
    for (int x = r.left() + 1; x < z->width() - r.left() - 1; ++x) {
      if (x == z->voxelRect(w.cursorPoint()).center().toPoint().x()) continue;  // the crosshair
      nearestSteps += qRed(nearest.pixel(x, y)) != qRed(nearest.pixel(x - 1, y));
      smoothSteps += qRed(smooth.pixel(x, y)) != qRed(smooth.pixel(x - 1, y));
    }
    QVERIFY2(nearestSteps <= voxels + 2, qPrintable(QString::number(nearestSteps)));
    QVERIFY2(smoothSteps > nearestSteps, qPrintable(QString::number(smoothSteps)));
    bilinear->trigger();
    QCOMPARE(z->filter(), SliceView::Filter::Nearest);
  }

  void aClickMovesTheCrosshair() {
    MainWindow w;
    QVERIFY(showSlices(w));
    SliceView* z = w.sliceView(2);
    const std::int64_t k = z->sliceIndex();
    const VoxelIndex target = voxelOf(w, 2, 0.25, 0.8);
    const QPoint at = z->voxelRect(target).center().toPoint();
    QCOMPARE(z->voxelAt(at), std::optional<VoxelIndex>(target));
    QTest::mouseClick(z, Qt::LeftButton, Qt::NoModifier, at);
    QCOMPARE(w.cursorPoint(), target);
    QCOMPARE(w.sliceView(0)->sliceIndex(), target[0]);
    QCOMPARE(w.sliceView(1)->sliceIndex(), target[1]);
    QCOMPARE(z->sliceIndex(), k);
    QCOMPARE(w.sliceView(0)->cursorPoint(), target);
  }

  void theSliceShowsTheVoxelsThroughTheDefaultWindow() {
    MainWindow w;
    QVERIFY(showSlices(w));
    const Volume& vol = *w.volume();
    for (int a = 0; a < 3; ++a) {
      SliceView* s = w.sliceView(a);
      QCOMPARE(s->windowWidth(), vol.maxValue() - vol.minValue());
      QCOMPARE(s->filter(), SliceView::Filter::Nearest);
      // Every pixel of the image is its voxel's grey.
      const QImage& img = s->image();
      QCOMPARE(img.format(), QImage::Format_Grayscale8);
      int mismatches = 0;
      for (int r = 0; r < img.height(); ++r)
        for (int u = 0; u < img.width(); ++u) {
          VoxelIndex idx = s->cursorPoint();
          idx[std::size_t(a == 0 ? 1 : 0)] = u;
          idx[std::size_t(a == 2 ? 1 : 2)] = img.height() - 1 - r;
          if (img.constScanLine(r)[u] != defaultGray(vol, idx)) ++mismatches;
        }
      QCOMPARE(mismatches, 0);
      // And what the view draws: the pixel at a voxel's centre, away from the crosshair.
      const QImage shown = s->grab().toImage();
      int checked = 0;
      for (double f : {0.1, 0.3, 0.7, 0.9}) {
        const VoxelIndex v = voxelOf(w, a, f, 1.0 - f);
        const QPoint at = s->voxelRect(v).center().toPoint();
        QCOMPARE(s->voxelAt(at), std::optional<VoxelIndex>(v));
        QCOMPARE(qRed(shown.pixel(at)), defaultGray(vol, v));
        ++checked;
      }
      QCOMPARE(checked, 4);
    }
  }

  void aRightDragChangesTheWindowAndLevel() {
    MainWindow w;
    QVERIFY(showSlices(w));
    SliceView* z = w.sliceView(2);
    const double width = z->windowWidth(), level = z->windowLevel();
    const QImage before = z->image();
    const QPoint from = z->rect().center();
    test::drag(z, Qt::RightButton, Qt::NoModifier, from, from + QPoint(-40, 30));
    QVERIFY(z->windowWidth() < width);  // left narrows the window
    QVERIFY(z->windowLevel() < level);  // down lowers the level
    QVERIFY(z->image() != before);
    // The crosshair did not move, and the other views keep their own window.
    QCOMPARE(w.cursorPoint()[0], w.volume()->dims()[0] / 2);
    QCOMPARE(w.sliceView(0)->windowWidth(), width);
  }

  void hoveringASliceShowsItsVoxelInTheStatusBar() {
    MainWindow w;
    QVERIFY(showSlices(w));
    SliceView* y = w.sliceView(1);
    const Volume& vol = *w.volume();
    const VoxelIndex v = voxelOf(w, 1, 0.3, 0.6);
    QTest::mouseMove(y, y->voxelRect(v).center().toPoint());
    Probe p;
    p.hit = p.hasValue = true;
    p.index = glm::dvec3(double(v[0]), double(v[1]), double(v[2]));
    p.world = vol.origin() + p.index * vol.spacing();
    p.value = vol.at(v[0], v[1], v[2]);
    const QString expected = app::probeText(p, w.view()->worldUnit());
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), expected, 5000);
    QVERIFY2(expected.contains(QString("voxel [%1, %2, %3]").arg(v[0]).arg(v[1]).arg(v[2])),
             qPrintable(expected));
    QVERIFY2(expected.contains(QString::number(p.value, 'g', 5)), qPrintable(expected));
    QTest::mouseMove(w.statusBar(), w.statusBar()->rect().center());
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), QString(), 5000);
  }

  void aSliceAcrossTheFastestOrSlowestAxisHoldsItsVoxels() {
    // 512 x 512 slices across x (the fastest axis) and z (the slowest); their speed is the
    // benchmark's to measure, not a test's.
    for (const Dims& dims : {Dims{512, 512, 4}, Dims{4, 512, 512}}) {
      Volume vol(dims, VoxelType::Int16);
      std::int16_t* p = vol.as<std::int16_t>();
      for (std::int64_t i = 0; i < vol.voxelCount(); ++i) p[i] = std::int16_t(i * 7919 % 4001);
      vol.finalize();
      const int axis = dims[0] == 4 ? 0 : 2;
      const QImage img = widgets::sliceImage(vol, axis, 2, 4000, 2000);
      QCOMPARE(img.size(), QSize(512, 512));
      // Pixel (u, row) shows voxel (u, 511 - row) of the plane (the second axis points up).
      for (int u : {0, 17, 300, 511})
        for (int row : {0, 99, 511}) {
          const std::int64_t a = u, b = 511 - row;
          const double v = axis == 2 ? vol.at(a, b, 2) : vol.at(2, a, b);
          QCOMPARE(qGray(img.pixel(u, row)), int(widgets::windowLevelGray(v, 4000, 2000)));
        }
    }
  }
};

std::unique_ptr<QObject> voxplore::test::makeSliceTests() {
  return std::make_unique<SliceTests>();
}

#include "gui_slice_test.moc"
