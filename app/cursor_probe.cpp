#include "cursor_probe.h"

#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>

namespace voxplore::app {

QString probeText(const Probe& p, const QString& unit) {
  const auto num = [](double v) { return QString::number(v, 'g', 5); };
  if (!p.hit) return p.hasValue ? QObject::tr("mean %1").arg(num(p.value)) : QStringLiteral("—");
  const QString u = unit.isEmpty() ? QObject::tr("units") : unit;
  QString text = QObject::tr("(%1, %2, %3) %4  voxel [%5, %6, %7]")
                     .arg(num(p.world.x), num(p.world.y), num(p.world.z), u)
                     .arg(std::lround(p.index.x))
                     .arg(std::lround(p.index.y))
                     .arg(std::lround(p.index.z));
  if (p.hasValue) text += QObject::tr("  value %1").arg(num(p.value));
  return text;
}

QPoint framePixelAt(QPointF at, QSize widget, int width, int height) {
  const int px =
      std::clamp(int(std::floor(at.x() * width / std::max(1, widget.width()))), 0, width - 1);
  const int py =
      std::clamp(int(std::floor(at.y() * height / std::max(1, widget.height()))), 0, height - 1);
  return {px, py};
}

CursorProbe::CursorProbe(QObject* parent) : QObject(parent) {
  pool_.setMaxThreadCount(1);
}

CursorProbe::~CursorProbe() {
  pool_.waitForDone();
}

void CursorProbe::request(std::shared_ptr<const Volume> volume, const FrameParams& frame, int px,
                          int py) {
  waiting_ = Job{std::move(volume), frame, px, py, ++latest_};
  if (!busy_) launch();
}

void CursorProbe::cancel() {
  waiting_.reset();
  ++latest_;
}

void CursorProbe::launch() {
  Job job = std::move(*waiting_);
  waiting_.reset();
  busy_ = true;
  ++started_;
  const std::uint64_t id = job.id;
  auto* watcher = new QFutureWatcher<Probe>(this);
  connect(watcher, &QFutureWatcher<Probe>::finished, this, [this, watcher, id] {
    watcher->deleteLater();
    busy_ = false;
    const Probe p = watcher->result();
    if (id == latest_) emit probed(p);
    if (waiting_) launch();
  });
  watcher->setFuture(QtConcurrent::run(&pool_, [job = std::move(job)]() -> Probe {
    try {
      return probePixel(*job.volume, job.frame, job.px, job.py);
    } catch (const std::exception&) {
      return {};  // a frame that cannot render shows nothing
    }
  }));
}

}  // namespace voxplore::app
