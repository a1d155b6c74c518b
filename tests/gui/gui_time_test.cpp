// A time series in the real window: the time bar shown for a series only, the slider's step
// loaded in the background and shown (the image is the new step's), the session keeping the
// step and reopening at it, play/pause stepping on, and the histogram over all steps.
#include <QCheckBox>
#include <QPushButton>
#include <QSlider>
#include <QTemporaryDir>
#include <QToolButton>
#include <cstring>

#include "../test_util.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "io/image_io.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "sample_files.h"
#include "session/session.h"
#include "tf_editor.h"
#include "time_bar.h"

using namespace voxplore;
using voxplore::app::MainWindow;

namespace {

/// step_0.nrrd, step_1.nrrd, step_2.nrrd: ramps whose values grow with the step.
QString writeSeries(const QTemporaryDir& dir) {
  for (int t = 0; t < 3; ++t) {
    const Volume v = test::makeVolume(
        {16, 14, 12}, [t](int i, int j, int k) { return (i + 2 * j + k) * (t + 1) % 60; });
    writeNrrd(v, dir.filePath(QString("step_%1.nrrd").arg(t)).toStdString());
  }
  return dir.filePath("step_0.nrrd");
}

class TimeTests : public QObject {
  Q_OBJECT

 private slots:
  void theSlidersStepIsLoadedShownAndKeptInTheSession() {
    QTemporaryDir dir;
    const QString first = writeSeries(dir);
    MainWindow w;
    QVERIFY(test::showWindow(w, 1000, 760));
    test::openAndConverge(w, first);
    QCOMPARE(w.timeSteps(), std::size_t(3));
    QCOMPARE(w.shownTimeStep(), std::size_t(0));
    QVERIFY(w.timeBar()->isVisibleTo(&w));
    QVERIFY(!w.isWindowModified());
    const QImage step0 = w.view()->frameImage();

    // The user drags the slider to step 2: it loads in the background and replaces step 0.
    QSignalSpy shown(&w, &MainWindow::timeStepShown);
    w.timeBar()->slider()->setValue(2);
    QCOMPARE(w.session().volume.time, std::optional<std::size_t>(2));
    QVERIFY(w.isWindowModified());
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() == 1, 60000);
    QCOMPARE(shown.first().first().toInt(), 2);
    QCOMPARE(w.shownTimeStep(), std::size_t(2));
    const Volume expected = loadVolume((dir.filePath("step_2.nrrd")).toStdString());
    QCOMPARE(w.volume()->maxValue(), expected.maxValue());
    QVERIFY(std::memcmp(w.volume()->data(), expected.data(), expected.bytes()) == 0);
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
    const QImage step2 = w.view()->frameImage();
    QVERIFY(step2 != step0);
    QCOMPARE(step2, test::freshImage(w));

    // Saved and reopened, the session shows step 2 again.
    const QString session = dir.filePath("s.voxplore");
    QVERIFY(w.saveSessionTo(session));
    QCOMPARE(loadSession(session.toStdString()).volume.time, std::optional<std::size_t>(2));
    MainWindow again;
    QVERIFY(test::showWindow(again, 1000, 760));
    test::openAndConverge(again, session);
    QCOMPARE(again.shownTimeStep(), std::size_t(2));
    QCOMPARE(again.timeBar()->step(), 2);
    QCOMPARE(again.volume()->maxValue(), expected.maxValue());
  }

