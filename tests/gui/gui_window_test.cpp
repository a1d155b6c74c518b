// The main window under QT_QPA_PLATFORM=offscreen: the real window, widgets and renderer,
// driven as a user would (mouse and keys where it matters), with no Qt warning allowed.
#include <hdf5.h>
#include <sys/stat.h>

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QPushButton>
#include <QTemporaryDir>
#include <sstream>

#include "cli.h"
#include "dataset_browser.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "io/image_io.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "lighting_panel.h"
#include "procedural/procedural.h"
#include "settings_panel.h"
#include "tf_editor.h"
#include "tf_toolbar.h"

using namespace voxplore;
using test::converged;
using test::freshImage;
using test::openAndConverge;
using test::showWindow;
using voxplore::app::MainWindow;
using voxplore::app::WindowState;

namespace {

/// A left drag across the middle of the view: orbits the camera.
void orbitByMouse(MainWindow& w, int dx, int dy) {
  const QPoint c = w.view()->rect().center();
  test::drag(w.view(), Qt::LeftButton, Qt::NoModifier, c, c + QPoint(dx, dy));
}

QString writeSphere(const QTemporaryDir& dir, const QString& name, int n = 24) {
  const QString path = dir.filePath(name);
  writeNrrd(generateVolume(ProceduralKind::Sphere, {n, n, n}, VoxelType::UInt8),
            path.toStdString());
  return path;
}

/// Loads `path` through `loader` and waits for its result: the volume, or null with `error`
/// saying why.
std::shared_ptr<Volume> loadThrough(app::VolumeLoader& loader, const QString& path,
                                    QString* error) {
  std::shared_ptr<Volume> volume;
  bool done = false;
  const auto c =
      QObject::connect(&loader, &app::VolumeLoader::loaded, [&](const app::LoadedVolume& r) {
        volume = r.volume;
        *error = QString::fromStdString(r.error);
        done = true;
      });
  SessionVolume spec;
  spec.path = path.toStdString();
  loader.load(path, spec, kDefaultLeafSize);
  if (!QTest::qWaitFor([&] { return done; }, 30000)) *error = "the load did not end in 30 s";
  QObject::disconnect(c);
  return volume;
}

/// An HDF5 file whose dataset "/d" keeps its voxels in an external file that is a FIFO no one
/// writes: reading them waits, as on a disk that never answers, until the load is cancelled.
/// Empty when it could not be made.
QString writeHdf5OnAFifo(const QTemporaryDir& dir) {
  const QString h5 = dir.filePath("stalled.h5"), fifo = dir.filePath("voxels.fifo");
  const hid_t f = H5Fcreate(h5.toStdString().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) return {};
  const hsize_t dims[3] = {8, 8, 8};
  const hid_t space = H5Screate_simple(3, dims, nullptr);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_external(dcpl, fifo.toStdString().c_str(), 0, 8 * 8 * 8 * sizeof(float));
  H5Pset_fill_time(dcpl, H5D_FILL_TIME_NEVER);  // creating the dataset writes nothing there
  const hid_t ds = H5Dcreate2(f, "/d", H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  const bool made = ds >= 0;
  if (made) H5Dclose(ds);
  H5Pclose(dcpl);
  H5Sclose(space);
  H5Fclose(f);
  return made && ::mkfifo(fifo.toStdString().c_str(), 0600) == 0 ? h5 : QString();
}

/// The window holds unsaved changes: quitting and opening `other` both ask, and Cancel keeps
/// everything as it is.
void expectQuitAndOpenAsk(MainWindow& w, const QString& other) {
  const auto cancel = test::answerUnsaved(QMessageBox::Cancel);
  QVERIFY(!w.close());
  w.openPath(other);
  QCOMPARE(cancel->asked, 2);
  QCOMPARE(w.state(), WindowState::Ready);  // nothing opened
}

QString volumeName(const MainWindow& w) {
  return QFileInfo(QString::fromStdString(w.session().volume.path)).fileName();
}

}  // namespace

class WindowTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void controlsReachTheRenderer() {
    MainWindow w;
    QVERIFY(test::showSample(w, 900, 640));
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

