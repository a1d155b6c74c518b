// Helpers of the desktop application's tests: windows shown and converged, the image a window
// should show, user input (mouse drags, wheel steps) sent to a widget, and answers to the
// questions the window asks.
#pragma once

#include <pthread.h>

#include <QAction>
#include <QApplication>
#include <QDir>
#include <QFile>
#include <QMainWindow>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPushButton>
#include <QSemaphore>
#include <QSignalSpy>
#include <QThreadPool>
#include <QTimer>
#include <QUrl>
#include <QWheelEvent>
#include <QtTest>
#include <memory>

#include "../file_size_limit.h"
#include "display.h"
#include "main_window.h"
#include "render_view.h"
#include "slice_view.h"

namespace voxplore::test {

using app::MainWindow;

/// The window shows its newest frame complete at full resolution.
inline bool converged(const MainWindow& w) {
  const ProgressiveRenderer* p = w.progressive();
  if (!p) return false;
  const ProgressiveStatus s = p->status();
  return !w.isLoading() && s.converged && !s.running && w.frameGeneration() == s.generation &&
         w.view()->expectedGeneration() == s.generation && w.view()->finestScaleShown() == 1;
}

/// The image the window should show now: a fresh headless render of its current frame.
inline QImage freshImage(const MainWindow& w) {
  return widgets::toQImage(w.renderer()->render(w.currentFrame()),
                           glm::vec4(w.session().background));
}

/// A window as a test drives it: errors to errorShown instead of dialogs, a fixed size, shown.
inline bool showWindow(MainWindow& w, int width, int height) {
  w.setQuietErrors(true);
  w.resize(width, height);
  w.show();
  return QTest::qWaitForWindowExposed(&w);
}

/// Opens a file as the user does (openPath) and waits until its image has converged.
inline void openAndConverge(MainWindow& w, const QString& path) {
  QSignalSpy loaded(&w, &MainWindow::volumeLoaded);
  w.openPath(path);
  QTRY_VERIFY_WITH_TIMEOUT(loaded.count() == 1, 60000);
  QTRY_VERIFY_WITH_TIMEOUT(converged(w), 60000);
}

/// Shows the window (showWindow) with the built-in sample open and converged; false when either
/// failed (the failure is reported).
inline bool showSample(MainWindow& w, int width, int height) {
  if (!showWindow(w, width, height)) return false;
  openAndConverge(w, kBuiltinSamplePath);
  return !QTest::currentTestFailed();
}

/// The action named `text` (its & and a trailing "..." left out) in the menu bar's `menu`.
inline QAction* menuAction(const QMainWindow& w, const QString& menu, const QString& text) {
  for (QAction* m : w.menuBar()->actions()) {
    if (!m->menu() || m->text().remove('&') != menu) continue;
    for (QAction* a : m->menu()->actions()) {
      QString name = a->text().remove('&');
      if (name.endsWith("...")) name.chop(3);
      if (name == text) return a;
    }
  }
  return nullptr;
}

/// The action named `text` of the View menu's submenu `submenu`.
inline QAction* subAction(const MainWindow& w, const QString& submenu, const QString& text) {
  QAction* m = menuAction(w, "View", submenu);
  if (!m || !m->menu()) return nullptr;
  for (QAction* a : m->menu()->actions())
    if (a->text().remove('&') == text) return a;
  return nullptr;
}

/// The sample in the "3D and slices" layout, chosen from the View menu, the window active (its
/// shortcuts need it); false when that failed.
inline bool showSlices(MainWindow& w) {
  if (!showSample(w, 1000, 760)) return false;
  QAction* a = menuAction(w, "View", "3D and Slices");
  if (!a) return false;
  a->trigger();
  QApplication::processEvents();
  w.activateWindow();
  return QTest::qWaitForWindowActive(&w) && w.sliceView(2)->isVisible();
}

/// A left (or other) button drag from `from` to `to` in `steps` mouse moves, as a user's.
inline void drag(QWidget* widget, Qt::MouseButton button, Qt::KeyboardModifiers modifiers,
                 QPoint from, QPoint to, int steps = 10) {
  QTest::mousePress(widget, button, modifiers, from);
  for (int i = 1; i <= steps; ++i) QTest::mouseMove(widget, from + (to - from) * i / steps);
  QTest::mouseRelease(widget, button, modifiers, to);
}

/// One wheel step of `angle` eighths of a degree (120 = one notch away from the user).
inline void wheel(QWidget* widget, QPoint at, int angle) {
  QWheelEvent e(QPointF(at), widget->mapToGlobal(QPointF(at)), QPoint(), QPoint(0, angle),
                Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(widget, &e);
}

/// Drags a file from outside onto the window and drops it there.
inline void dropOn(QWidget& w, const QString& path) {
  QMimeData mime;
  mime.setUrls({QUrl::fromLocalFile(path)});
  QDragEnterEvent enter(QPoint(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(&w, &enter);
  QVERIFY(enter.isAccepted());
  QDropEvent drop(QPointF(10, 10), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(&w, &drop);
}

/// Answers the next message box named `name` with `button` when it appears (it runs its own
/// event loop); `asked` counts the boxes answered and keeps the last one's text.
class Answer : public QObject {
 public:
  Answer(const QString& name, QMessageBox::StandardButton button) : name_(name), button_(button) {
    timer_.setInterval(5);
    connect(&timer_, &QTimer::timeout, this, [this] {
      for (QWidget* w : QApplication::topLevelWidgets()) {
        auto* box = qobject_cast<QMessageBox*>(w);
        if (!box || !box->isVisible() || box->objectName() != name_) continue;
        ++asked;
        text = box->text();
        box->button(button_)->click();
      }
    });
    timer_.start();
  }
  int asked = 0;
  QString text;

 private:
  QString name_;
  QMessageBox::StandardButton button_;
  QTimer timer_;
};

/// Answers the unsaved-changes question with `button` for as long as it lives.
inline std::unique_ptr<Answer> answerUnsaved(QMessageBox::StandardButton button) {
  return std::make_unique<Answer>("unsavedChanges", button);
}

/// The bytes of a file (empty when it cannot be read).
inline QByteArray fileBytes(const QString& path) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

/// The names of every entry of a folder (hidden ones too), sorted.
inline QStringList folderEntries(const QString& folder) {
  return QDir(folder).entryList(QDir::AllEntries | QDir::Hidden | QDir::NoDotAndDotDot, QDir::Name);
}

/// While alive, no new thread can start (std::thread throws, pthread_create fails), as when the
/// system is out of threads or memory: the default stack of new threads is made larger than any
/// address space. Restored when it dies.
class ThreadsCannotStart {
 public:
  ThreadsCannotStart() {
    pthread_getattr_default_np(&saved_);
    pthread_attr_t huge;
    pthread_getattr_default_np(&huge);
    pthread_attr_setstacksize(&huge, std::size_t(1) << 48);
    pthread_setattr_default_np(&huge);
    pthread_attr_destroy(&huge);
  }
  ~ThreadsCannotStart() {
    pthread_setattr_default_np(&saved_);
    pthread_attr_destroy(&saved_);
  }
  ThreadsCannotStart(const ThreadsCannotStart&) = delete;
  ThreadsCannotStart& operator=(const ThreadsCannotStart&) = delete;

 private:
  pthread_attr_t saved_;
};

/// While alive, every thread of Qt's global pool is held, as by other slow work there (a read on
/// a slow disk); released when it dies.
class GlobalPoolHeld {
 public:
  GlobalPoolHeld() : threads_(QThreadPool::globalInstance()->maxThreadCount()) {
    for (int i = 0; i < threads_; ++i)
      QThreadPool::globalInstance()->start([this] {
        started_.release();
        (void)release_.tryAcquire(1, 60000);
      });
  }
  ~GlobalPoolHeld() {
    release_.release(threads_);
    QThreadPool::globalInstance()->waitForDone();
  }
  GlobalPoolHeld(const GlobalPoolHeld&) = delete;
  GlobalPoolHeld& operator=(const GlobalPoolHeld&) = delete;
  /// Waits until every thread is held; false when they are not after a generous while.
  bool holding() { return started_.tryAcquire(threads_, 30000); }

 private:
  QSemaphore started_, release_;
  int threads_;
};

/// Fails on every Qt warning, except the offscreen platform's note that it cannot propagate
/// size hints (a limitation of the test platform, not of the application).
inline void failOnWarnings() {
  QTest::failOnWarning(
      QRegularExpression("^(?!This plugin does not support propagateSizeHints).*"));
}

}  // namespace voxplore::test