  void playStepsOnAndPauseStops() {
    QTemporaryDir dir;
    const QString first = writeSeries(dir);
    MainWindow w;
    QVERIFY(test::showWindow(w, 800, 600));
    test::openAndConverge(w, first);
    QSignalSpy shown(&w, &MainWindow::timeStepShown);
    w.timeBar()->setFps(30);
    w.timeBar()->playButton()->click();
    QVERIFY(w.timeBar()->playing());
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() >= 4, 60000);  // 1, 2, then round to 0, 1
    w.timeBar()->playButton()->click();
    QVERIFY(!w.timeBar()->playing());
    QCOMPARE(shown.at(0).first().toInt(), 1);
    QCOMPARE(shown.at(1).first().toInt(), 2);
    QCOMPARE(shown.at(2).first().toInt(), 0);
  }

  void rangeOverAllStepsGivesTheHistogramOfEveryStepAndTheSessionKeepsIt() {
    QTemporaryDir dir;
    const QString first = writeSeries(dir);
    double hi = 0;
    std::uint64_t voxels = 0;
    for (int t = 0; t < 3; ++t) {
      const Volume v = loadVolume(dir.filePath(QString("step_%1.nrrd").arg(t)).toStdString());
      hi = std::max(hi, v.maxValue());
      voxels += std::uint64_t(v.voxelCount());
    }
    MainWindow w;
    QVERIFY(test::showWindow(w, 1000, 760));
    test::openAndConverge(w, first);
    const double stepHi = w.volume()->maxValue();
    QVERIFY(stepHi < hi);  // step 0's range is not the series'
    QCOMPARE(w.tfEditor()->histogram().hi, stepHi);
    QVERIFY(!w.timeBar()->allSteps());

    // The user ticks "Range over all steps": every step is read in the background.
    QCOMPARE(w.timeBar()->allStepsBox()->text(), QString("Range over all steps"));
    w.timeBar()->allStepsBox()->click();
    QCOMPARE(w.session().volume.valueRange, ValueRange::AllSteps);
    QVERIFY(w.isWindowModified());
    QTRY_VERIFY_WITH_TIMEOUT(!w.computingSeriesRange(), 60000);
    QCOMPARE(w.tfEditor()->histogram().hi, hi);
    std::uint64_t counted = 0;
    for (auto c : w.tfEditor()->histogram().counts) counted += c;
    QCOMPARE(counted, voxels);
    QCOMPARE(w.valueSpan().second, hi);
    // A screenshot's legend spans what the view's does: all steps' values.
    const auto shot = [&](const QString& name) {
      QSignalSpy done(&w, &MainWindow::exportFinished);
      w.exportScreenshot(dir.filePath(name), 400, 300, false, true);
      [&] { QTRY_VERIFY_WITH_TIMEOUT(done.count() == 1, 60000); }();
      return readImage(dir.filePath(name).toStdString());
    };
    const Image allStepsShot = shot("all.png");

    // Another step keeps the histogram of all steps.
    QSignalSpy shown(&w, &MainWindow::timeStepShown);
    w.timeBar()->slider()->setValue(1);
    QTRY_VERIFY_WITH_TIMEOUT(shown.count() == 1, 60000);
    QCOMPARE(w.tfEditor()->histogram().hi, hi);

    // Saved and reopened: the box is ticked and the histogram is all steps' again.
    const QString session = dir.filePath("all.voxplore");
    QVERIFY(w.saveSessionTo(session));
    QCOMPARE(loadSession(session.toStdString()).volume.valueRange, ValueRange::AllSteps);
    MainWindow again;
    QVERIFY(test::showWindow(again, 1000, 760));
    test::openAndConverge(again, session);
    QVERIFY(again.timeBar()->allSteps());
    QTRY_VERIFY_WITH_TIMEOUT(!again.computingSeriesRange(), 60000);
    QCOMPARE(again.tfEditor()->histogram().hi, hi);

    // Unticked: the step shown's own histogram.
    w.timeBar()->allStepsBox()->click();
    QCOMPARE(w.session().volume.valueRange, ValueRange::Step);
    QCOMPARE(w.tfEditor()->histogram().hi, w.volume()->maxValue());
    // (back at step 0, whose image the all-steps screenshot shows: only the legend differs)
    QSignalSpy back(&w, &MainWindow::timeStepShown);
    w.timeBar()->slider()->setValue(0);
    QTRY_VERIFY_WITH_TIMEOUT(back.count() == 1, 60000);
    QTRY_VERIFY_WITH_TIMEOUT(test::converged(w), 60000);
    const Image stepShot = shot("step.png");
    QCOMPARE(stepShot.width, allStepsShot.width);
    QVERIFY(stepShot.pixels != allStepsShot.pixels);
    for (int y = 0; y < stepShot.height; ++y)
      for (int x = 0; x < stepShot.width / 2; ++x)
        QVERIFY(stepShot.at(x, y) == allStepsShot.at(x, y));

    // In another window the computation is cancelled from the status bar: the step's range.
    MainWindow third;
    QVERIFY(test::showWindow(third, 1000, 760));
    test::openAndConverge(third, first);
    third.timeBar()->allStepsBox()->click();
    QVERIFY(third.computingSeriesRange());
    auto* cancel = third.findChild<QPushButton*>("cancelLoad");
    QVERIFY(cancel && cancel->isVisibleTo(&third));
    cancel->click();
    QVERIFY(!third.computingSeriesRange());
    QVERIFY(!third.timeBar()->allSteps());
    QCOMPARE(third.session().volume.valueRange, ValueRange::Step);
    QCOMPARE(third.statusMessage(), QString("Range over all steps cancelled"));
    QCOMPARE(third.tfEditor()->histogram().hi, stepHi);
  }

  void theCommandLinesChannelOpensThatChannel() {
    QTemporaryDir dir;
    const QString tif = dir.filePath("cells.ome.tif");
    test::writeChannelTiff(tif.toStdString(), 2);
    MainWindow w;
    QVERIFY(test::showWindow(w, 800, 600));
    QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
    w.openVolume(tif, {}, std::nullopt, 1);  // what 'voxplore cells.ome.tif --channel 1' does
    QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
    QCOMPARE(w.volume()->at(0, 0, 0), 1000.0);  // channel 1's first voxel
    QCOMPARE(w.session().volume.channel, std::optional<std::size_t>(1));
  }

  void aSingleVolumeHasNoTimeBar() {
    MainWindow w;
    QVERIFY(test::showSample(w, 800, 600));
    QCOMPARE(w.timeSteps(), std::size_t(1));
    QVERIFY(!w.timeBar()->isVisibleTo(&w));
  }
};

}  // namespace

std::unique_ptr<QObject> voxplore::test::makeTimeTests() {
  return std::make_unique<TimeTests>();
}

#include "gui_time_test.moc"
