// The view aids of the real window, driven with real mouse and key events: the value under the
// cursor in the status bar (probePixel's for the hovered pixel), the standard axis views and
// fit, and the colour legend (its setting, its drawing, its place in exported screenshots).
#include <QComboBox>
#include <QDockWidget>
#include <QFile>
#include <QSettings>
#include <QStatusBar>
#include <QTemporaryDir>
#include <cmath>
#include <glm/geometric.hpp>

#include "animation_export.h"
#include "camera_control.h"
#include "cursor_probe.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "io/image_io.h"
#include "io/nrrd.h"
#include "settings_panel.h"
#include "slice_view.h"
#include "turntable.h"

using namespace voxplore;
using test::converged;
using test::showSample;
using test::showWindow;
using voxplore::app::MainWindow;

namespace {

/// The frame pixel the window probes for widget position `at` (the view scales the frame).
QPoint framePixel(const MainWindow& w, QPoint at) {
  const FrameParams f = w.currentFrame();
  return QPoint(int(std::floor(double(at.x()) * f.width / w.view()->width())),
                int(std::floor(double(at.y()) * f.height / w.view()->height())));
}

/// What the status bar should show with the mouse at `at` in the view.
QString expectedProbe(const MainWindow& w, QPoint at, Probe* probe = nullptr) {
  const QPoint px = framePixel(w, at);
  const Probe p = probePixel(*w.volume(), w.currentFrame(), px.x(), px.y());
  if (probe) *probe = p;
  return app::probeText(p, w.view()->worldUnit());
}

/// The window active, as it is under the user's keys (window shortcuts need it).
bool activate(MainWindow& w) {
  w.activateWindow();
  return QTest::qWaitForWindowActive(&w);
}

QAction* actionNamed(const MainWindow& w, const QString& text) {
  for (QAction* a : w.findChildren<QAction*>())
    if (a->text().remove('&') == text) return a;
  return nullptr;
}

glm::dvec3 forwardOf(const MainWindow& w) {
  return cameraFrame(w.session().frame.camera).forward;
}

bool near(glm::dvec3 a, glm::dvec3 b, double eps = 1e-9) {
  return glm::length(a - b) < eps * (1 + glm::length(b));
}

Image exportShot(MainWindow& w, const QString& path, bool legend) {
  QSignalSpy done(&w, &MainWindow::exportFinished);
  w.exportScreenshot(path, 400, 300, false, legend);
  [&] { QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 60000); }();
  if (done.isEmpty() || !done.at(0).at(0).toBool()) return {};
  return readImage(path.toStdString());
}

}  // namespace

class ViewTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void theStatusBarShowsTheValueUnderTheCursor() {
    MainWindow w;
    QVERIFY(showSample(w, 800, 600));
    QCOMPARE(w.probeMessage(), QString());
    const QPoint centre = w.view()->rect().center();
    QTest::mouseMove(w.view(), centre);
    Probe p;
    const QString expected = expectedProbe(w, centre, &p);
    QVERIFY(p.hit && p.hasValue);
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), expected, 10000);
    QVERIFY2(expected.contains(QString::number(p.value, 'g', 5)), qPrintable(expected));
    // Many moves in a row: the last position wins, and no more probes run than were asked.
    const int before = w.cursorProbe()->started();
    for (int i = 1; i <= 20; ++i) QTest::mouseMove(w.view(), centre + QPoint(3 * i, i));
    const QPoint last = centre + QPoint(60, 20);
    QTRY_VERIFY_WITH_TIMEOUT(!w.cursorProbe()->busy(), 10000);
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), expectedProbe(w, last), 10000);
    QVERIFY(w.cursorProbe()->started() - before <= 20);
    // Off the volume: nothing.
    const QPoint corner(3, w.view()->height() - 3);
    QTest::mouseMove(w.view(), corner);
    QVERIFY(!probePixel(*w.volume(), w.currentFrame(), framePixel(w, corner).x(),
                        framePixel(w, corner).y())
                 .hit);
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), QString("—"), 10000);
    // A new frame under a still cursor: the value of the new frame.
    QTest::mouseMove(w.view(), centre);
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), expected, 10000);
    QVERIFY(activate(w));
    QTest::keyClick(w.view(), Qt::Key_3, Qt::ControlModifier);
    QCOMPARE(forwardOf(w), glm::dvec3(0, 1, 0));
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), expectedProbe(w, centre), 10000);
    // Leaving the view clears it.
    QTest::mouseMove(w.statusBar(), w.statusBar()->rect().center());
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), QString(), 10000);
    QTRY_VERIFY_WITH_TIMEOUT(!w.cursorProbe()->busy(), 10000);
  }

  void theAverageShowsItsMeanOnly() {
    MainWindow w;
    QVERIFY(showSample(w, 800, 600));
    auto* dock = w.findChild<QDockWidget*>("settingsDock");
    QVERIFY(dock);
    dock->raise();
    QComboBox* mode = w.settingsPanel()->modeBox();
    mode->setFocus();
    for (int i = 0; i < 4 && mode->currentText() != "Average"; ++i)
      QTest::keyClick(mode, Qt::Key_Down);
    QCOMPARE(w.currentFrame().mode, RenderMode::Average);
    const QPoint centre = w.view()->rect().center();
    QTest::mouseMove(w.view(), centre);
    Probe p;
    const QString expected = expectedProbe(w, centre, &p);
    QVERIFY(!p.hit && p.hasValue);
    QVERIFY2(expected.startsWith("mean "), qPrintable(expected));
    QTRY_COMPARE_WITH_TIMEOUT(w.probeMessage(), expected, 10000);
  }

  void axisViewsLookAlongTheirAxis() {
    MainWindow w;
    QVERIFY(showSample(w, 800, 600));
    const glm::dvec3 centre = 0.5 * (w.volume()->boxMin() + w.volume()->boxMax());
    const struct {
      Qt::Key key;
      glm::dvec3 forward;
      const char* name;
    } views[] = {{Qt::Key_1, {1, 0, 0}, "Look Along +X"}, {Qt::Key_2, {-1, 0, 0}, "Look Along -X"},
                 {Qt::Key_3, {0, 1, 0}, "Look Along +Y"}, {Qt::Key_4, {0, -1, 0}, "Look Along -Y"},
                 {Qt::Key_5, {0, 0, 1}, "Look Along +Z"}, {Qt::Key_6, {0, 0, -1}, "Look Along -Z"}};
    double distance = 0;
    QVERIFY(activate(w));
    for (const auto& v : views) {
      QVERIFY2(actionNamed(w, v.name), v.name);
      const std::uint64_t generation = w.frameGeneration();
      QTest::keyClick(w.view(), v.key, Qt::ControlModifier);
      QVERIFY2(near(forwardOf(w), v.forward), v.name);
      const Camera& c = w.session().frame.camera;
      QVERIFY(near(c.center, centre));
      QVERIFY(std::abs(glm::dot(glm::normalize(c.up), v.forward)) < 1e-9);
      if (distance == 0) distance = glm::length(c.eye - c.center);
      QVERIFY(std::abs(glm::length(c.eye - c.center) - distance) < 1e-9 * distance);
      QVERIFY(w.frameGeneration() > generation);  // re-rendered
      QVERIFY(w.isWindowModified());
    }
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), test::freshImage(w));
    // Fit keeps the direction and refits the distance: orbit and zoom, then F in the view.
    const QPoint c = w.view()->rect().center();
    test::drag(w.view(), Qt::LeftButton, Qt::NoModifier, c, c + QPoint(70, 30));
    test::wheel(w.view(), c, 360);
    const glm::dvec3 forward = forwardOf(w);
    const Camera before = w.session().frame.camera;
    QVERIFY(std::abs(glm::length(before.eye - before.center) - distance) > 1e-3 * distance);
    w.view()->setFocus();
    QTest::keyClick(w.view(), Qt::Key_F);
    const Camera& fitted = w.session().frame.camera;
    QVERIFY(near(forwardOf(w), forward));
    QVERIFY(near(fitted.center, centre));
    QVERIFY(std::abs(glm::length(fitted.eye - fitted.center) - distance) < 1e-9 * distance);
    // The menu's Fit to Volume does the same.
    test::wheel(w.view(), c, -240);
    actionNamed(w, "Fit to Volume")->trigger();
    QVERIFY(near(forwardOf(w), forward));
    QVERIFY(std::abs(glm::length(w.session().frame.camera.eye - centre) - distance) <
            1e-9 * distance);
  }

  void patientViewsAreNamedBySidesAndLookAlongTheWorld() {
    // An LPS volume turned 30 degrees about the superior axis.
    QTemporaryDir dir;
    const std::string path = dir.filePath("oblique.nrrd").toStdString();
    {
      Volume v({12, 10, 8}, VoxelType::UInt8);
      for (std::int64_t n = 0; n < v.voxelCount(); ++n) v.data()[n] = std::uint8_t(n % 7 * 30);
      v.finalize();
      const double c = std::cos(0.5235987755982988), s = std::sin(0.5235987755982988);
      v.setDirection(glm::dmat3(glm::dvec3(c, s, 0), glm::dvec3(-s, c, 0), glm::dvec3(0, 0, 1)));
      v.setPatientAxes(PatientAxes::LPS);
      writeNrrd(v, path);
    }
    MainWindow w;
    QVERIFY(test::showWindow(w, 1000, 760));
    test::openAndConverge(w, QString::fromStdString(path));
    QVERIFY(w.volume()->oriented());
    const glm::dmat3 r = w.volume()->direction();
    auto worldForward = [&] { return r * forwardOf(w); };
    QAction* fromRight = actionNamed(w, "From Right (Look Along +X)");
    QVERIFY(fromRight);
    fromRight->trigger();
    QVERIFY(near(worldForward(), {1, 0, 0}));
    QVERIFY(near(r * glm::normalize(w.session().frame.camera.up), {0, 0, 1}));
    // Seen from the feet, anterior (LPS -y) is up.
    QAction* fromInferior = actionNamed(w, "From Inferior (Look Along +Z)");
    QVERIFY(fromInferior);
    fromInferior->trigger();
    QVERIFY(near(worldForward(), {0, 0, 1}));
    QVERIFY(near(r * glm::normalize(w.session().frame.camera.up), {0, -1, 0}));
    QCOMPARE(w.sliceView(2)->label().section(' ', 0, 0), QString("Axial"));
    QCOMPARE(w.sliceView(0)->label().section(' ', 0, 0), QString("Sagittal"));
    // The sample has no patient axes: views and slices are named by axes.
    MainWindow plain;
    QVERIFY(showSample(plain, 1000, 760));
    QVERIFY(actionNamed(plain, "Look Along +X"));
    QCOMPARE(plain.sliceView(2)->label().section(' ', 0, 0), QString("Z"));
  }

  void theLegendTogglesAndIsRemembered() {
    QSettings().remove("view/legend");
    {
      MainWindow w;
      QVERIFY(showSample(w, 800, 600));
      auto* legend = w.findChild<QAction*>("legendAction");
      QVERIFY(legend && legend->isChecked());
      QVERIFY(w.view()->legendVisible());
      const QImage with = w.view()->grab().toImage();
      legend->trigger();
      QVERIFY(!w.view()->legendVisible());
      const QImage without = w.view()->grab().toImage();
      QVERIFY(with != without);  // the overlay draws it
    }
    {
      MainWindow w;
      QVERIFY(showWindow(w, 800, 600));
      auto* legend = w.findChild<QAction*>("legendAction");
      QVERIFY(!legend->isChecked());
      QVERIFY(!w.view()->legendVisible());
      legend->trigger();
      QVERIFY(w.view()->legendVisible());
    }
    QVERIFY(QSettings().value("view/legend").toBool());
  }

  void aScreenshotCanIncludeTheLegend() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(showSample(w, 800, 600));
    const Image plain = exportShot(w, dir.filePath("plain.png"), false);
    const Image legend = exportShot(w, dir.filePath("legend.png"), true);
    QCOMPARE(plain.width, 400);
    QCOMPARE(legend.width, 400);
    QVERIFY(plain.pixels != legend.pixels);
    // Only the legend's corner differs: the left half is the render's.
    for (int y = 0; y < plain.height; ++y)
      for (int x = 0; x < plain.width / 2; ++x) QVERIFY(plain.at(x, y) == legend.at(x, y));
  }

  void anAnimationWritesItsTurningFramesAndCanBeCancelled() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(showSample(w, 800, 600));
    QSignalSpy done(&w, &MainWindow::animationFinished);
    app::AnimationRequest r;
    r.pattern = dir.filePath("turn_%03d.png");
    r.frames = 4;
    r.width = 64;
    r.height = 48;
    w.exportAnimation(r);
    QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 120000);
    QVERIFY(done.at(0).at(0).toBool());
    QVERIFY(done.at(0).at(1).toString().contains("Wrote 4 frames"));
    // Frame i is the scene turned by i quarter turns about its up axis, as rendered headless.
    FrameParams f = w.session().frame;
    f.width = 64;
    f.height = 48;
    for (int i = 0; i < 4; ++i) {
      const std::string name = frameFileName(r.pattern.toStdString(), i);
      FrameParams g = f;
      g.camera = turnAboutUp(f.camera, 90.0 * i);
      ImageWriteOptions wo;
      wo.background = glm::vec4(w.session().background);
      const std::string expected = dir.filePath("expected.png").toStdString();
      writeImage(w.renderer()->render(g), expected, wo);
      QVERIFY(readImage(name).pixels == readImage(expected).pixels);
    }
    QVERIFY(!QFile::exists(QString::fromStdString(frameFileName(r.pattern.toStdString(), 4))));
    // Cancelled at once: it says so and stops before its last frame.
    r.pattern = dir.filePath("long_%03d.png");
    r.frames = 400;
    w.exportAnimation(r);
    w.animationExport()->cancel();
    QTRY_VERIFY_WITH_TIMEOUT(done.count() == 2, 120000);
    QVERIFY(!done.at(1).at(0).toBool());
    QVERIFY(done.at(1).at(1).toString().contains("cancelled"));
    QVERIFY(!QFile::exists(QString::fromStdString(frameFileName(r.pattern.toStdString(), 399))));
  }
};

std::unique_ptr<QObject> voxplore::test::makeViewTests() {
  return std::make_unique<ViewTests>();
}

#include "gui_view_test.moc"
