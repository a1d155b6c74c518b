// The window's layout: it fits small screens with every panel usable, the View menu shows and
// hides each panel, geometry and docks are remembered between runs, and the Help pages list
// what the window really does.
#include <QAbstractButton>
#include <QAbstractItemView>
#include <QAbstractSlider>
#include <QAbstractSpinBox>
#include <QAction>
#include <QComboBox>
#include <QDockWidget>
#include <QLineEdit>
#include <QMenuBar>
#include <QScreen>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QTextBrowser>

#include "gui_test_util.h"
#include "gui_tests.h"
#include "help.h"
#include "tf_editor.h"

using namespace voxplore;
using test::showWindow;
using voxplore::app::MainWindow;

namespace {

QList<QDockWidget*> visibleDocks(const MainWindow& w) {
  QList<QDockWidget*> out;
  // A dock behind another's tab counts as visible but is not on screen.
  for (QDockWidget* d : w.findChildren<QDockWidget*>())
    if (d->isVisible() && !d->visibleRegion().isEmpty()) out << d;
  return out;
}

/// Chooses `action` in the Help menu and returns the dialog named `name` it opens (null when
/// none opens).
QDialog* openHelpPage(const MainWindow& w, const QString& action, const char* name) {
  QAction* a = test::menuAction(w, "Help", action);
  if (!a) return nullptr;
  a->trigger();
  QDialog* dialog = nullptr;
  return QTest::qWaitFor([&] { return (dialog = w.findChild<QDialog*>(name)) != nullptr; }, 5000)
             ? dialog
             : nullptr;
}

/// The controls of a panel that a user works with, those the panel shows.
QList<QWidget*> controls(QWidget* panel) {
  QList<QWidget*> out;
  for (QWidget* c : panel->findChildren<QWidget*>()) {
    const bool control = qobject_cast<QAbstractSpinBox*>(c) || qobject_cast<QComboBox*>(c) ||
                         qobject_cast<QAbstractButton*>(c) || qobject_cast<QLineEdit*>(c) ||
                         qobject_cast<QAbstractItemView*>(c) ||
                         (qobject_cast<QAbstractSlider*>(c) && !qobject_cast<QScrollBar*>(c));
    if (control && c->isVisibleTo(panel)) out << c;
  }
  return out;
}

/// Lays out what is waiting to be laid out (a raised tab's panel, its scroll area).
void settleLayouts() {
  for (int i = 0; i < 3; ++i) {
    QCoreApplication::sendPostedEvents(nullptr, QEvent::LayoutRequest);
    QCoreApplication::processEvents();
  }
}

QString describe(const QWidget* w) {
  const QRect g = w->geometry();
  return QStringLiteral("%1 at %2,%3 %4x%5 (minimum %6x%7)")
      .arg(w->objectName())
      .arg(g.x())
      .arg(g.y())
      .arg(g.width())
      .arg(g.height())
      .arg(w->minimumSizeHint().width())
      .arg(w->minimumSizeHint().height());
}

}  // namespace

class LayoutTests : public QObject {
  Q_OBJECT

 private slots:
  void init() { test::failOnWarnings(); }

  void fitsSmallScreensWithEveryPanelUsable_data() {
    QTest::addColumn<QSize>("size");
    QTest::newRow("1366x768") << QSize(1366, 768);
    QTest::newRow("1280x720") << QSize(1280, 720);
    QTest::newRow("800x600") << QSize(800, 600);
  }

