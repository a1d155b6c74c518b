// Files and what the window remembers about them: the autosave (written off the UI thread) and
// its recovery, raw files opened through the import dialog and remembered, recent files, the
// dataset browser's folder, and the scale bar's unit.
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTemporaryDir>
#include <atomic>
#include <chrono>
#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "../io/netcdf_writer.h"
#include "autosave.h"
#include "dataset_browser.h"
#include "dicom_writer.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "lighting_panel.h"
#include "procedural/procedural.h"
#include "raw_import_dialog.h"

using namespace voxplore;
using test::converged;
using test::freshImage;
using test::openAndConverge;
using test::showWindow;
using voxplore::app::MainWindow;

namespace {

/// A uint16 ramp volume of nx x ny x nz voxels as raw little-endian bytes, after `header`
/// bytes.
QByteArray rawRamp(int nx, int ny, int nz, int header = 0) {
  QByteArray bytes(header, 'H');
  for (int i = 0; i < nx * ny * nz; ++i) {
    const auto v = std::uint16_t((i * 37) % 4000);
    bytes.append(char(v & 0xff));
    bytes.append(char(v >> 8));
  }
  return bytes;
}

void writeBytes(const QString& path, const QByteArray& bytes) {
  QFile f(path);
  QVERIFY(f.open(QIODevice::WriteOnly));
  QVERIFY(f.write(bytes) == bytes.size());
}

/// The process's working directory is `path` while this lives, the one before again after.
class WorkingDirectory {
 public:
  explicit WorkingDirectory(const QString& path) : saved_(QDir::currentPath()) {
    QDir::setCurrent(path);
  }
  ~WorkingDirectory() { QDir::setCurrent(saved_); }
  WorkingDirectory(const WorkingDirectory&) = delete;
  WorkingDirectory& operator=(const WorkingDirectory&) = delete;

 private:
  QString saved_;
};

/// The raw import dialog once it is open.
widgets::RawImportDialog* rawDialog(const MainWindow& w) {
  for (auto* d : w.findChildren<widgets::RawImportDialog*>())
    if (d->isVisible()) return d;
  return nullptr;
}

}  // namespace

class FileTests : public QObject {
  Q_OBJECT

 private slots:
  void init() {
    test::failOnWarnings();
    QSettings().clear();  // each test starts with nothing remembered
  }

