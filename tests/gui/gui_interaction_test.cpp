// The render view driven as a user drives it: mouse drags, wheel steps and keys sent as events
// to the real window, including storms of them while frames render.
#include <QAction>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "gui_test_util.h"
#include "gui_tests.h"

using namespace voxplore;
using test::converged;
using test::freshImage;
using voxplore::app::MainWindow;

namespace {

/// The camera's azimuth about world z, in degrees.
double azimuth(const Camera& c) {
  const glm::dvec3 v = c.eye - c.center;
  return glm::degrees(std::atan2(v.y, v.x));
}

double distance(const Camera& c) {
  return glm::length(c.eye - c.center);
}

}  // namespace

class InteractionTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void mouseWheelAndKeysMoveTheCamera() {
    MainWindow w;
    QVERIFY(test::showSample(w, 800, 600));
    widgets::RenderView* view = w.view();
    const QPoint c = view->rect().center();
    const Camera start = w.session().frame.camera;
    // A left drag 50 pixels to the right orbits 20 degrees about z (0.4 degrees a pixel, the
    // scene turning with the mouse); the distance and focal point stay.
    test::drag(view, Qt::LeftButton, Qt::NoModifier, c, c + QPoint(50, 0));
    Camera now = w.session().frame.camera;
    double turned = azimuth(now) - azimuth(start);
    turned -= 360.0 * std::round(turned / 360.0);
    QVERIFY2(std::abs(turned + 20.0) < 1e-6, qPrintable(QString::number(turned)));
    QVERIFY(std::abs(distance(now) - distance(start)) < 1e-9 * distance(start));
    QCOMPARE(now.center, start.center);
    QVERIFY(w.isWindowModified());
    // A vertical drag changes the elevation, not the azimuth.
    const double az = azimuth(now);
    test::drag(view, Qt::LeftButton, Qt::NoModifier, c, c + QPoint(0, 30));
    now = w.session().frame.camera;
    QVERIFY(std::abs(azimuth(now) - az) < 1e-6);
    QVERIFY(std::abs((now.eye - now.center).z - (start.eye - start.center).z) > 1e-3);
    // Shift + left drag and middle drag pan: eye and centre move together, in the view plane.
    for (const auto& [button, modifiers] :
         {std::pair{Qt::LeftButton, Qt::KeyboardModifiers(Qt::ShiftModifier)},
          std::pair{Qt::MiddleButton, Qt::KeyboardModifiers()}}) {
      const Camera before = w.session().frame.camera;
      test::drag(view, button, modifiers, c, c + QPoint(40, -30));
      const Camera after = w.session().frame.camera;
      const glm::dvec3 moved = after.center - before.center;
      QVERIFY(glm::length(moved) > 1e-3);
      QVERIFY(glm::length((after.eye - after.center) - (before.eye - before.center)) < 1e-9);
      const glm::dvec3 forward = glm::normalize(before.center - before.eye);
      QVERIFY(std::abs(glm::dot(moved, forward)) < 1e-9 * glm::length(moved) + 1e-12);
    }
    // The wheel zooms: one notch away from the user moves 10% closer, one back returns.
    const double d0 = distance(w.session().frame.camera);
    test::wheel(view, c, 120);
    QVERIFY(std::abs(distance(w.session().frame.camera) - 0.9 * d0) < 1e-9 * d0);
    test::wheel(view, c, -120);
    QVERIFY(std::abs(distance(w.session().frame.camera) - d0) < 1e-9 * d0);
    // R restores the camera the volume opened with.
    QTest::keyClick(view, Qt::Key_R);
    now = w.session().frame.camera;
    QVERIFY(glm::length(now.eye - start.eye) < 1e-9 * distance(start));
    QVERIFY(glm::length(now.center - start.center) < 1e-9 * distance(start));
    // O toggles the overlay, and the View menu's check mark follows.
    QAction* overlay = test::menuAction(w, "View", "Overlay");
    QVERIFY(overlay);
    QVERIFY(view->overlayVisible() && overlay->isChecked());
    QTest::keyClick(view, Qt::Key_O);
    QVERIFY(!view->overlayVisible());
    QVERIFY(!overlay->isChecked());
    overlay->trigger();
    QVERIFY(view->overlayVisible());
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(view->frameImage(), freshImage(w));
  }

  // Every tile the view shows must belong to the newest frame the window started when it is
  // shown. Tiles of a frame that a newer input superseded are still queued to the UI thread
  // (posted before start() returned) and must be dropped; a view that drew them would fail
  // here (checked by deleting RenderView's drop of other generations: this test then fails).
  void eventStormNeverShowsAStaleTileAndEndsFresh() {
    MainWindow w;
    QVERIFY(test::showSample(w, 800, 600));
    widgets::RenderView* view = w.view();
    int shown = 0, stale = 0;
    std::uint64_t firstStale = 0, newestThen = 0;
    connect(view, &widgets::RenderView::tileShown, this, [&](std::uint64_t generation) {
      ++shown;
      if (generation != w.frameGeneration()) {
        if (!stale++) {
          firstStale = generation;
          newestThen = w.frameGeneration();
        }
      }
    });
    const std::uint64_t g0 = w.frameGeneration();
    const QPoint c = view->rect().center();
    // A drag of 300 moves with wheel steps between, letting tiles arrive now and then.
    QTest::mousePress(view, Qt::LeftButton, Qt::NoModifier, c);
    for (int i = 0; i < 300; ++i) {
      const int x = 3 * (i % 80) - 120, y = (i % 40 < 20) ? (i % 20) : 20 - (i % 20);
      QTest::mouseMove(view, c + QPoint(x, y));
      if (i % 10 == 5) test::wheel(view, c, (i / 10) % 2 ? 120 : -120);
      if (i % 3 == 0) QTest::qWait(1);
    }
    QTest::mouseRelease(view, Qt::LeftButton, Qt::NoModifier, c);
    // And a storm of wheel steps alone.
    for (int i = 0; i < 100; ++i) {
      test::wheel(view, c, i % 2 ? 120 : -120);
      if (i % 4 == 0) QTest::qWait(1);
    }
    QVERIFY(w.frameGeneration() > g0 + 300);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QVERIFY2(stale == 0, qPrintable(QString("%1 stale tiles shown, the first of generation %2 "
                                            "while %3 was the newest")
                                        .arg(stale)
                                        .arg(firstStale)
                                        .arg(newestThen)));
    QVERIFY(shown > 0);
    QCOMPARE(view->frameImage(), freshImage(w));
  }
};

std::unique_ptr<QObject> voxplore::test::makeInteractionTests() {
  return std::make_unique<InteractionTests>();
}

#include "gui_interaction_test.moc"
