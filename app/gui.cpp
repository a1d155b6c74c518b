#include "gui.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QIcon>
#include <QTimer>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <vector>

#include "core/parse.h"
#include "io/raw.h"
#include "io/volume_io.h"
#include "main_window.h"
#include "render_view.h"

namespace voxplore::app {

namespace {

/// `--smoke-test OUT.png [--view-size WxH]`: opens the file (or the sample), waits for the
/// converged image, then measures camera interactions (input to first new tile, input to
/// converged), saves a grab of the whole window to OUT.png, prints the figures as JSON and
/// quits: 0 when all went well. Used by the Xvfb smoke test and for the figures in notes.
class SmokeTest : public QObject {
 public:
  SmokeTest(MainWindow& w, QString out) : w_(w), out_(std::move(out)) {
    connect(w_.view(), &widgets::RenderView::tileShown, this, [this] {
      if (firstTileMs_ < 0 && waiting_) firstTileMs_ = double(clock_.nsecsElapsed()) / 1e6;
    });
    connect(&w_, &MainWindow::errorShown, this, [](const QString& m) {
      std::cerr << "voxplore: " << m.toStdString() << "\n";
      QApplication::exit(2);
    });
    timer_.setInterval(1);
    connect(&timer_, &QTimer::timeout, this, [this] { poll(); });
    timer_.start();
    deadline_.start();
  }

 private:
  bool converged() const {
    const ProgressiveRenderer* p = w_.progressive();
    if (!p || w_.isLoading()) return false;
    const ProgressiveStatus s = p->status();
    return s.converged && !s.running && w_.view()->expectedGeneration() == s.generation &&
           w_.view()->finestScaleShown() == 1;
  }

  void poll() {
    // The longest the event loop went without running this 1 ms timer: how long the UI froze.
    // Start-up (first layout, fonts, the first paint) counts separately from the session after
    // the first image, where the user interacts.
    if (tick_.isValid()) {
      double& stall = step_ == 0 ? startupStallMs_ : maxStallMs_;
      stall = std::max(stall, double(tick_.nsecsElapsed()) / 1e6);
    }
    tick_.start();
    if (deadline_.elapsed() > 120000) {
      std::cerr << "voxplore: the smoke test timed out\n";
      QApplication::exit(1);
      return;
    }
    if (!converged()) return;
    if (step_ > 0) {
      // An interaction finished converging.
      interactions_.push_back({firstTileMs_, double(clock_.nsecsElapsed()) / 1e6});
    }
    if (step_ < 5) {
      ++step_;
      firstTileMs_ = -1;
      waiting_ = true;
      clock_.start();
      w_.orbit(12.0, 3.0);  // one camera input, as a drag step would give
      return;
    }
    timer_.stop();
    w_.updateStatus();
    const QImage grab = w_.grab().toImage();
    if (!grab.save(out_)) {
      std::cerr << "voxplore: could not write " << out_.toStdString() << "\n";
      QApplication::exit(1);
      return;
    }
    const QSize fs = w_.view()->frameSize();
    std::printf("{\"frame\": [%d, %d], \"window\": [%d, %d], \"interactions\": [", fs.width(),
                fs.height(), grab.width(), grab.height());
    for (std::size_t i = 0; i < interactions_.size(); ++i)
      std::printf("%s{\"first_tile_ms\": %.1f, \"converged_ms\": %.1f}", i ? ", " : "",
                  interactions_[i].first, interactions_[i].second);
    std::printf("], \"max_ui_stall_ms\": %.1f, \"startup_ui_stall_ms\": %.1f, \"grab\": \"%s\"}\n",
                maxStallMs_, startupStallMs_, out_.toStdString().c_str());
    std::fflush(stdout);
    w_.setWindowModified(false);
    QApplication::exit(0);
  }