  void numericEntryDifferentialAndLeafSize() {
    MainWindow w;
    QVERIFY(test::showSample(w, 900, 700));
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
    QCOMPARE(w.state(), WindowState::RebuildingBvh);
    QTRY_VERIFY_WITH_TIMEOUT(w.renderer()->bvh().leafSize() == 4, 60000);
    QCOMPARE(w.state(), WindowState::Ready);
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
  }

  void windowStateFollowsLoadsAndBuilds() {
    QTemporaryDir dir;
    const QString shortFile = dir.filePath("short.nrrd");
    MainWindow w;
    QVERIFY(showWindow(w, 640, 480));
    QCOMPARE(w.state(), WindowState::Empty);
    // A failed first load goes back to Empty.
    QSignalSpy errors(&w, &MainWindow::errorShown);
    {
      QFile f(shortFile);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 9 9 9\nencoding: raw\n\n");
    }
    w.openPath(shortFile);
    QCOMPARE(w.state(), WindowState::Loading);
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 1, 60000);
    QCOMPARE(w.state(), WindowState::Empty);
    QVERIFY(!w.hasVolume());
    // A load, then a build; a load while building drops the build.
    openAndConverge(w, kBuiltinSamplePath);
    QCOMPARE(w.state(), WindowState::Ready);
    auto* leaf = w.settingsPanel()->findChild<QComboBox*>("leafSize");
    leaf->setCurrentIndex(leaf->findData(8));
    QCOMPARE(w.state(), WindowState::RebuildingBvh);
    const QString sphere = writeSphere(dir, "sphere.nrrd");
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    w.openPath(sphere);
    QCOMPARE(w.state(), WindowState::Loading);
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QTRY_COMPARE_WITH_TIMEOUT(w.state(), WindowState::Ready, 60000);
    QCOMPARE(volumeName(w), QString("sphere.nrrd"));
    QCOMPARE(w.renderer()->bvh().leafSize(), 8);  // the load built it with the size asked for
    QCOMPARE(errors.count(), 1);
  }

