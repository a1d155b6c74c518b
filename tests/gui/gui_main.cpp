// The desktop application's tests (QtTest) in one executable: each test class runs in turn
// under one QApplication. Settings go to a fresh folder and standard paths to Qt's test
// locations, so the tests neither read nor change the user's.
#include <QApplication>
#include <QSettings>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QtTest>
#include <functional>
#include <memory>
#include <vector>

#include "gui_tests.h"

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QTemporaryDir settings;
  QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, settings.path());
  QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings.path());
  QApplication::setOrganizationName("voxplore-tests");
  QApplication::setApplicationName("gui_tests");
  QStandardPaths::setTestModeEnabled(true);
  // GUI_TEST_CLASS=WindowTests runs one class (its functions can then be named as arguments).
  const QByteArray only = qgetenv("GUI_TEST_CLASS");
  int failed = 0;
  for (const auto& make : voxplore::test::guiTestClasses()) {
    const std::unique_ptr<QObject> tests = make();
    if (!only.isEmpty() && only != tests->metaObject()->className()) continue;
    failed += QTest::qExec(tests.get(), argc, argv);
  }
  return failed == 0 ? 0 : 1;
}
