// Opaque slices in the 3D view (View > Slice Planes in 3D > Opaque Slices,
// docs/rendering-model.md, section 12), driven with real events: the frame carries the slice
// views' slices, colours and window/levels, the image follows a slice step and a window/level
// drag, Off gives back the image without them bit for bit, and a saved session reopens with them.
#include <QMenu>
#include <QSignalSpy>
#include <QTemporaryDir>

#include "gui_test_util.h"
#include "gui_tests.h"
#include "slice_view.h"
#include "view_annotations.h"

using namespace voxplore;
using test::subAction;
using voxplore::app::MainWindow;
using widgets::SliceView;

namespace {

/// Chooses `text` in View > Slice Planes in 3D and waits for the image to converge.
bool choosePlanes(MainWindow& w, const QString& text) {
  QAction* a = subAction(w, "Slice Planes in 3D", text);
  if (!a) return false;
  a->trigger();
  return QTest::qWaitFor([&w] { return test::converged(w); }, 60000);
}

}  // namespace

class OpaqueSliceTests : public QObject {
  Q_OBJECT

 private slots:
  void opaqueSlicesAreDrawnIntoThe3DImageAndFollowTheSlices() {
    MainWindow w;
    QVERIFY(test::showSlices(w));
    QVERIFY(choosePlanes(w, "Off"));
    QVERIFY(w.currentFrame().slices.planes.empty());
    const QImage off = w.view()->frameImage();
    const bool modified = w.isWindowModified();

    QVERIFY(choosePlanes(w, "Opaque Slices"));
    QCOMPARE(w.slicePlanes(), MainWindow::SlicePlanes::Opaque);
    QVERIFY(subAction(w, "Slice Planes in 3D", "Opaque Slices")->isChecked());
    QVERIFY(w.annotations()->planes().empty());  // in the image, not outlined over it
    const OpaqueSlices slices = w.currentFrame().slices;
    QCOMPARE(slices.planes.size(), std::size_t(3));
    for (int a = 0; a < 3; ++a) {
      const OpaqueSlice& p = slices.planes[std::size_t(a)];
      QCOMPARE(p.axis, a);
      QCOMPARE(p.index, double(w.cursorPoint()[std::size_t(a)]));
      QCOMPARE(p.coloring, SliceColoring::Gray);
      QCOMPARE(p.window, w.sliceView(a)->windowWidth());
      QCOMPARE(p.level, w.sliceView(a)->windowLevel());
    }
    const QImage opaque = w.view()->frameImage();
    QVERIFY(opaque != off);
    QCOMPARE(opaque, test::freshImage(w));
    QCOMPARE(w.isWindowModified(), modified);

    // A wheel step on the z slice moves its plane: a new image, the one of the new frame.
    SliceView* z = w.sliceView(2);
    const std::int64_t k = z->sliceIndex();
    test::wheel(z, z->rect().center(), 120);
    QCOMPARE(w.currentFrame().slices.planes[2].index, double(k + 1));
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
    const QImage stepped = w.view()->frameImage();
    QVERIFY(stepped != opaque);
    QCOMPARE(stepped, test::freshImage(w));

    // A right drag on the z slice changes its window/level, and the 3D view's slice with it.
    const QPoint from = z->rect().center();
    test::drag(z, Qt::RightButton, Qt::NoModifier, from, from + QPoint(-40, 30));
    QCOMPARE(w.currentFrame().slices.planes[2].window, z->windowWidth());
    QVERIFY(w.currentFrame().slices.planes[2].window != slices.planes[2].window);
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
    QVERIFY(w.view()->frameImage() != stepped);
    QCOMPARE(w.view()->frameImage(), test::freshImage(w));

    // Outlines and Off: no slices in the frame, the image without them bit for bit.
    QVERIFY(choosePlanes(w, "Outlines"));
    QVERIFY(w.currentFrame().slices.planes.empty());
    QCOMPARE(w.annotations()->planes().size(), std::size_t(3));
    QCOMPARE(w.view()->frameImage(), off);
    QVERIFY(choosePlanes(w, "Off"));
    QCOMPARE(w.view()->frameImage(), off);
    // The 3D view alone shows no slices either.
    QVERIFY(choosePlanes(w, "Opaque Slices"));
    test::menuAction(w, "View", "3D Only")->trigger();
    QVERIFY(w.currentFrame().slices.planes.empty());
    QVERIFY(choosePlanes(w, "Off"));
  }

  void aSessionKeepsItsOpaqueSlices() {
    QTemporaryDir dir;
    const QString path = dir.filePath("slices.voxplore");
    OpaqueSlices saved;
    {
      MainWindow w;
      QVERIFY(test::showSlices(w));
      QVERIFY(choosePlanes(w, "Opaque Slices"));
      test::wheel(w.sliceView(0), w.sliceView(0)->rect().center(), -120);
      w.setSliceColors(1, SliceView::Colors::TransferFunction);
      QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
      saved = w.currentFrame().slices;
      QCOMPARE(saved.planes.size(), std::size_t(3));
      QCOMPARE(saved.planes[1].coloring, SliceColoring::TransferFunction);
      QVERIFY(w.saveSessionTo(path));
      QCOMPARE(loadSession(path.toStdString()).frame.slices, saved);
      QVERIFY(choosePlanes(w, "Off"));
    }
    MainWindow w;
    QVERIFY(test::showWindow(w, 1000, 760));
    QSignalSpy opened(&w, &MainWindow::sessionOpened);
    w.openPath(path);
    QTRY_VERIFY_WITH_TIMEOUT(opened.count() == 1, 60000);
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
    QCOMPARE(w.slicePlanes(), MainWindow::SlicePlanes::Opaque);
    QVERIFY(w.viewLayout() != MainWindow::ViewLayout::ThreeD);
    QCOMPARE(w.currentFrame().slices, saved);
    QCOMPARE(w.view()->frameImage(), test::freshImage(w));
    // Opening it is no edit; moving a slice that the frame shows is one, to be saved.
    QVERIFY(!w.isWindowModified());
    // So is a window/level drag on a grey slice the frame shows.
    SliceView* x = w.sliceView(0);
    QCOMPARE(x->colors(), SliceView::Colors::Gray);
    const QPoint from = x->rect().center();
    test::drag(x, Qt::RightButton, Qt::NoModifier, from, from + QPoint(30, -20));
    QVERIFY(!(w.currentFrame().slices == saved));
    QVERIFY(w.isWindowModified());
    QVERIFY(w.saveSessionTo(path));
    QVERIFY(!w.isWindowModified());
    test::wheel(w.sliceView(2), w.sliceView(2)->rect().center(), -120);
    QVERIFY(w.isWindowModified());
    QVERIFY(w.saveSessionTo(path));
    QVERIFY(!(loadSession(path.toStdString()).frame.slices == saved));
    QVERIFY(choosePlanes(w, "Outlines"));  // (the choice the other tests start from)
  }
};

std::unique_ptr<QObject> voxplore::test::makeOpaqueSliceTests() {
  return std::make_unique<OpaqueSliceTests>();
}

#include "gui_opaque_slices_test.moc"
