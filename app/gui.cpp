#include "gui.h"

#include <QApplication>
#include <QTimer>
#include <iostream>

#include "io/volume_io.h"
#include "main_window.h"

namespace voxplore::app {

int runGui(int argc, char** argv, const std::vector<std::string>& args) {
  if (args.size() > 1) {
    std::cerr << "voxplore: give one FILE to open, or a command (see voxplore --help)\n";
    return 2;
  }
  QApplication app(argc, argv);
  QApplication::setApplicationName("voxplore");
  QApplication::setOrganizationName("voxplore");
  QApplication::setApplicationDisplayName("Voxplore");
  QApplication::setApplicationVersion(VOXPLORE_VERSION);
  QApplication::setDesktopFileName("voxplore");
  MainWindow window;
  window.show();
  const QString path = args.empty() ? QString(kBuiltinSamplePath) : QString::fromStdString(args[0]);
  QTimer::singleShot(0, &window, [&window, path] { window.openPath(path); });
  return app.exec();
}

}  // namespace voxplore::app