  MainWindow& w_;
  QString out_;
  QTimer timer_;
  QElapsedTimer clock_, deadline_, tick_;
  double maxStallMs_ = 0.0, startupStallMs_ = 0.0;
  int step_ = 0;
  bool waiting_ = false;
  double firstTileMs_ = -1;
  std::vector<std::pair<double, double>> interactions_;
};

}  // namespace

int runGui(int argc, char** argv, const std::vector<std::string>& argsIn) {
  std::vector<std::string> args;
  QString smokeOut;
  int viewW = 0, viewH = 0;
  std::optional<RawDescriptor> raw;
  QString series;
  std::optional<std::size_t> channel;
  for (std::size_t i = 0; i < argsIn.size(); ++i) {
    if (argsIn[i] == "--series") {
      if (i + 1 >= argsIn.size()) {
        std::cerr << "voxplore: --series needs a DICOM series' UID or index (voxplore info DIR)\n";
        return 2;
      }
      series = QString::fromStdString(argsIn[++i]);
    } else if (argsIn[i] == "--channel") {
      const auto c = i + 1 < argsIn.size() ? parseInt64(argsIn[i + 1]) : std::nullopt;
      if (!c || *c < 0 || *c > 4095) {
        std::cerr << "voxplore: --channel needs a channel number from 0 to 4095 (a "
                     "multi-channel TIFF's; voxplore info FILE lists them)\n";
        return 2;
      }
      channel = std::size_t(*c);
      ++i;
    } else if (argsIn[i] == "--raw") {
      if (i + 1 >= argsIn.size()) {
        std::cerr << "voxplore: --raw needs DIMS:TYPE[:SPACING], e.g. "
                     "--raw 256x256x108:int16le:0.957,0.957,1.5\n";
        return 2;
      }
      try {
        raw = parseRawDescriptor(argsIn[++i]);
      } catch (const std::exception& e) {
        std::cerr << "voxplore: " << e.what() << "\n";
        return 2;
      }
    } else if (argsIn[i] == "--smoke-test" && i + 1 < argsIn.size()) {
      smokeOut = QString::fromStdString(argsIn[++i]);
    } else if (argsIn[i] == "--view-size" && i + 1 < argsIn.size()) {
      const std::string v = argsIn[++i];
      const auto x = v.find('x');
      const auto w = parseInt64(v.substr(0, x)),
                 h = x == std::string::npos ? std::nullopt : parseInt64(v.substr(x + 1));
      if (!w || !h || *w < 8 || *h < 8 || *w > 8192 || *h > 8192) {
        std::cerr << "voxplore: --view-size '" << v << "' must be WxH, e.g. 1024x1024\n";
        return 2;
      }
      viewW = int(*w);
      viewH = int(*h);
    } else {
      args.push_back(argsIn[i]);
    }
  }
  if (args.size() > 1 || (!args.empty() && args[0].rfind("-", 0) == 0)) {
    std::cerr << "voxplore: give one FILE to open, or a command (see voxplore --help)\n";
    return 2;
  }
  if (channel && args.empty()) {
    std::cerr << "voxplore: --channel picks a channel of a FILE: give the TIFF stack to open\n";
    return 2;
  }
  if (raw && args.empty()) {
    std::cerr << "voxplore: --raw describes a FILE: give the raw file to open with it\n";
    return 2;
  }
  QApplication app(argc, argv);
  QApplication::setApplicationName("voxplore");
  QApplication::setOrganizationName("voxplore");
  QApplication::setApplicationDisplayName("Voxplore");
  QApplication::setApplicationVersion(VOXPLORE_VERSION);
  QApplication::setDesktopFileName("voxplore");
  QApplication::setWindowIcon(QIcon::fromTheme("voxplore"));  // installed with the package
  MainWindow window;
  std::unique_ptr<SmokeTest> smoke;
  if (!smokeOut.isEmpty()) {
    window.setQuietErrors(true);
    smoke = std::make_unique<SmokeTest>(window, smokeOut);
  }
  if (smokeOut.isEmpty()) window.restoreLayout();  // a smoke test measures the default layout
  if (viewW > 0) window.view()->setFixedSize(viewW, viewH);
  window.show();
  const QString path = args.empty() ? QString(kBuiltinSamplePath) : QString::fromStdString(args[0]);
  QTimer::singleShot(0, &window, [&window, path, raw, series, channel] {
    if (raw || channel)
      window.openVolume(path, {}, raw, channel);  // the layout or channel given: no dialog
    else
      window.openPath(path, series);  // a DICOM series, when given
  });
  return app.exec();
}

}  // namespace voxplore::app
