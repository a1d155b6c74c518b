// The render mode selector and the Cutting panel in the real window (docs/rendering-model.md,
// sections 9 and 10), driven with keys and mouse clicks on the widgets as a user does.
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QListWidget>
#include <QPushButton>
#include <QSlider>
#include <QTemporaryDir>
#include <cmath>
#include <glm/geometric.hpp>

#include "cutting_panel.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "settings_panel.h"

using namespace voxplore;
using test::converged;
using test::freshImage;
using test::openAndConverge;
using test::showWindow;
using voxplore::app::MainWindow;
using widgets::CuttingPanel;

namespace {

/// Brings the dock's tab to the front, as a click on its tab does.
void raiseDock(MainWindow& w, const char* name) {
  auto* dock = w.findChild<QDockWidget*>(name);
  QVERIFY(dock);
  dock->raise();
  QTRY_VERIFY_WITH_TIMEOUT(!dock->visibleRegion().isEmpty(), 10000);
}

void click(QWidget* widget) {
  QVERIFY(widget->isVisible());
  QVERIFY(widget->isEnabled());
  QTest::mouseClick(widget, Qt::LeftButton, Qt::NoModifier, QPoint(8, widget->height() / 2));
}

void pressKey(QWidget* widget, Qt::Key key, int times = 1) {
  widget->setFocus();
  for (int i = 0; i < times; ++i) QTest::keyClick(widget, key);
}

void clickRow(QListWidget* list, int row) {
  QTest::mouseClick(list->viewport(), Qt::LeftButton, Qt::NoModifier,
                    list->visualItemRect(list->item(row)).center());
}

/// The view shows the frame the window renders now, and it is not `other`.
void expectNewImage(MainWindow& w, const QImage& other) {
  QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
  QCOMPARE(w.view()->frameImage(), freshImage(w));
  QVERIFY(w.view()->frameImage() != other);
}

bool near(const glm::dvec4& a, const glm::dvec4& b) {
  return glm::length(a - b) < 1e-9 * (1 + glm::length(b));
}

}  // namespace

class CutTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void mipChangesTheImageAndSurvivesASession() {
    QTemporaryDir dir;
    const QString path = dir.filePath("mip.voxplore");
    QImage mip;
    {
      MainWindow w;
      QVERIFY(test::showSample(w, 900, 640));
      const QImage dvr = w.view()->frameImage();
      raiseDock(w, "settingsDock");
      QComboBox* mode = w.settingsPanel()->modeBox();
      QCOMPARE(mode->currentText(), QString("DVR"));
      pressKey(mode, Qt::Key_Down);
      QCOMPARE(mode->currentText(), QString("MIP"));
      QCOMPARE(w.session().frame.mode, RenderMode::Mip);
      QVERIFY(w.isWindowModified());
      expectNewImage(w, dvr);
      mip = w.view()->frameImage();
      QVERIFY(w.saveSessionTo(path));
    }
    MainWindow w;
    QVERIFY(showWindow(w, 900, 640));
    openAndConverge(w, path);
    if (QTest::currentTestFailed()) return;
    QCOMPARE(w.session().frame.mode, RenderMode::Mip);
    QCOMPARE(w.currentFrame().mode, RenderMode::Mip);
    QCOMPARE(w.settingsPanel()->modeBox()->currentText(), QString("MIP"));
    QVERIFY(!w.isWindowModified());
    QCOMPARE(w.view()->frameImage(), mip);
  }

  void theIsosurfaceModeShowsTheSurfaceAtItsValueAndSurvivesASession() {
    QTemporaryDir dir;
    const QString path = dir.filePath("iso.voxplore");
    QImage iso;
    double value = 0;
    {
      MainWindow w;
      QVERIFY(test::showSample(w, 900, 640));
      const QImage dvr = w.view()->frameImage();
      raiseDock(w, "settingsDock");
      QDoubleSpinBox* box = w.settingsPanel()->isoValueBox();
      QVERIFY(!box->isEnabled());  // (only in the isosurface mode)
      QComboBox* mode = w.settingsPanel()->modeBox();
      pressKey(mode, Qt::Key_Down, 4);
      QCOMPARE(mode->currentText(), QString("Isosurface"));
      QCOMPARE(w.currentFrame().mode, RenderMode::Iso);
      // It starts in the middle of what the transfer function shows.
      QCOMPARE(w.currentFrame().iso.value, defaultIsovalue(w.session().frame.tf, *w.volume()));
      expectNewImage(w, dvr);
      const QImage first = w.view()->frameImage();
      // A value typed in: the surface moves.
      QVERIFY(box->isEnabled());
      value = std::round(100 * (0.7 * box->maximum() + 0.3 * box->minimum())) / 100;
      box->setFocus();
      box->selectAll();
      QTest::keyClicks(box, QString::number(value, 'f', 2));
      QTest::keyClick(box, Qt::Key_Return);
      QCOMPARE(w.currentFrame().iso.value, value);
      QVERIFY(w.isWindowModified());
      expectNewImage(w, first);
      iso = w.view()->frameImage();
      QVERIFY(w.saveSessionTo(path));
    }
    MainWindow w;
    QVERIFY(showWindow(w, 900, 640));
    openAndConverge(w, path);
    if (QTest::currentTestFailed()) return;
    QCOMPARE(w.currentFrame().mode, RenderMode::Iso);
    QCOMPARE(w.currentFrame().iso.value, value);
    QCOMPARE(w.settingsPanel()->isoValueBox()->value(), value);
    QVERIFY(!w.isWindowModified());
    QCOMPARE(w.view()->frameImage(), iso);
  }

  void aCropSliderCutsTheFrameAndResetUndoesIt() {
    MainWindow w;
    QVERIFY(test::showSample(w, 900, 640));
    const QImage whole = w.view()->frameImage();
    QVERIFY(!w.session().frame.clip.active());
    raiseDock(w, "cuttingDock");
    CuttingPanel* cut = w.cuttingPanel();
    // Four page steps of the x low slider: the box's near side moves 40% along x.
    pressKey(cut->cropSlider(0, false), Qt::Key_PageUp, 4);
    QCOMPARE(cut->cropSlider(0, false)->value(), 400);
    const FrameParams f = w.currentFrame();
    QVERIFY(f.clip.box.has_value());
    QVERIFY(w.isWindowModified());
    expectNewImage(w, whole);
    // Only x's near side moved, 40% of the way.
    const glm::dvec3 lo = w.renderer()->volume().boxMin(), hi = w.renderer()->volume().boxMax();
    const CropBox b = *f.clip.box;
    QCOMPARE(b.lo.x, lo.x + 0.4 * (hi.x - lo.x));
    QVERIFY(b.hi == hi);
    QVERIFY(b.lo.y == lo.y && b.lo.z == lo.z);
    // The high slider pushed below the low one drags it along: the box never turns inside out.
    pressKey(cut->cropSlider(0, true), Qt::Key_PageDown, 8);
    QCOMPARE(cut->cropSlider(0, false)->value(), 200);
    QVERIFY(w.currentFrame().clip.box->lo.x <= w.currentFrame().clip.box->hi.x);
    click(cut->resetButton());
    QVERIFY(!w.currentFrame().clip.box.has_value());
    QCOMPARE(cut->cropSlider(0, true)->value(), CuttingPanel::kSteps);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), whole);
  }

  void clipHereFlipDisableAndDelete() {
    MainWindow w;
    QVERIFY(test::showSample(w, 900, 640));
    const QPoint c = w.view()->rect().center();
    test::drag(w.view(), Qt::LeftButton, Qt::NoModifier, c, c + QPoint(-80, 30));
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    const QImage whole = w.view()->frameImage();
    raiseDock(w, "cuttingDock");
    CuttingPanel* cut = w.cuttingPanel();
    click(cut->clipHereButton());
    QCOMPARE(w.currentFrame().clip.planes.size(), std::size_t(1));
    const glm::dvec4 p = w.currentFrame().clip.planes[0];
    const Camera& cam = w.session().frame.camera;
    const glm::dvec3 n = -cameraFrame(cam).forward;
    QVERIFY(near(p, glm::dvec4(n, glm::dot(n, cam.center))));
    // It keeps the far half: the centre is on it, the eye is cut away.
    QVERIFY(glm::dot(glm::dvec3(p), cam.eye) > p.w);
    QVERIFY(w.isWindowModified());
    expectNewImage(w, whole);
    const QImage halved = w.view()->frameImage();
    // The position slider moves it along its normal.
    pressKey(cut->planeSlider(), Qt::Key_PageUp);
    QVERIFY(w.currentFrame().clip.planes[0].w > p.w);
    QVERIFY(glm::dvec3(w.currentFrame().clip.planes[0]) == glm::dvec3(p));
    const double moved = w.currentFrame().clip.planes[0].w;
    click(cut->flipButton());
    QVERIFY(near(w.currentFrame().clip.planes[0], -glm::dvec4(glm::dvec3(p), moved)));
    expectNewImage(w, halved);
    // Turned off: kept, not rendered.
    QVERIFY(cut->enabledBox()->isChecked());
    click(cut->enabledBox());
    QVERIFY(w.currentFrame().clip.planes.empty());
    QCOMPARE(w.session().disabledPlanes.size(), std::size_t(1));
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), whole);
    click(cut->deleteButton());
    QCOMPARE(cut->planeCount(), 0);
    QVERIFY(w.session().disabledPlanes.empty());
    QVERIFY(!cut->deleteButton()->isEnabled());
    // At most six.
    for (int i = 0; i < kMaxClipPlanes; ++i) click(cut->clipHereButton());
    QCOMPARE(w.currentFrame().clip.planes.size(), std::size_t(kMaxClipPlanes));
    QVERIFY(!cut->clipHereButton()->isEnabled());
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
  }

  void cappingTheCutsMakesThemOpaqueAndSurvivesASession() {
    QTemporaryDir dir;
    const QString path = dir.filePath("capped.voxplore");
    MainWindow w;
    QVERIFY(test::showSample(w, 900, 640));
    raiseDock(w, "cuttingDock");
    CuttingPanel* cut = w.cuttingPanel();
    click(cut->clipHereButton());
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    const QImage open = w.view()->frameImage();
    auto* cap = cut->findChild<QCheckBox*>("capCuts");
    QVERIFY(cap && !cap->isChecked());
    QVERIFY(!w.currentFrame().clip.capped);
    click(cap);
    QVERIFY(w.currentFrame().clip.capped);
    QVERIFY(w.isWindowModified());
    expectNewImage(w, open);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
    QVERIFY(w.saveSessionTo(path));
    MainWindow again;
    openAndConverge(again, path);
    QVERIFY(again.currentFrame().clip.capped);
    QVERIFY(again.cuttingPanel()->findChild<QCheckBox*>("capCuts")->isChecked());
  }

  void aDisabledPlaneReopensDisabledAndANewVolumeResetsTheCut() {
    QTemporaryDir dir;
    const QString path = dir.filePath("cut.voxplore");
    QImage shown;
    Clip clip;
    {
      MainWindow w;
      QVERIFY(test::showSample(w, 900, 640));
      raiseDock(w, "cuttingDock");
      CuttingPanel* cut = w.cuttingPanel();
      pressKey(cut->cropSlider(2, true), Qt::Key_PageDown, 3);
      click(cut->clipHereButton());
      test::drag(w.view(), Qt::LeftButton, Qt::NoModifier, w.view()->rect().center(),
                 w.view()->rect().center() + QPoint(90, 0));
      click(cut->clipHereButton());
      clickRow(cut->planeList(), 0);
      QCOMPARE(cut->selectedPlane(), 0);
      click(cut->enabledBox());
      QCOMPARE(w.currentFrame().clip.planes.size(), std::size_t(1));
      QCOMPARE(w.session().disabledPlanes.size(), std::size_t(1));
      QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
      shown = w.view()->frameImage();
      clip = w.currentFrame().clip;
      QVERIFY(w.saveSessionTo(path));
    }
    MainWindow w;
    QVERIFY(showWindow(w, 900, 640));
    openAndConverge(w, path);
    if (QTest::currentTestFailed()) return;
    QVERIFY(w.currentFrame().clip == clip);
    QCOMPARE(w.session().disabledPlanes.size(), std::size_t(1));
    QCOMPARE(w.view()->frameImage(), shown);
    raiseDock(w, "cuttingDock");
    CuttingPanel* cut = w.cuttingPanel();
    QCOMPARE(cut->planeCount(), 2);
    QVERIFY(cut->cropSlider(2, true)->value() == 700);
    clickRow(cut->planeList(), 1);  // the disabled one comes after the enabled
    QVERIFY(!cut->enabledBox()->isChecked());
    clickRow(cut->planeList(), 0);
    QVERIFY(cut->enabledBox()->isChecked());
    QVERIFY(!w.isWindowModified());
    // A new volume starts uncut.
    openAndConverge(w, kBuiltinSamplePath);
    if (QTest::currentTestFailed()) return;
    QVERIFY(!w.currentFrame().clip.active());
    QVERIFY(w.session().disabledPlanes.empty());
    QCOMPARE(cut->planeCount(), 0);
    QCOMPARE(cut->cropSlider(2, true)->value(), CuttingPanel::kSteps);
  }
};

std::unique_ptr<QObject> voxplore::test::makeCutTests() {
  return std::make_unique<CutTests>();
}

#include "gui_cut_test.moc"