  void fitsSmallScreensWithEveryPanelUsable() {
    QFETCH(QSize, size);
    MainWindow w;
    QVERIFY(test::showSample(w, size.width(), size.height()));
    // Nothing forces the window larger than the screen.
    const QSize hint = w.minimumSizeHint(), minimum = w.minimumSize();
    QVERIFY2(hint.width() <= size.width() && hint.height() <= size.height(),
             qPrintable(QString("minimum size hint %1x%2").arg(hint.width()).arg(hint.height())));
    QVERIFY2(minimum.width() <= size.width() && minimum.height() <= size.height(),
             qPrintable(QString("minimum size %1x%2").arg(minimum.width()).arg(minimum.height())));
    QTRY_COMPARE_WITH_TIMEOUT(w.size(), size, 10000);
    // Each visible panel has room of its own: a positive size, at least its minimum, inside
    // the window, overlapping no other panel and not the view.
    const QList<QDockWidget*> docks = visibleDocks(w);
    QCOMPARE(docks.size(), 3);  // datasets, transfer function, and one of the right tabs
    QList<QWidget*> parts(docks.begin(), docks.end());
    parts << w.view();
    // In the window's coordinates: the view sits in the centre widget, the docks in the window.
    const auto inWindow = [&w](const QWidget* p) {
      return QRect(p->mapTo(&w, QPoint(0, 0)), p->size());
    };
    for (int i = 0; i < parts.size(); ++i) {
      const QWidget* a = parts[i];
      const QRect ga = inWindow(a);
      QVERIFY2(ga.width() > 0 && ga.height() > 0, qPrintable(describe(a)));
      QVERIFY2(ga.width() >= a->minimumSizeHint().width() &&
                   ga.height() >= a->minimumSizeHint().height(),
               qPrintable(describe(a)));
      QVERIFY2(w.rect().contains(ga), qPrintable(describe(a)));
      for (int j = i + 1; j < parts.size(); ++j)
        QVERIFY2(!ga.intersects(inWindow(parts[j])),
                 qPrintable(describe(a) + " overlaps " + describe(parts[j])));
    }
    // The view stays usable: at least a third of the window each way.
    QVERIFY2(w.view()->width() >= size.width() / 3 && w.view()->height() >= size.height() / 3,
             qPrintable(describe(w.view())));
    // The lighting, render settings and cutting share the right side as tabs.
    auto* lighting = w.findChild<QDockWidget*>("lightingDock");
    auto* settings = w.findChild<QDockWidget*>("settingsDock");
    QVERIFY(w.tabifiedDockWidgets(lighting).contains(settings));
    QVERIFY(w.tabifiedDockWidgets(lighting).contains(w.findChild<QDockWidget*>("cuttingDock")));
    // Every control of every panel, each tab raised in turn, can be brought into view whole: a
    // scrolled panel scrolls to it (its viewport then holds it), any other panel holds it.
    for (QDockWidget* dock : w.findChildren<QDockWidget*>()) {
      dock->raise();
      QTRY_VERIFY2_WITH_TIMEOUT(!dock->visibleRegion().isEmpty(), qPrintable(dock->objectName()),
                                10000);
      settleLayouts();
      auto* area = qobject_cast<QScrollArea*>(dock->widget());
      QWidget* panel = area ? area->widget() : dock->widget();
      QWidget* frame = area ? area->viewport() : dock->widget();
      const QList<QWidget*> all = controls(panel);
      QVERIFY2(!all.isEmpty(), qPrintable(dock->objectName()));
      for (QWidget* c : all) {
        if (area) {  // scrolled so that the whole control shows, as far as the area can
          const QPoint centre = c->mapTo(panel, c->rect().center());
          area->ensureVisible(centre.x(), centre.y(), c->width() / 2 + 1, c->height() / 2 + 1);
        }
        const QRect r(c->mapTo(frame, QPoint(0, 0)), c->size());
        QVERIFY2(!r.isEmpty() && frame->rect().contains(r),
                 qPrintable(describe(c) + " of " + dock->objectName() + " not within " +
                            describe(frame)));
      }
    }
  }

  void viewMenuShowsAndHidesEveryPanel() {
    MainWindow w;
    QVERIFY(showWindow(w, 1280, 720));
    for (QDockWidget* dock : w.findChildren<QDockWidget*>()) {
      QAction* a = test::menuAction(w, "View", dock->windowTitle());
      QVERIFY2(a, qPrintable(dock->windowTitle()));
      QVERIFY(a->isCheckable() && a->isChecked());
      a->trigger();
      QVERIFY2(dock->isHidden(), qPrintable(dock->windowTitle()));
      QVERIFY(!a->isChecked());
      a->trigger();  // a closed panel comes back from the menu
      QVERIFY(!dock->isHidden());
    }
  }

