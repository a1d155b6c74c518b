// The desktop application under QT_QPA_PLATFORM=offscreen: the real main window and widgets,
// driven as a user would (mouse and keys where it matters), with no Qt warning allowed.
#include <hdf5.h>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QMimeData>
#include <QRegularExpression>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QUrl>
#include <QtTest>
#include <sstream>

#include "cli.h"
#include "dataset_browser.h"
#include "display.h"
#include "io/image_io.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "lighting_panel.h"
#include "main_window.h"
#include "procedural/procedural.h"
#include "render_view.h"
#include "settings_panel.h"
#include "tf_editor.h"

using namespace voxplore;
using voxplore::app::MainWindow;

namespace {

bool converged(const MainWindow& w) {
  const ProgressiveRenderer* p = w.progressive();
  if (!p) return false;
  const ProgressiveStatus s = p->status();
  return !w.isLoading() && s.converged && !s.running &&
         w.view()->expectedGeneration() == s.generation && w.view()->finestScaleShown() == 1;
}

/// The image the window should show now: a fresh headless render of its current frame.
QImage freshImage(const MainWindow& w) {
  return widgets::toQImage(w.renderer()->render(w.currentFrame()),
                           glm::vec4(w.session().background));
}

/// A window as a test drives it: errors to errorShown instead of dialogs, a fixed size, shown.
bool showWindow(MainWindow& w, int width, int height) {
  w.setQuietErrors(true);
  w.resize(width, height);
  w.show();
  return QTest::qWaitForWindowExposed(&w);
}

void openAndConverge(MainWindow& w, const QString& path) {
  QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
  w.openPath(path);
  QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
  QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
}

}  // namespace

class GuiTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase() { QStandardPaths::setTestModeEnabled(true); }
  // Every Qt warning fails the test, except the offscreen platform's note that it cannot
  // propagate size hints (a limitation of the test platform, not of the application).
  void init() {
    QTest::failOnWarning(
        QRegularExpression("^(?!This plugin does not support propagateSizeHints).*"));
  }

  void tfEditorAddDragRemoveUndo() {
    widgets::TransferFunctionEditor ed;
    ed.resize(400, 200);
    ed.show();
    QVERIFY(QTest::qWaitForWindowExposed(&ed));
    Histogram h;
    h.lo = 0;
    h.hi = 100;
    h.counts.assign(50, 10);
    ed.setHistogram(h);
    TransferFunction tf;
    tf.opacity = {{0, 0}, {100, 1}};
    tf.color = {{0, {0, 0, 0}}, {100, {1, 1, 1}}};
    ed.setTransferFunction(tf, true);
    QVERIFY(!ed.canUndo());
    QSignalSpy changed(&ed, &widgets::TransferFunctionEditor::transferFunctionChanged);

    // Double-click in the curve area adds a point there.
    const QPoint at = ed.toWidget(50, 0.8).toPoint();
    QTest::mouseDClick(&ed, Qt::LeftButton, Qt::NoModifier, at);
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(3));
    QCOMPARE(ed.selectedOpacityPoint(), 1);
    QVERIFY(std::abs(ed.transferFunction().opacity[1].value - 50) < 1.0);
    QVERIFY(std::abs(ed.transferFunction().opacity[1].opacity - 0.8) < 0.02);

    // Dragging moves it, announcing "dragging" changes, then one undo step on release.
    const int before = int(changed.count());
    QTest::mousePress(&ed, Qt::LeftButton, Qt::NoModifier, at);
    const QPoint to = ed.toWidget(30, 0.4).toPoint();
    QMouseEvent move(QEvent::MouseMove, QPointF(to), ed.mapToGlobal(QPointF(to)), Qt::NoButton,
                     Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&ed, &move);
    QTest::mouseRelease(&ed, Qt::LeftButton, Qt::NoModifier, to);
    QVERIFY(changed.count() >= before + 2);
    QVERIFY(changed.at(before).at(1).toBool());  // while dragging
    QVERIFY(!changed.last().at(1).toBool());     // released
    QVERIFY(std::abs(ed.transferFunction().opacity[1].value - 30) < 1.0);
    QVERIFY(std::abs(ed.transferFunction().opacity[1].opacity - 0.4) < 0.02);

    // Delete removes the selection; undo brings back each step in turn; redo repeats.
    QTest::keyClick(&ed, Qt::Key_Delete);
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(2));
    ed.undo();
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(3));
    QVERIFY(std::abs(ed.transferFunction().opacity[1].value - 30) < 1.0);
    ed.undo();
    QVERIFY(std::abs(ed.transferFunction().opacity[1].value - 50) < 1.0);
    ed.undo();
    QVERIFY(ed.transferFunction() == tf);
    QVERIFY(!ed.canUndo());
    ed.redo();
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(3));

    // Right-click removes a point; a global opacity scale is one undoable edit.
    QTest::mouseClick(&ed, Qt::RightButton, Qt::NoModifier, ed.toWidget(100, 1).toPoint());
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(2));
    const double top = ed.transferFunction().opacity.back().opacity;
    ed.scaleOpacity(0.5);
    QCOMPARE(ed.transferFunction().opacity.back().opacity, 0.5 * top);
    ed.undo();
    QCOMPARE(ed.transferFunction().opacity.back().opacity, top);
    // Zooming changes the mapping, not the TF.
    ed.setZoom(20, 40);
    QCOMPARE(ed.valueAt(ed.toWidget(25, 0).x()), 25.0);
    QCOMPARE(ed.transferFunction().opacity.size(), std::size_t(2));
  }

  void controlsReachTheRenderer() {
    MainWindow w;
    QVERIFY(showWindow(w, 900, 640));
    openAndConverge(w, kBuiltinSamplePath);
    if (QTest::currentTestFailed()) return;
    const std::uint64_t g = w.progressive()->status().generation;
    // Lighting: a spin box edit changes the frame and starts a new one.
    w.lightingPanel()->spin("ka")->setValue(0.45);
    QCOMPARE(w.session().frame.lighting.ka, 0.45);
    QVERIFY(w.progressive()->status().generation > g);
    w.lightingPanel()->modeBox()->setCurrentIndex(0);  // off
    QCOMPARE(w.session().frame.lighting.mode, LightingMode::Off);
    // Render settings: the step reaches the frame.
    w.settingsPanel()->stepBox()->setValue(0.75);
    QCOMPARE(w.session().frame.sampling.step, 0.75);
    // The other settings keep the `default` preset's exact values (the spin boxes show them
    // rounded).
    QCOMPARE(w.session().frame.sampling.earlyTermination, 1.0 / 2048.0);
    QCOMPARE(w.session().frame.sampling.deltaP, 1.0 / 2048.0);
    QCOMPARE(w.settingsPanel()->presetBox()->currentText(), QString("custom"));
    w.settingsPanel()->presetBox()->setCurrentIndex(0);  // interactive
    QCOMPARE(w.session().frame.sampling.step, 1.0);
    w.settingsPanel()->stepBox()->setValue(0.75);
    QVERIFY(w.isWindowModified());
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
  }

  void numericEntryDifferentialLeafSizeAndDrop() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(showWindow(w, 900, 700));
    openAndConverge(w, kBuiltinSamplePath);
    if (QTest::currentTestFailed()) return;
    // Numeric entry edits the selected TF point.
    widgets::TransferFunctionEditor* ed = w.tfEditor();
    const auto first = ed->transferFunction().opacity[1];
    QTest::mouseClick(ed, Qt::LeftButton, Qt::NoModifier,
                      ed->toWidget(first.value, first.opacity).toPoint());
    QCOMPARE(ed->selectedOpacityPoint(), 1);
    auto* opacity = w.findChild<QDoubleSpinBox*>("pointOpacity");
    QVERIFY(opacity && opacity->isEnabled());
    opacity->setValue(0.25);
    QCOMPARE(w.session().frame.tf.opacity[1].opacity, 0.25);
    QCOMPARE(w.session().frame.tf.opacity[1].value, first.value);
    // Differential sampling reaches the frame.
    auto* differential = w.settingsPanel()->findChild<QCheckBox*>("differential");
    QVERIFY(differential);
    differential->setChecked(true);
    QVERIFY(w.session().frame.sampling.rda > 0);
    QVERIFY(w.session().frame.sampling.dtMin > 0 &&
            w.session().frame.sampling.dtMax >= w.session().frame.sampling.dtMin);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
    differential->setChecked(false);
    QCOMPARE(w.session().frame.sampling.rda, 0.0);
    // A leaf-size change rebuilds the BVH in the background; the image stays the same.
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    const QImage before = w.view()->frameImage();
    auto* leaf = w.settingsPanel()->findChild<QComboBox*>("leafSize");
    QVERIFY(leaf);
    leaf->setCurrentIndex(leaf->findData(4));
    QTRY_VERIFY_WITH_TIMEOUT(w.renderer()->bvh().leafSize() == 4, 60000);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
    const int differ = [&] {
      int n = 0;
      const QImage now = w.view()->frameImage();
      for (int y = 0; y < now.height(); ++y)
        for (int x = 0; x < now.width(); ++x) {
          const QRgb a = now.pixel(x, y), b = before.pixel(x, y);
          n += std::abs(qRed(a) - qRed(b)) > 1 || std::abs(qGreen(a) - qGreen(b)) > 1 ||
               std::abs(qBlue(a) - qBlue(b)) > 1;
        }
      return n;
    }();
    QCOMPARE(differ, 0);  // within one 8-bit level: the BVH changes speed, not the image
    // Dropping a file on the window opens it.
    const QString nrrd = dir.filePath("dropped.nrrd");
    writeNrrd(generateVolume(ProceduralKind::Sphere, {24, 24, 24}, VoxelType::UInt8),
              nrrd.toStdString());
    QMimeData mime;
    mime.setUrls({QUrl::fromLocalFile(nrrd)});
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &enter);
    QVERIFY(enter.isAccepted());
    QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&w, &drop);
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QCOMPARE(QFileInfo(QString::fromStdString(w.session().volume.path)).fileName(),
             QString("dropped.nrrd"));
  }

  void sessionRoundTripRendersTheIdenticalImage() {
    QTemporaryDir dir;
    const QString path = dir.filePath("scene.voxplore");
    QImage first;
    {
      MainWindow w;
      QVERIFY(showWindow(w, 900, 640));
      openAndConverge(w, kBuiltinSamplePath);
      if (QTest::currentTestFailed()) return;
      w.orbit(40, 15);
      w.lightingPanel()->spin("ks")->setValue(0.6);
      w.tfEditor()->scaleOpacity(0.7);
      QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
      QVERIFY(w.saveSessionTo(path));
      QVERIFY(!w.isWindowModified());
      first = w.view()->frameImage();
      QCOMPARE(first, freshImage(w));
    }
    MainWindow w;
    QVERIFY(showWindow(w, 900, 640));
    openAndConverge(w, path);
    if (QTest::currentTestFailed()) return;
    QCOMPARE(w.view()->frameImage(), first);
    QCOMPARE(w.session().frame.lighting.ks, 0.6);
  }

  void screenshotMatchesTheHeadlessRender() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(showWindow(w, 700, 500));
    openAndConverge(w, kBuiltinSamplePath);
    if (QTest::currentTestFailed()) return;
    w.orbit(-25, 10);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    const QString shot = dir.filePath("shot.png");
    QSignalSpy done(&w, &MainWindow::exportFinished);
    w.exportScreenshot(shot, 320, 200, false);
    QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 60000);
    QVERIFY2(done.at(0).at(0).toBool(), qPrintable(done.at(0).at(1).toString()));
    const Image exported = readImage(shot.toStdString());
    QCOMPARE(exported.width, 320);
    QCOMPARE(exported.height, 200);
    // `voxplore render --session` of the same scene at the same size gives the same pixels.
    const QString session = dir.filePath("s.voxplore");
    QVERIFY(w.saveSessionTo(session));
    const QString headless = dir.filePath("headless.png");
    std::ostringstream out, err;
    const int rc = cli::run({"render", "--session", session.toStdString(), "--size", "320x200",
                             "-o", headless.toStdString()},
                            out, err);
    QVERIFY2(rc == 0, err.str().c_str());
    const Image reference = readImage(headless.toStdString());
    QVERIFY(exported.pixels == reference.pixels);
  }

  void cameraStormNeverShowsAStaleTileAndEndsFresh() {
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    openAndConverge(w, kBuiltinSamplePath);
    if (QTest::currentTestFailed()) return;
    int shown = 0, stale = 0;
    connect(w.view(), &widgets::RenderView::tileShown, this, [&] {
      ++shown;
      if (w.view()->expectedGeneration() != w.progressive()->status().generation) ++stale;
    });
    w.setInteracting(true);
    for (int i = 0; i < 200; ++i) {
      w.orbit(1.5, (i % 40 < 20) ? 0.5 : -0.5);
      QTest::qWait(5);
    }
    w.setInteracting(false);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(stale, 0);
    QVERIFY(shown > 0);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
  }

  void datasetBrowserShowsHeadersAndHdf5Datasets() {
    QTemporaryDir dir;
    const QString nrrd = dir.filePath("ml.nrrd");
    writeNrrd(generateVolume(ProceduralKind::MarschnerLobb, {20, 16, 12}, VoxelType::UInt16),
              nrrd.toStdString(), true);
    const QString h5 = dir.filePath("two.h5");
    {
      const hid_t f = H5Fcreate(h5.toStdString().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      QVERIFY(f >= 0);
      const hsize_t dims[3] = {6, 5, 4};  // z, y, x
      std::vector<float> data(6 * 5 * 4);
      for (std::size_t i = 0; i < data.size(); ++i) data[i] = float(i);
      for (const char* name : {"/a", "/b"}) {
        const hid_t space = H5Screate_simple(3, dims, nullptr);
        const hid_t ds =
            H5Dcreate2(f, name, H5T_IEEE_F32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        QVERIFY(H5Dwrite(ds, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) >= 0);
        H5Dclose(ds);
        H5Sclose(space);
      }
      H5Fclose(f);
    }
    MainWindow w;
    QVERIFY(showWindow(w, 900, 640));
    widgets::DatasetBrowser* b = w.browser();
    QSignalSpy shown(b, &widgets::DatasetBrowser::infoShown);
    b->select(nrrd);
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() == 1, 30000);
    QVERIFY2(b->infoText().contains("NRRD") && b->infoText().contains("20 x 16 x 12") &&
                 b->infoText().contains("uint16"),
             qPrintable(b->infoText()));
    QCOMPARE(b->datasetCount(), 0);
    b->select(h5);
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() == 2, 30000);
    QCOMPARE(b->datasetCount(), 2);
    // Opening one dataset of the file through the browser's signal.
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    emit b->openRequested(h5, "/b");
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 30000);
    QCOMPARE(QString::fromStdString(w.session().volume.dataset), QString("/b"));
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
  }

  void autosaveIsRecoveredAsAnUntitledSession() {
    QFile::remove(MainWindow::autosavePath());
    QImage before;
    {
      MainWindow w;
      QVERIFY(showWindow(w, 800, 600));
      openAndConverge(w, kBuiltinSamplePath);
      QVERIFY(!w.autosave());  // nothing modified yet
      w.orbit(-60, 20);
      w.lightingPanel()->spin("kd")->setValue(0.9);
      QVERIFY(w.autosave());
      QVERIFY(QFileInfo::exists(MainWindow::autosavePath()));
      QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
      before = w.view()->frameImage();
      // The window is destroyed without closing, as in a crash: the autosave stays.
    }
    QVERIFY(QFileInfo::exists(MainWindow::autosavePath()));
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    w.recoverAutosave();
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.session().frame.lighting.kd, 0.9);
    QCOMPARE(w.view()->frameImage(), before);
    QVERIFY(w.isWindowModified());  // recovered work is unsaved until the user saves it
    // Closing cleanly removes the autosave.
    w.close();
    QVERIFY(!QFileInfo::exists(MainWindow::autosavePath()));
  }

  void aSupersededLoadIsDroppedWithoutWaiting() {
    QTemporaryDir dir;
    const QString nrrd = dir.filePath("second.nrrd");
    writeNrrd(generateVolume(ProceduralKind::Sphere, {20, 20, 20}, VoxelType::UInt8),
              nrrd.toStdString());
    MainWindow w;
    QVERIFY(showWindow(w, 700, 500));
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    QSignalSpy errors(&w, &MainWindow::errorShown);
    w.openPath(kBuiltinSamplePath);
    w.openPath(nrrd);  // at once: the first load is superseded
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QCOMPARE(QFileInfo(QString::fromStdString(w.session().volume.path)).fileName(),
             QString("second.nrrd"));
    QTest::qWait(300);  // the first load, cancelled, ends meanwhile and is dropped
    QCOMPARE(loaded.count(), 1);
    QCOMPARE(errors.count(), 0);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
  }

  void malformedFileShowsAnErrorAndTheAppStaysUsable() {
    QTemporaryDir dir;
    const QString bad = dir.filePath("broken.nrrd");
    {
      QFile f(bad);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write(
          "NRRD0004\ntype: float\ndimension: 3\nsizes: 100000 100000 100000\nencoding: "
          "raw\n\n1234");
    }
    MainWindow w;
    QVERIFY(showWindow(w, 640, 480));
    openAndConverge(w, kBuiltinSamplePath);
    if (QTest::currentTestFailed()) return;
    QSignalSpy errors(&w, &MainWindow::errorShown);
    w.openPath(bad);
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 1, 60000);
    const QString message = errors.at(0).at(0).toString();
    QVERIFY2(message.contains("broken.nrrd"), qPrintable(message));
    QVERIFY(!message.contains('\n'));
    // Still the sample, still rendering.
    QCOMPARE(QString::fromStdString(w.session().volume.path), QString(kBuiltinSamplePath));
    w.orbit(10, 0);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
    // A broken session is refused and the current one kept.
    const QString badSession = dir.filePath("bad.voxplore");
    {
      QFile f(badSession);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("{\"format\": \"voxplore-session\", \"version\": 99}");
    }
    w.openPath(badSession);
    QCOMPARE(errors.count(), 2);
    QCOMPARE(QString::fromStdString(w.session().volume.path), QString(kBuiltinSamplePath));
    // A valid session whose volume is missing: refused after the load fails, and the current
    // (untitled) session is not re-titled to that file, so Ctrl+S cannot overwrite it.
    const QString orphan = dir.filePath("orphan.voxplore");
    Session o;
    o.volume.path = dir.filePath("missing.nrrd").toStdString();
    o.frame.tf = preset("grayscale", 0, 1);
    saveSession(o, orphan.toStdString());
    w.openPath(orphan);
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 3, 30000);
    QVERIFY2(errors.last().at(0).toString().contains("missing.nrrd"),
             qPrintable(errors.last().at(0).toString()));
    QVERIFY(w.sessionPath().isEmpty());
    QCOMPARE(QString::fromStdString(w.session().volume.path), QString(kBuiltinSamplePath));
    // The autosave file is never a save target.
    QVERIFY(!w.saveSessionTo(MainWindow::autosavePath()));
    QCOMPARE(errors.count(), 4);
  }
};

QTEST_MAIN(GuiTest)
#include "gui_test.moc"
