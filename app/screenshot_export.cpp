#include "screenshot_export.h"

#include <QCheckBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QFutureWatcher>
#include <QProgressDialog>
#include <QSpinBox>
#include <QTimer>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/image_io.h"
#include "kernels/dispatch.h"
#include "legend.h"

namespace voxplore::app {

namespace {
/// `over` (premultiplied 8-bit, the display's linear values) composited over the image's
/// premultiplied linear pixels with its top left at `at`.
void compositeOver(Image& image, const QImage& over, QPoint at) {
  const QImage src = over.convertToFormat(QImage::Format_ARGB32_Premultiplied);
  for (int y = 0; y < src.height(); ++y) {
    const int iy = at.y() + y;
    if (iy < 0 || iy >= image.height) continue;
    const auto* line = reinterpret_cast<const QRgb*>(src.constScanLine(y));
    for (int x = 0; x < src.width(); ++x) {
      const int ix = at.x() + x;
      if (ix < 0 || ix >= image.width || qAlpha(line[x]) == 0) continue;
      const glm::vec4 s(qRed(line[x]) / 255.0f, qGreen(line[x]) / 255.0f, qBlue(line[x]) / 255.0f,
                        qAlpha(line[x]) / 255.0f);
      glm::vec4& d = image.at(ix, iy);
      d = s + (1.0f - s.a) * d;
    }
  }
}
}  // namespace

std::optional<ScreenshotRequest> askScreenshot(QWidget* parent, QSize frameSize, bool legend) {
  QDialog dialog(parent);
  dialog.setWindowTitle(QObject::tr("Export screenshot"));
  auto* form = new QFormLayout(&dialog);
  auto* w = new QSpinBox(&dialog);
  auto* h = new QSpinBox(&dialog);
  w->setRange(8, 8192);
  h->setRange(8, 8192);
  w->setValue(frameSize.width());
  h->setValue(frameSize.height());
  auto* transparent = new QCheckBox(QObject::tr("Transparent background (PNG, TIFF)"), &dialog);
  form->addRow(QObject::tr("Width"), w);
  form->addRow(QObject::tr("Height"), h);
  form->addRow(transparent);
  auto* withLegend = new QCheckBox(QObject::tr("Include the colour legend"), &dialog);
  withLegend->setChecked(legend);
  form->addRow(withLegend);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
  form->addRow(buttons);
  QObject::connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
  QObject::connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  if (dialog.exec() != QDialog::Accepted) return std::nullopt;
  const QString path =
      QFileDialog::getSaveFileName(parent, QObject::tr("Export screenshot"), "voxplore.png",
                                   QObject::tr("Images (*.png *.tif *.tiff *.exr)"));
  if (path.isEmpty()) return std::nullopt;
  return ScreenshotRequest{
      path,        w->value(), h->value(), transparent->isChecked(), withLegend->isChecked(),
      std::nullopt};
}

ScreenshotExport::ScreenshotExport(QWidget* dialogParent)
    : QObject(dialogParent), dialogParent_(dialogParent) {
  writer_.setMaxThreadCount(1);  // one export at a time
}

ScreenshotExport::~ScreenshotExport() {
  if (auto e = exporter_.lock()) e->cancel();
}

void ScreenshotExport::end(Outcome outcome, const QString& message) {
  running_ = false;
  emit finished(outcome, message);
}

void ScreenshotExport::start(std::shared_ptr<FastRenderer> renderer, std::shared_ptr<Volume> volume,
                             const Session& session, const ScreenshotRequest& r) {
  if (!renderer || running_) {
    emit finished(Outcome::Failed, running_ ? tr("a screenshot is being exported already")
                                            : tr("nothing to export"));
    return;
  }
  FrameParams f = session.frame;
  f.width = r.width;
  f.height = r.height;
  try {
    f.validate("screenshot");
    if (r.width > 8192 || r.height > 8192) fail("screenshots are at most 8192 x 8192 pixels");
  } catch (const std::exception& e) {
    emit finished(Outcome::Failed, QString::fromStdString(e.what()));
    return;
  }
  std::shared_ptr<Image> image;
  try {
    image = std::make_shared<Image>(r.width, r.height);
  } catch (const std::bad_alloc&) {
    emit finished(Outcome::Failed,
                  tr("not enough memory for a %1 x %2 screenshot").arg(r.width).arg(r.height));
    return;
  }
  // A second progressive session of the same renderer, full resolution only. Its sink keeps
  // the volume alive: a volume opened meanwhile, or closing the window, cannot free it under
  // the export's threads.
  auto mutex = std::make_shared<std::mutex>();
  std::shared_ptr<ProgressiveRenderer> exporter;
  try {
    exporter =
        std::make_shared<ProgressiveRenderer>(renderer, [image, mutex, volume](const PassTile& t) {
          std::lock_guard lk(*mutex);
          for (int y = 0; y < t.pixels.height; ++y)
            std::copy_n(&t.pixels.at(0, y), t.pixels.width, &image->at(t.x, t.y + y));
        });
    ProgressiveSettings ps;
    ps.scales = {1};
    exporter->start(f, ps);
  } catch (const std::bad_alloc&) {
    emit finished(
        Outcome::Failed,
        tr("not enough memory to render a %1 x %2 screenshot").arg(r.width).arg(r.height));
    return;
  } catch (const std::exception& e) {
    // Out of threads, say: said, and nothing is left running, so the next export may go.
    emit finished(Outcome::Failed, tr("the screenshot cannot be rendered: %1").arg(e.what()));
    return;
  }
  exporter_ = exporter;
  running_ = true;
  auto* dialog = new QProgressDialog(tr("Rendering %1 x %2...").arg(r.width).arg(r.height),
                                     tr("Cancel"), 0, 1000, dialogParent_);
  dialog->setWindowModality(Qt::WindowModal);
  dialog->setMinimumDuration(300);
  auto* timer = new QTimer(dialog);
  Session scene = session;
  scene.frame = f;
  // The legend drawn here (fonts are the UI thread's), as big as the view's at 600 pixels high.
  std::shared_ptr<const QImage> legend;
  QPoint legendAt;
  if (r.legend && volume) {
    const QSize size(r.width, r.height);
    const double scale = std::clamp(std::min(r.width, r.height) / 600.0, 1.0, 8.0);
    const auto [lo, hi] = r.legendSpan.value_or(std::pair{volume->minValue(), volume->maxValue()});
    const widgets::LegendData data{f.tf, lo, hi};
    legend = std::make_shared<const QImage>(widgets::legendImage(size, data, scale));
    legendAt = widgets::legendRect(size, scale).topLeft();
  }
  connect(dialog, &QProgressDialog::canceled, this, [exporter] { exporter->cancel(); });
  // The exporter lives in this poll until its frame ends: then it is released.
  connect(timer, &QTimer::timeout, this, [=, this] {
    const ProgressiveStatus st = exporter->status();
    dialog->setValue(int(1000 * st.progress));
    if (st.running) return;
    timer->stop();
    dialog->deleteLater();
    exporter_.reset();
    if (!st.converged) {
      if (st.error.empty())
        end(Outcome::Cancelled, tr("cancelled"));
      else
        end(Outcome::Failed, QString::fromStdString(st.error));
      return;
    }
    write(image, scene, r, legend, legendAt);
  });
  timer->start(30);
}

void ScreenshotExport::write(std::shared_ptr<Image> image, const Session& scene,
                             const ScreenshotRequest& r, std::shared_ptr<const QImage> legend,
                             QPoint legendAt) {
  // Encoding a large image takes a while: off the UI thread too.
  emit stage(tr("Writing %1...").arg(QFileInfo(r.path).fileName()));
  auto* writer = new QFutureWatcher<QString>(this);
  connect(writer, &QFutureWatcher<QString>::finished, this, [this, writer, r] {
    writer->deleteLater();
    const QString error = writer->result();
    if (error.isEmpty())
      end(Outcome::Written, r.path);
    else
      end(Outcome::Failed, error);
  });
  writer->setFuture(QtConcurrent::run(&writer_, [image, r, scene, legend, legendAt]() -> QString {
    try {
      if (legend) compositeOver(*image, *legend, legendAt);
      ImageWriteOptions wo;
      wo.background = glm::vec4(scene.background);
      wo.transparent = r.transparent;
      wo.metadata.emplace_back("description", toJson(scene).dump());
      wo.metadata.emplace_back("renderer", "fast");
      wo.metadata.emplace_back("simd", simdTargetName());
      writeImage(*image, r.path.toStdString(), wo);
      return {};
    } catch (const std::exception& e) {
      return QString::fromStdString(e.what());
    }
  }));
}

}  // namespace voxplore::app