  void autosaveWritesOffTheUiThreadAndIsRecovered() {
    QFile::remove(MainWindow::autosavePath());
    QImage before;
    Session saved;
    {
      MainWindow w;
      QVERIFY(test::showSample(w, 800, 600));
      QVERIFY(!w.autosave());  // nothing modified yet
      const QPoint c = w.view()->rect().center();
      test::drag(w.view(), Qt::LeftButton, Qt::NoModifier, c, c + QPoint(-150, 50));
      w.lightingPanel()->spin("kd")->setValue(0.9);
      QVERIFY(w.autosave());
      // The file appears, complete, written by the autosave thread, not this one.
      QTRY_VERIFY_WITH_TIMEOUT(QFileInfo::exists(MainWindow::autosavePath()), 30000);
      w.autosaver()->waitForWrites();
      const std::thread::id writer = w.autosaver()->lastWriterThread();
      QVERIFY(writer != std::thread::id());
      QVERIFY(writer != std::this_thread::get_id());
      saved = loadSession(MainWindow::autosavePath().toStdString());
      QCOMPARE(saved.frame.lighting.kd, 0.9);
      QCOMPARE(saved.frame.camera.eye, w.session().frame.camera.eye);
      // Several saves in a row: the file ends with the newest.
      for (double kd : {0.8, 0.7, 0.6}) {
        w.lightingPanel()->spin("kd")->setValue(kd);
        QVERIFY(w.autosave());
      }
      w.autosaver()->waitForWrites();
      QCOMPARE(loadSession(MainWindow::autosavePath().toStdString()).frame.lighting.kd, 0.6);
      QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
      before = w.view()->frameImage();
      w.lightingPanel()->spin("kd")->setValue(0.55);
      QVERIFY(w.autosave());
      // The window is destroyed without closing, as in a crash, with a write just queued:
      // the destruction waits for it.
    }
    const Session last = loadSession(MainWindow::autosavePath().toStdString());
    QCOMPARE(last.frame.lighting.kd, 0.55);
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    QVERIFY(w.autosaver()->hasRecovery());
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    w.recoverAutosave();
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.session().frame.lighting.kd, 0.55);
    QVERIFY(w.isWindowModified());  // recovered work is unsaved until the user saves it
    QVERIFY(w.sessionPath().isEmpty());
    w.lightingPanel()->spin("kd")->setValue(0.6);  // the image of before
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.view()->frameImage(), before);
    // Closing cleanly (discarding the unsaved work) removes the autosave.
    const auto discard = test::answerUnsaved(QMessageBox::Discard);
    QVERIFY(w.close());
    QCOMPARE(discard->asked, 1);
    w.autosaver()->waitForWrites();  // the removal runs on the autosave thread
    QVERIFY(!QFileInfo::exists(MainWindow::autosavePath()));
  }

  // An autosave that cannot be written (a full disk) says why in one sentence in the status bar,
  // shown as an error, and leaves the last autosave byte for byte as it was.
  void aFullDiskFailsTheAutosaveInOneSentenceAndKeepsTheLastOne() {
    const QString path = MainWindow::autosavePath();
    QFile::remove(path);
    {
      MainWindow w;
      QVERIFY(test::showSample(w, 800, 600));
      w.lightingPanel()->spin("kd")->setValue(0.9);
      QVERIFY(w.autosave());
      w.autosaver()->waitForWrites();
      const QByteArray earlier = test::fileBytes(path);
      QVERIFY(!earlier.isEmpty());
      const QStringList entries = test::folderEntries(QFileInfo(path).path());
      QSignalSpy failed(w.autosaver(), &app::Autosave::failed);
      w.lightingPanel()->spin("kd")->setValue(0.8);
      {
        const test::FileSizeLimit full(rlim_t(earlier.size() / 4));  // the session needs more
        QVERIFY(w.autosave());
        w.autosaver()->waitForWrites();
      }
      QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 1, 10000);
      const QString sentence =
          "autosave.voxplore: cannot write (File too large); the earlier file is unchanged";
      QCOMPARE(failed.at(0).at(0).toString(), sentence);
      const auto* status = w.findChild<QLabel*>("statusText");
      QVERIFY(status);
      QCOMPARE(status->text(), "Autosave failed: " + sentence);
      QCOMPARE(status->toolTip(), status->text());  // the whole sentence
      QVERIFY2(status->styleSheet().contains("color"), "not shown as an error");
      QVERIFY(test::fileBytes(path) == earlier);
      QCOMPARE(test::folderEntries(QFileInfo(path).path()), entries);  // no temporary file left
      // The next autosave that works clears the message.
      QVERIFY(w.autosave());
      w.autosaver()->waitForWrites();
      QTRY_VERIFY_WITH_TIMEOUT(w.statusMessage().isEmpty(), 10000);
      QCOMPARE(loadSession(path.toStdString()).frame.lighting.kd, 0.8);
    }
    QFile::remove(path);
  }

  // Saving the session (and closing) discards the autosave without waiting for a write in
  // flight (the disk may be slow), and the file that write makes is removed after it.
  void discardingTheAutosaveNeverWaitsForAWriteInFlight() {
    const QString path = MainWindow::autosavePath();
    QFile::remove(path);
    QTemporaryDir dir;
    std::promise<void> release;
    const std::shared_future<void> released = release.get_future().share();
    std::atomic<bool> writing{false}, written{false};
    MainWindow w;
    QVERIFY(test::showSample(w, 800, 600));
    // A write held in flight until the test lets it go (or a generous while, so that a window
    // that waits for it fails this test rather than hanging it).
    w.autosaver()->setBeforeWrite([&] {
      writing = true;
      released.wait_for(std::chrono::seconds(20));
      written = true;
    });
    w.lightingPanel()->spin("kd")->setValue(0.9);
    QVERIFY(w.autosave());
    QTRY_VERIFY_WITH_TIMEOUT(writing, 10000);
    QVERIFY(w.saveSessionTo(dir.filePath("s.voxplore")));  // discards the autosave
    QVERIFY2(!written, "saving waited for the autosave write in flight");
    release.set_value();
    w.autosaver()->waitForWrites();
    QVERIFY(written);
    QVERIFY2(!QFileInfo::exists(path), "the write in flight brought the autosave file back");
    w.autosaver()->setBeforeWrite({});
  }

  void anotherInstanceOwnsTheAutosave() {
    MainWindow first;
    QVERIFY(showWindow(first, 640, 480));
    MainWindow second;
    QVERIFY(showWindow(second, 640, 480));
    QVERIFY(first.autosaver()->owns());
    QVERIFY(!second.autosaver()->owns());
    openAndConverge(second, kBuiltinSamplePath);
    second.lightingPanel()->spin("kd")->setValue(0.3);
    QVERIFY(!second.autosave());  // never writes the file the first instance owns
  }

  void rawFileOpensThroughTheImportDialogAndIsRemembered() {
    QTemporaryDir dir;
    const QString path = dir.filePath("ramp_24x20x16_uint16.raw");
    writeBytes(path, rawRamp(24, 20, 16));
    MainWindow w;
    QVERIFY(showWindow(w, 900, 640));
    // The browser says what the file is, in the user's words, not the command line's.
    QSignalSpy shown(w.browser(), &widgets::DatasetBrowser::infoShown);
    w.browser()->select(path);
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() == 1, 30000);
    QVERIFY2(w.browser()->infoText().contains("without a header") &&
                 w.browser()->infoText().contains("24 x 20 x 16 uint16") &&
                 !w.browser()->infoText().contains("--raw"),
             qPrintable(w.browser()->infoText()));
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    QSignalSpy errors(&w, &MainWindow::errorShown);
    w.openPath(path);
    widgets::RawImportDialog* d = nullptr;
    QTRY_VERIFY_WITH_TIMEOUT((d = rawDialog(w)) != nullptr, 10000);
    QCOMPARE(errors.count(), 0);  // no "needs --raw" any more
    // Filled in from the name; the spacing is the user's.
    QCOMPARE(d->descriptor().dims, (Dims{24, 20, 16}));
    QCOMPARE(d->descriptor().type, FileType::UInt16);
    QVERIFY(d->acceptable());
    d->spacingBox(2)->setValue(2.5);
    d->okButton()->click();
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QCOMPARE(w.session().volume.raw->dims, (Dims{24, 20, 16}));
    QCOMPARE(w.session().volume.raw->spacing.z, 2.5);
    QCOMPARE(w.view()->frameImage(), freshImage(w));
    // The session keeps the layout: it reopens without asking.
    const QString session = dir.filePath("raw.voxplore");
    QVERIFY(w.saveSessionTo(session));
    QCOMPARE(loadSession(session.toStdString()).volume.raw->spacing.z, 2.5);
    // Opening the file again offers the layout used last time, from every path.
    QSignalSpy loaded2(&w, &MainWindow::volumeLoaded);
    emit w.browser()->openRequested(path, {});  // the dataset browser, recent files
    QTRY_VERIFY_WITH_TIMEOUT((d = rawDialog(w)) != nullptr, 10000);
    QCOMPARE(d->descriptor().spacing.z, 2.5);
    d->reject();
    QTRY_VERIFY_WITH_TIMEOUT(rawDialog(w) == nullptr, 10000);
    test::dropOn(w, path);  // a drop
    QTRY_VERIFY_WITH_TIMEOUT((d = rawDialog(w)) != nullptr, 10000);
    QCOMPARE(d->descriptor().spacing.z, 2.5);
    d->reject();
    QTest::qWait(100);
    QCOMPARE(loaded2.count(), 0);  // cancelled: nothing opened
    // A file too small for its name's layout: Open stays disabled.
    const QString small = dir.filePath("cut_24x20x16_uint16.raw");
    writeBytes(small, rawRamp(24, 20, 15));
    w.openPath(small);
    QTRY_VERIFY_WITH_TIMEOUT((d = rawDialog(w)) != nullptr, 10000);
    QVERIFY(!d->acceptable());
    d->okButton()->click();  // disabled: nothing happens
    QVERIFY(rawDialog(w) == d);
    d->dimBox(2)->setValue(15);
    QVERIFY(d->acceptable());
    d->okButton()->click();
    QTRY_VERIFY_WITH_TIMEOUT(loaded2.count() == 1, 60000);
    QCOMPARE(w.renderer()->volume().dims(), (Dims{24, 20, 15}));
    // A layout given without the dialog (the command line's --raw) is remembered the same way.
    RawDescriptor given = w.session().volume.raw.value();
    given.spacing.z = 3.0;
    w.openVolume(small, {}, given);
    QTRY_VERIFY_WITH_TIMEOUT(loaded2.count() == 2, 60000);
    w.openPath(small);
    QTRY_VERIFY_WITH_TIMEOUT((d = rawDialog(w)) != nullptr, 10000);
    QCOMPARE(d->descriptor().spacing.z, 3.0);
    QCOMPARE(d->descriptor().dims, (Dims{24, 20, 15}));
    d->reject();
  }

  void aTextFileIsRefusedWithOneSentenceAndNoImportDialog() {
    QTemporaryDir dir;
    const QString path = dir.filePath("readme.txt");
    writeBytes(path, QByteArray("Scanned on Tuesday.\nVoxel size 0.5 mm.\n").repeated(40));
    MainWindow w;
    QVERIFY(showWindow(w, 700, 500));
    QSignalSpy errors(&w, &MainWindow::errorShown);
    w.openPath(path);
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 1, 60000);
    QVERIFY2(errors.at(0).at(0).toString().contains("readme.txt: not a format Voxplore opens"),
             qPrintable(errors.at(0).at(0).toString()));
    QVERIFY(rawDialog(w) == nullptr);
  }

  void rawFileWithAHeaderOpens() {
    QTemporaryDir dir;
    const QString path = dir.filePath("scan_16x16x8_uint16.dat");
    writeBytes(path, rawRamp(16, 16, 8, 100));
    MainWindow w;
    QVERIFY(showWindow(w, 700, 500));
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    w.openPath(path);
    widgets::RawImportDialog* d = nullptr;
    QTRY_VERIFY_WITH_TIMEOUT((d = rawDialog(w)) != nullptr, 10000);
    QCOMPARE(d->descriptor().headerBytes, std::uint64_t(100));  // the extra bytes, a header
    d->okButton()->click();
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QCOMPARE(w.session().volume.raw->headerBytes, std::uint64_t(100));
    // The header is skipped: the first voxel is the ramp's first value.
    const Volume& v = w.renderer()->volume();
    QCOMPARE(v.at(0, 0, 0), 0.0);
    QCOMPARE(v.at(1, 0, 0), 37.0);
  }

  void recentFilesAreCanonicalAndListedOnce() {
    QTemporaryDir dir;
    QDir(dir.path()).mkdir("sub");
    writeNrrd(generateVolume(ProceduralKind::Sphere, {16, 16, 16}, VoxelType::UInt8),
              dir.filePath("v.nrrd").toStdString());
    QFile::link(dir.filePath("v.nrrd"), dir.filePath("link.nrrd"));
    // An old list with a file twice is cleaned up.
    QSettings().setValue("recentFiles",
                         QStringList{dir.filePath("v.nrrd"), dir.filePath("sub/../v.nrrd")});
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    {
      const WorkingDirectory cd(dir.path());  // restored also when a check below fails
      for (const QString& p : {QString("v.nrrd"), dir.filePath("v.nrrd"),
                               dir.filePath("sub/../v.nrrd"), dir.filePath("link.nrrd")}) {
        QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
        w.openPath(p);
        QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
      }
    }
    const QStringList recent = QSettings().value("recentFiles").toStringList();
    const QString canonical = QFileInfo(dir.filePath("v.nrrd")).canonicalFilePath();
    QCOMPARE(recent, QStringList{canonical});
    auto* list = w.browser()->findChild<QListWidget*>("recent");
    QCOMPARE(list->count(), 1);
  }

  void datasetBrowserFollowsTheOpenedFile() {
    QTemporaryDir a, b;
    const QString fa = a.filePath("a.nrrd"), fb = b.filePath("b.nrrd");
    for (const QString& p : {fa, fb})
      writeNrrd(generateVolume(ProceduralKind::Sphere, {16, 16, 16}, VoxelType::UInt8),
                p.toStdString());
    {
      MainWindow w;
      QVERIFY(showWindow(w, 800, 600));
      QCOMPARE(w.browser()->root(), QDir::currentPath());  // nothing opened before
      openAndConverge(w, fa);
      QCOMPARE(w.browser()->root(), QFileInfo(fa).canonicalPath());
      openAndConverge(w, fb);
      QCOMPARE(w.browser()->root(), QFileInfo(fb).canonicalPath());
    }
    // The next run starts in the folder of the last file opened.
    MainWindow w;
    QCOMPARE(w.browser()->root(), QFileInfo(fb).canonicalPath());
  }

  void aFileCutShortWhileOpenIsSaidOnce() {
    // The voxels of an uncompressed file are its mapped pages: cut short beneath the window,
    // the next reads find zeros, not a SIGBUS, and the window says so once.
    QTemporaryDir dir;
    QByteArray voxels;
    for (int i = 0; i < 64 * 64 * 64; ++i) voxels.append(char(i % 251));
    const QString mhd = dir.filePath("cut.mhd");
    writeBytes(dir.filePath("cut.raw"), voxels);
    writeBytes(mhd,
               "ObjectType = Image\nNDims = 3\nDimSize = 64 64 64\nElementType = MET_UCHAR\n"
               "ElementDataFile = cut.raw\n");
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    openAndConverge(w, mhd);
    QVERIFY(w.renderer()->volume().mapped());
    QSignalSpy errors(&w, &MainWindow::errorShown);
    QVERIFY(QFile::resize(dir.filePath("cut.raw"), 4096));
    QTRY_VERIFY_WITH_TIMEOUT(errors.count() == 1, 20000);
    QCOMPARE(errors.at(0).at(0).toString(),
             QString("cut.raw: the file was cut short while open (its missing voxels read as "
                     "zero); reopen it to see what it holds now"));
    w.view()->setFocus();
    QTest::keyClick(w.view(), Qt::Key_Left);  // a new frame reads the zero pages
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    QTest::qWait(2500);
    QCOMPARE(errors.count(), 1);  // said once
  }

  void metaImageOpensWithItsOrientationNoteInTheStatus() {
    QVERIFY(widgets::DatasetBrowser::nameFilters().contains("*.mhd"));
    QVERIFY(widgets::DatasetBrowser::nameFilters().contains("*.mha"));
    QTemporaryDir dir;
    QByteArray voxels;
    for (int i = 0; i < 512; ++i) voxels.append(char(i % 200));
    writeBytes(dir.filePath("scan.raw"), voxels);
    const QString mhd = dir.filePath("scan.mhd");
    writeBytes(mhd,
               "ObjectType = Image\nNDims = 3\nDimSize = 8 8 8\nElementSpacing = 0.5 0.5 1\n"
               "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nElementType = MET_UCHAR\n"
               "ElementDataFile = scan.raw\n");
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    openAndConverge(w, mhd);
    const Volume& v = w.renderer()->volume();
    QCOMPARE(v.dims(), (Dims{8, 8, 8}));
    QCOMPARE(v.at(1, 0, 0), 1.0);
    QCOMPARE(v.spacing(), glm::dvec3(0.5, 0.5, 1));
    QCOMPARE(QString::fromStdString(w.session().volume.path), mhd);
    // A quarter turn about z: applied as the volume's rotation, the voxels in file order.
    QVERIFY(v.oriented());
    QVERIFY2(w.statusMessage().contains("scan.mhd: 8 x 8 x 8 uint8"),
             qPrintable(w.statusMessage()));
  }

  void netcdfVariablesAreListedInTheBrowserAndOneOpens() {
    QVERIFY(widgets::DatasetBrowser::nameFilters().contains("*.nc"));
    QTemporaryDir dir;
    const QString nc = dir.filePath("climate.nc");
    test::NcSpec spec = test::ncSmall(NC_FLOAT);
    test::NcVarSpec salinity = spec.vars[0];
    salinity.name = "salinity";
    for (double& x : salinity.values) x = 35 - x / 100;
    spec.vars.push_back(salinity);
    test::writeNetcdf(nc.toStdString(), spec, NC_NETCDF4);
    MainWindow w;
    QVERIFY(showWindow(w, 900, 640));
    widgets::DatasetBrowser* b = w.browser();
    QSignalSpy shown(b, &widgets::DatasetBrowser::infoShown);
    b->select(nc);
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() == 1, 30000);
    QVERIFY2(b->infoText().contains("NetCDF"), qPrintable(b->infoText()));
    QCOMPARE(b->datasetCount(), 2);
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    emit b->openRequested(nc, "salinity");
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 30000);
    QCOMPARE(QString::fromStdString(w.session().volume.dataset), QString("salinity"));
    QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
    const Volume& v = w.renderer()->volume();
    QCOMPARE(v.dims(), (Dims{5, 4, 3}));
    QCOMPARE(float(v.at(4, 3, 2)), float(35 - 2.34));
  }

  void aDicomFolderListsItsSeriesAndOpensTheOneChosen() {
    QTemporaryDir dir;
    test::DicomSpec ct;
    ct.slope = 1;
    ct.intercept = -1024;
    ct.seriesDescription = "abdomen";
    test::writeDicomSeries(dir.path().toStdString(), ct, 4, 1.5, {0, 0, 0}, 100, "CT");
    test::DicomSpec mr;
    mr.seriesUid = "1.2.826.0.1.3680043.2.1125.1.9";
    mr.seriesNumber = 5;
    mr.modality = "MR";
    test::writeDicomSeries(dir.path().toStdString(), mr, 3, 2.0, {0, 0, 0}, 0, "MR");
    const widgets::FileInfo fi = widgets::DatasetBrowser::describe(dir.path());
    QVERIFY2(fi.text.contains("DICOM, 2 series"), qPrintable(fi.text));
    QCOMPARE(fi.datasets.size(), 2);
    QVERIFY2(fi.datasetLabels[0].contains("Doe^Jane") && fi.datasetLabels[0].contains("abdomen") &&
                 fi.datasetLabels[0].contains("4 slices"),
             qPrintable(fi.datasetLabels[0]));
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    w.openPath(dir.path(), fi.datasets[0]);  // as a double-click on the series does
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    const Volume& v = w.renderer()->volume();
    QCOMPARE(v.dims(), (Dims{5, 4, 4}));
    QCOMPARE(v.at(1, 0, 3), double(test::seriesValue(100, 1, 0, 3) - 1024));
    QCOMPARE(QString::fromStdString(w.session().volume.series), fi.datasets[0]);
    QVERIFY(w.session().volume.dataset.empty());
    QVERIFY2(!w.statusMessage().contains("Doe"), qPrintable(w.statusMessage()));
  }

  void scaleBarShowsTheVolumesUnit() {
    QTemporaryDir dir;
    const QString mm = dir.filePath("ras.nrrd");
    QByteArray bytes =
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n"
        "space: right-anterior-superior\nspace directions: (0.5,0,0) (0,0.5,0) "
        "(0,0,0.5)\n\n";
    for (int i = 0; i < 512; ++i) bytes.append(char(i % 200));
    writeBytes(mm, bytes);
    MainWindow w;
    QVERIFY(showWindow(w, 800, 600));
    openAndConverge(w, mm);
    QCOMPARE(w.view()->worldUnit(), QString("mm"));
    openAndConverge(w, kBuiltinSamplePath);
    QCOMPARE(w.view()->worldUnit(), QString());  // the bar then says "units"
  }
};

std::unique_ptr<QObject> voxplore::test::makeFileTests() {
  return std::make_unique<FileTests>();
}

#include "gui_file_test.moc"
