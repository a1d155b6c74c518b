// A time series in the real window: the time bar shown for a series only, the slider's step
// loaded in the background and shown (the image is the new step's), the session keeping the
// step and reopening at it, and play/pause stepping on.
#include <QSlider>
#include <QTemporaryDir>
#include <QToolButton>
#include <cstring>

#include "../test_util.h"
#include "gui_test_util.h"
#include "gui_tests.h"
#include "io/nrrd.h"
#include "io/volume_io.h"
#include "session/session.h"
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