  void geometryAndDocksAreRememberedBetweenRuns() {
    QSettings().remove("window");
    {
      MainWindow w;
      QVERIFY(showWindow(w, 1000, 700));
      QTRY_COMPARE_WITH_TIMEOUT(w.size(), QSize(1000, 700), 10000);
      w.findChild<QDockWidget*>("browserDock")->close();
      w.findChild<QDockWidget*>("settingsDock")->raise();
      QVERIFY(w.close());  // not modified: nothing is asked
    }
    QVERIFY(QSettings().contains("window/state"));
    MainWindow w;
    w.setQuietErrors(true);
    w.restoreLayout();
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QTRY_COMPARE_WITH_TIMEOUT(w.size(), QSize(1000, 700), 10000);
    QVERIFY(w.findChild<QDockWidget*>("browserDock")->isHidden());
    QTRY_VERIFY_WITH_TIMEOUT(w.findChild<QDockWidget*>("settingsDock")->isVisible(), 10000);
    // A window without a saved layout is not affected by another's (nothing restored).
    QSettings().remove("window");
    MainWindow fresh;
    fresh.restoreLayout();
    QVERIFY(!fresh.findChild<QDockWidget*>("browserDock")->isHidden());
  }

  void shortcutsPageListsEveryShortcutTheWindowHas() {
    MainWindow w;
    QVERIFY(showWindow(w, 1280, 720));
    QDialog* dialog = openHelpPage(w, "Keyboard Shortcuts", "shortcutsDialog");
    QVERIFY(dialog);
    const QString text = dialog->findChild<QTextBrowser*>("text")->toPlainText();
    // Every shortcut of every menu action, with its action's name.
    int listed = 0;
    for (QAction* m : w.menuBar()->actions()) {
      if (!m->menu()) continue;
      for (QAction* a : m->menu()->actions()) {
        for (const QKeySequence& k : a->shortcuts()) {
          const QString key = k.toString(QKeySequence::NativeText);
          QVERIFY2(text.contains(key), qPrintable(key));
          ++listed;
        }
        if (!a->shortcut().isEmpty()) {
          QString name = a->text().remove('&');
          if (name.endsWith("...")) name.chop(3);
          QVERIFY2(text.contains(name), qPrintable(name));
        }
      }
    }
    QVERIFY(listed >= 8);  // open, save, save as, export, quit, undo, redo, the page itself
    for (const char* s : {"Ctrl+O", "Ctrl+S", "Ctrl+E", "Ctrl+Z"}) QVERIFY2(text.contains(s), s);
    // The view's keys and gestures, and the editor's.
    for (const widgets::Binding& b : widgets::RenderView::bindings())
      QVERIFY2(text.contains(b.input) && text.contains(b.action), qPrintable(b.input));
    for (const widgets::Binding& b : widgets::TransferFunctionEditor::bindings())
      QVERIFY2(text.contains(b.input) && text.contains(b.action), qPrintable(b.input));
    QVERIFY(text.contains("Reset the camera") && text.contains("Left drag"));
    QVERIFY(text.contains("Remove the selected point"));
    dialog->close();
    // The user guide covers what a new user needs.
    QDialog* guide = openHelpPage(w, "User Guide", "userGuide");
    QVERIFY(guide);
    const QString g = guide->findChild<QTextBrowser*>("text")->toPlainText();
    for (const char* topic :
         {"Opening data", "Raw files", "Transfer function", "Lighting, render settings and cutting",
          "Clip here", "Sessions", "Screenshots"})
      QVERIFY2(g.contains(topic), topic);
    guide->close();
  }
};

std::unique_ptr<QObject> voxplore::test::makeLayoutTests() {
  return std::make_unique<LayoutTests>();
}

#include "gui_layout_test.moc"