  // A BVH build that fails keeps the BVH in use, and the panel and the window go back to its
  // leaf size, so the next load and build use a size that works.
  void aFailedBvhRebuildKeepsTheLeafSizeInUse() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(test::showSample(w, 800, 600));
    QSignalSpy errors(&w, &MainWindow::errorShown);
    auto* leaf = w.settingsPanel()->findChild<QComboBox*>("leafSize");
    QVERIFY(leaf);
    const int inUse = w.renderer()->bvh().leafSize();
    // The panel offers only sizes that build: one the BVH refuses makes a build that fails.
    leaf->addItem("100", 100);
    leaf->setCurrentIndex(leaf->count() - 1);
    QCOMPARE(w.state(), WindowState::RebuildingBvh);
    QTRY_COMPARE_WITH_TIMEOUT(w.state(), WindowState::Ready, 30000);
    QCOMPARE(errors.count(), 1);
    QVERIFY2(errors.at(0).at(0).toString().startsWith("Could not rebuild the BVH: leaf size = 100"),
             qPrintable(errors.at(0).at(0).toString()));
    QCOMPARE(w.renderer()->bvh().leafSize(), inUse);
    QCOMPARE(leaf->currentData().toInt(), inUse);
    QCOMPARE(w.settingsPanel()->settings().leafSize, inUse);
    // The next file opens, its BVH built with the size in use.
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    w.openPath(writeSphere(dir, "next.nrrd"));
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1 || errors.count() > 1, 30000);
    QCOMPARE(errors.count(), 1);
    QCOMPARE(w.renderer()->bvh().leafSize(), inUse);
  }

  void aBvhRebuildIsCancelledFromTheStatusBar() {
    MainWindow w;
    QVERIFY(test::showSample(w, 800, 600));
    QSignalSpy errors(&w, &MainWindow::errorShown);
    auto* leaf = w.settingsPanel()->findChild<QComboBox*>("leafSize");
    auto* cancel = w.findChild<QPushButton*>("cancelLoad");
    QVERIFY(leaf && cancel);
    const int inUse = w.renderer()->bvh().leafSize();
    QVERIFY(inUse != 2);
    // The sample at leaf size 2 is a build of over two million leaves: Cancel comes first.
    leaf->setCurrentIndex(leaf->findData(2));
    QCOMPARE(w.state(), WindowState::RebuildingBvh);
    QVERIFY(cancel->isVisible());
    QTest::mouseClick(cancel, Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(w.state(), WindowState::Ready, 30000);
    QVERIFY(!cancel->isVisible());
    QCOMPARE(errors.count(), 0);  // cancelled, not failed
    QCOMPARE(w.renderer()->bvh().leafSize(), inUse);
    QCOMPARE(leaf->currentData().toInt(), inUse);
  }

  void droppedFileOpens() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(test::showSample(w, 700, 500));
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    test::dropOn(w, writeSphere(dir, "dropped.nrrd"));
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QCOMPARE(volumeName(w), QString("dropped.nrrd"));
  }

  void aVolumeTheSimdKernelsCannotMarchSaysSoInTheOverlay() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(showWindow(w, 700, 500));
    const QString thin = dir.filePath("thin.nrrd");
    writeNrrd(generateVolume(ProceduralKind::Sphere, {1, 24, 24}, VoxelType::UInt8),
              thin.toStdString());
    openAndConverge(w, thin);
    if (QTest::currentTestFailed()) return;
    QTRY_VERIFY_WITH_TIMEOUT(w.view()->overlayWarning().contains("renders with the scalar kernel"),
                             10000);
    openAndConverge(w, writeSphere(dir, "sphere.nrrd"));
    if (QTest::currentTestFailed()) return;
    QTRY_VERIFY_WITH_TIMEOUT(w.view()->overlayWarning().isEmpty(), 10000);
  }

  void sessionRoundTripRendersTheIdenticalImage() {
    QTemporaryDir dir;
    const QString path = dir.filePath("scene.voxplore");
    QImage first;
    {
      MainWindow w;
      QVERIFY(test::showSample(w, 900, 640));
      orbitByMouse(w, -100, 35);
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
    QVERIFY(test::showSample(w, 700, 500));
    orbitByMouse(w, 60, 25);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    const QString shot = dir.filePath("shot.png");
    QSignalSpy done(&w, &MainWindow::exportFinished);
    w.exportScreenshot(shot, 320, 200, false);
    QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 60000);
    QVERIFY2(done.at(0).at(0).toBool(), qPrintable(done.at(0).at(1).toString()));
    QVERIFY2(w.statusMessage().contains("Exported shot.png"), qPrintable(w.statusMessage()));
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
    // A screenshot that cannot be written says why.
    w.exportScreenshot(dir.filePath("no/such/folder/shot.png"), 64, 64, false);
    QTRY_VERIFY_WITH_TIMEOUT(done.count() == 2, 60000);
    QVERIFY(!done.at(1).at(0).toBool());
    QCOMPARE(w.lastError(), done.at(1).at(1).toString());
  }

  // An export whose render cannot start (no threads or memory left) fails in one sentence at
  // once, and the next export works: the failed one is not left running.
  void aScreenshotThatCannotStartRenderingSaysWhyAndTheNextOneWorks() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(test::showSample(w, 700, 500));
    QSignalSpy done(&w, &MainWindow::exportFinished);
    const QString shot = dir.filePath("shot.png");
    {
      const test::ThreadsCannotStart noThreads;
      w.exportScreenshot(shot, 64, 64, false);
    }
    QCOMPARE(done.count(), 1);
    QVERIFY(!done.at(0).at(0).toBool());
    const QString message = done.at(0).at(1).toString();
    QVERIFY2(message.startsWith("the screenshot cannot be rendered: ") && !message.contains('\n'),
             qPrintable(message));
    QCOMPARE(w.lastError(), message);
    QVERIFY(!QFileInfo::exists(shot));
    w.exportScreenshot(shot, 64, 64, false);
    QTRY_VERIFY_WITH_TIMEOUT(done.count() == 2, 60000);
    QVERIFY2(done.at(1).at(0).toBool(), qPrintable(done.at(1).at(1).toString()));
    QVERIFY(QFileInfo::exists(shot));
  }

  // A screenshot that cannot be written (a full disk) fails in one sentence, leaves an earlier
  // file of that name byte for byte as it was, and creates no file where there was none.
  void aFullDiskFailsTheScreenshotInOneSentenceAndKeepsTheEarlierFile() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(test::showSample(w, 700, 500));
    const QString shot = dir.filePath("shot.png");
    QSignalSpy done(&w, &MainWindow::exportFinished);
    w.exportScreenshot(shot, 320, 200, false);
    QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 60000);
    QVERIFY2(done.at(0).at(0).toBool(), qPrintable(done.at(0).at(1).toString()));
    const QByteArray earlier = test::fileBytes(shot);
    QVERIFY(!earlier.isEmpty());
    orbitByMouse(w, 40, 10);  // another image, so a rewrite of the file would show
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    {
      const test::FileSizeLimit full(rlim_t(earlier.size() / 4));  // the image needs more
      w.exportScreenshot(shot, 320, 200, false);
      QTRY_VERIFY_WITH_TIMEOUT(done.count() == 2, 60000);
      w.exportScreenshot(dir.filePath("new.png"), 320, 200, false);
      QTRY_VERIFY_WITH_TIMEOUT(done.count() == 3, 60000);
    }
    QVERIFY(!done.at(1).at(0).toBool());
    QCOMPARE(done.at(1).at(1).toString(),
             QString("shot.png: cannot write (File too large); the earlier file is unchanged"));
    QVERIFY(!done.at(2).at(0).toBool());
    QCOMPARE(done.at(2).at(1).toString(),
             QString("new.png: cannot write (File too large); the file was not created"));
    QCOMPARE(w.lastError(), done.at(2).at(1).toString());
    QVERIFY(test::fileBytes(shot) == earlier);
    QCOMPARE(test::folderEntries(dir.path()), QStringList{"shot.png"});  // nothing else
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

  // Loads and BVH builds run on the loader's own threads. Qt's global pool is shared (the
  // dataset browser's header reads, the screenshot writer, Qt's raster painting): held up there,
  // by a slow disk say, it must not hold up a load. The loader alone, with no window shown,
  // since painting would wait for the pool too.
  void loadsNeverWaitForTheSharedThreadPool() {
    QTemporaryDir dir;
    const QString sphere = writeSphere(dir, "sphere.nrrd");
    test::GlobalPoolHeld held;
    QVERIFY(held.holding());
    app::VolumeLoader loader;
    QString error = "no result";
    const std::shared_ptr<Volume> volume = loadThrough(loader, sphere, &error);
    QVERIFY2(volume, qPrintable(error));
    int leafSize = 0;
    connect(&loader, &app::VolumeLoader::rebuilt, this,
            [&](std::shared_ptr<FastRenderer> r, const QString&) {
              leafSize = r ? r->bvh().leafSize() : -1;
            });
    loader.rebuild(volume, 4);
    QTRY_VERIFY_WITH_TIMEOUT(leafSize != 0, 30000);
    QCOMPARE(leafSize, 4);
  }

  // Before its voxels are read, a load says what the volume will take: the voxels, and the
  // BVH and tables the budget counts with them.
  void aLoadSaysWhatTheVolumeWillTakeBeforeReadingIt() {
    QTemporaryDir dir;
    const QString sphere = writeSphere(dir, "sized.nrrd", 24);
    app::VolumeLoader loader;
    QSignalSpy sized(&loader, &app::VolumeLoader::sized);
    QString error = "no result";
    std::shared_ptr<Volume> volume = loadThrough(loader, sphere, &error);
    QVERIFY2(volume, qPrintable(error));
    QTRY_COMPARE_WITH_TIMEOUT(sized.count(), 1, 10000);
    const Dims d = volume->dims();
    QCOMPARE(sized.at(0).at(0).toString(),
             QString("%1 x %2 x %3 uint8: %4 of voxels + %5 for the BVH and tables")
                 .arg(d[0])
                 .arg(d[1])
                 .arg(d[2])
                 .arg(QString::fromStdString(formatBytes(double(volume->bytes()))),
                      QString::fromStdString(formatBytes(double(rendererBytesFor(d))))));
    // The built-in sample has no file to read a header of.
    QVERIFY2(loadThrough(loader, kBuiltinSamplePath, &error), qPrintable(error));
    QCOMPARE(sized.count(), 1);
  }

  void aSupersededLoadIsDroppedWithoutWaiting() {
    QTemporaryDir dir;
    const QString nrrd = writeSphere(dir, "second.nrrd", 20);
    MainWindow w;
    QVERIFY(showWindow(w, 700, 500));
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    QSignalSpy errors(&w, &MainWindow::errorShown);
    w.openPath(kBuiltinSamplePath);
    w.openPath(nrrd);  // at once: the first load is superseded
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QCOMPARE(volumeName(w), QString("second.nrrd"));
    // The superseded load ends too (stopped, or done before it was told), and is dropped.
    QTRY_COMPARE_WITH_TIMEOUT(w.loader()->jobsEnded(), 2, 60000);
    QCOMPARE(loaded.count(), 1);
    QCOMPARE(volumeName(w), QString("second.nrrd"));
    QCOMPARE(errors.count(), 0);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
  }

  // Edits made while a load runs are edits of the session shown: when the load fails or is
  // cancelled that session stays, and quitting or opening another file asks to save it.
  void editsDuringALoadThatFailsOrIsCancelledAreKeptAsUnsaved() {
    QTemporaryDir dir;
    const QString broken = dir.filePath("short.nrrd");
    {
      QFile f(broken);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("NRRD0004\ntype: uint8\ndimension: 3\nsizes: 9 9 9\nencoding: raw\n\n");
    }
    const QString stalled = writeHdf5OnAFifo(dir);
    QVERIFY(!stalled.isEmpty());
    const QString other = writeSphere(dir, "other.nrrd");
    MainWindow w;
    QVERIFY(test::showSample(w, 800, 600));
    QVERIFY(!w.isWindowModified());
    QSignalSpy errors(&w, &MainWindow::errorShown);
    // A load that fails (its result comes only once this test yields to the event loop).
    w.openPath(broken);
    QCOMPARE(w.state(), WindowState::Loading);
    w.lightingPanel()->spin("kd")->setValue(0.55);
    QTRY_COMPARE_WITH_TIMEOUT(errors.count(), 1, 30000);
    QCOMPARE(w.state(), WindowState::Ready);
    QCOMPARE(w.session().frame.lighting.kd, 0.55);
    QVERIFY(w.isWindowModified());
    expectQuitAndOpenAsk(w, other);
    // A load cancelled while it waits for its data.
    QVERIFY(w.saveSessionTo(dir.filePath("s.voxplore")));
    QVERIFY(!w.isWindowModified());
    w.openVolume(stalled, "/d");
    QCOMPARE(w.state(), WindowState::Loading);
    w.lightingPanel()->spin("kd")->setValue(0.65);
    auto* cancelLoad = w.findChild<QPushButton*>("cancelLoad");
    QVERIFY(cancelLoad && cancelLoad->isVisible());
    QTest::mouseClick(cancelLoad, Qt::LeftButton);
    QTRY_COMPARE_WITH_TIMEOUT(w.state(), WindowState::Ready, 30000);
    QCOMPARE(w.statusMessage(), QString("Loading cancelled"));
    QCOMPARE(QString::fromStdString(w.session().volume.path), QString(kBuiltinSamplePath));
    QCOMPARE(w.session().frame.lighting.kd, 0.65);
    QVERIFY(w.isWindowModified());
    expectQuitAndOpenAsk(w, other);
    QCOMPARE(errors.count(), 1);  // the cancelled load is no error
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
    QVERIFY(test::showSample(w, 640, 480));
    QSignalSpy errors(&w, &MainWindow::errorShown);
    w.openPath(bad);
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 1, 60000);
    const QString message = errors.at(0).at(0).toString();
    QVERIFY2(message.contains("broken.nrrd"), qPrintable(message));
    QVERIFY(!message.contains('\n'));
    // Still the sample, still rendering.
    QCOMPARE(QString::fromStdString(w.session().volume.path), QString(kBuiltinSamplePath));
    orbitByMouse(w, 25, 0);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
    const auto discard = test::answerUnsaved(QMessageBox::Discard);  // the orbit is unsaved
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

  void unsavedChangesAreOfferedBeforeAnyOpen() {
    QTemporaryDir dir;
    const QString a = writeSphere(dir, "a.nrrd"), b = writeSphere(dir, "b.nrrd", 20);
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    openAndConverge(w, a);
    if (QTest::currentTestFailed()) return;
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    // Not modified: nothing is asked.
    {
      const auto cancel = test::answerUnsaved(QMessageBox::Cancel);
      w.openPath(b);
      QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
      QCOMPARE(cancel->asked, 0);
    }
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    // Modified: Cancel keeps everything, on every path that opens a file.
    w.lightingPanel()->spin("kd")->setValue(0.55);
    QVERIFY(w.isWindowModified());
    {
      const auto cancel = test::answerUnsaved(QMessageBox::Cancel);
      w.openPath(a);                           // File > Open, the command line
      emit w.browser()->openRequested(a, {});  // the dataset browser and recent files
      test::dropOn(w, a);                      // a drop
      QTRY_COMPARE_WITH_TIMEOUT(cancel->asked, 3, 30000);
      QVERIFY2(cancel->text.contains("a.nrrd"), qPrintable(cancel->text));
      QTest::qWait(200);
      QCOMPARE(loaded.count(), 1);
      QCOMPARE(volumeName(w), QString("b.nrrd"));
      QVERIFY(w.isWindowModified());
      QCOMPARE(w.session().frame.lighting.kd, 0.55);
    }
    // Save writes the titled session first, then opens.
    const QString session = dir.filePath("s.voxplore");
    QVERIFY(w.saveSessionTo(session));
    w.lightingPanel()->spin("kd")->setValue(0.65);
    {
      const auto save = test::answerUnsaved(QMessageBox::Save);
      w.openPath(a);
      QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 2, 60000);
      QCOMPARE(save->asked, 1);
    }
    QCOMPARE(loadSession(session.toStdString()).frame.lighting.kd, 0.65);
    QCOMPARE(volumeName(w), QString("a.nrrd"));
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    // Discard opens without saving; a session opens the same way.
    w.lightingPanel()->spin("kd")->setValue(0.75);
    {
      const auto discard = test::answerUnsaved(QMessageBox::Discard);
      w.openPath(session);
      QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 3, 60000);
      QCOMPARE(discard->asked, 1);
    }
    QCOMPARE(w.session().frame.lighting.kd, 0.65);
    QVERIFY(!w.isWindowModified());
  }

  void statusErrorsClearAfterALaterSuccess() {
    QTemporaryDir dir;
    MainWindow w;
    QVERIFY(test::showSample(w, 800, 600));
    // A transfer function that cannot be read, then one that can.
    const QString bad = dir.filePath("bad.json"), good = dir.filePath("good.json");
    {
      QFile f(bad);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("{");
    }
    saveTransferFunction(preset("viridis", 0, 1), good.toStdString());
    QVERIFY(!w.tfToolbar()->loadFrom(bad));
    QVERIFY2(w.statusMessage().contains("bad.json"), qPrintable(w.statusMessage()));
    QVERIFY(w.tfToolbar()->loadFrom(good));
    QVERIFY2(!w.statusMessage().contains("bad.json"), qPrintable(w.statusMessage()));
    // No frame is refused any more (every step is bounded, docs/rendering-model.md, section
    // 8); a step finer than the volume allows is raised, and the settings and the overlay say
    // so until the step is one the volume takes as given.
    QDoubleSpinBox* step = w.settingsPanel()->stepBox();
    step->setValue(0.001);  // the sample's floor is 0.0017: 128^3 voxels' diagonal / 2^17
    QVERIFY2(w.settingsPanel()->stepNote().contains("is finer than this volume allows"),
             qPrintable(w.settingsPanel()->stepNote()));
    QTRY_VERIFY_WITH_TIMEOUT(w.view()->overlayWarning().contains("rendering at step"), 10000);
    step->setValue(0.5);
    QVERIFY(w.settingsPanel()->stepNote().isEmpty());
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QTRY_VERIFY_WITH_TIMEOUT(w.view()->overlayWarning().isEmpty(), 10000);
  }
};

std::unique_ptr<QObject> voxplore::test::makeWindowTests() {
  return std::make_unique<WindowTests>();
}

#include "gui_window_test.moc"
