#include "accuracy.h"

#include <QBuffer>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <mutex>
#include <ostream>

#include "core/error.h"
#include "core/timing.h"
#include "io/file_util.h"
#include "render/progressive.h"
#include "render/quality.h"
#include "render/reference_renderer.h"

namespace voxplore::cli {
namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// Pools per-view errors: RMSE over all pixels of all views (views have equal sizes), the
/// largest channel difference of any.
struct Pooled {
  double sumSq = 0, maxAbs = 0;
  int n = 0;
  void add(const ImageError& e) {
    sumSq += e.rmse * e.rmse;
    maxAbs = std::max(maxAbs, e.maxAbs);
    ++n;
  }
  void into(AccuracyPoint& p) const {
    p.rmse = std::sqrt(sumSq / std::max(n, 1));
    p.psnr = p.rmse > 0 ? 20.0 * std::log10(1.0 / p.rmse) : std::numeric_limits<double>::infinity();
    p.maxAbs = maxAbs;
  }
};

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(4) << v;
  return s.str();
}

/// The view as the reference renderer draws it for comparisons: at `step`, no jitter, no
/// early termination (the converged image: no termination, no skipping).
FrameParams referenceFrame(FrameParams f, double step) {
  f.sampling = Sampling();
  f.sampling.step = step;
  f.sampling.earlyTermination = 0;
  return f;
}

std::string stepName(double step) {
  const double inv = 1.0 / step;
  if (inv == std::floor(inv)) return format("1/", static_cast<long long>(inv));
  return num(step);
}

}  // namespace

std::vector<Image> convergedReferences(const Volume& volume, const std::vector<FrameParams>& views,
                                       std::ostream& err, double step) {
  if (!(step > 0 && step <= kConvergedStep))
    fail("the converged reference needs a step from 0 to 1/32 (model section 7), not ", step);
  std::vector<Image> out;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const FrameParams f = referenceFrame(views[i], step);
    err << "bench: converged reference, view " << i + 1 << "/" << views.size() << " (step "
        << stepName(step) << ")\n";
    out.push_back(renderReference(volume, f));
  }
  return out;
}

AccuracyPoint referenceSelfCheck(const Volume& volume, const std::vector<FrameParams>& views,
                                 const std::vector<Image>& converged, double step,
                                 std::ostream& err) {
  AccuracyPoint p{"reference", "step " + stepName(2 * step)};
  Pooled pooled;
  std::vector<double> ms;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const FrameParams f = referenceFrame(views[i], 2 * step);
    err << "bench: reference self-check, view " << i + 1 << "/" << views.size() << " (step "
        << stepName(2 * step) << ")\n";
    RenderStats st;
    pooled.add(compareImages(renderReference(volume, f, &st), converged[i]));
    ms.push_back(st.ms);
  }
  p.ms = median(ms);
  pooled.into(p);
  return p;
}

std::vector<AccuracyPoint> sweepAccuracy(const Volume& volume,
                                         const std::shared_ptr<FastRenderer>& fast,
                                         const std::vector<FrameParams>& views,
                                         const std::vector<Image>& converged,
                                         const AccuracySweep& sweep, std::ostream& err) {
  std::vector<AccuracyPoint> points;
  auto measure = [&](const std::string& family, const std::string& value,
                     const std::function<void(FrameParams&)>& edit) {
    AccuracyPoint p{family, value};
    Pooled pooled;
    std::vector<double> ms;
    for (std::size_t i = 0; i < views.size(); ++i) {
      FrameParams f = views[i];
      edit(f);
      std::vector<double> reps;
      Image img;
      for (int r = 0; r < std::max(sweep.repeats, 1); ++r) {
        FastStats st;
        fast->render(f, img, &st);
        reps.push_back(st.renderMs);
      }
      ms.push_back(median(reps));
      pooled.add(compareImages(img, converged[i]));
    }
    p.ms = median(ms);
    pooled.into(p);
    points.push_back(p);
  };
  const double u = referenceLength(views.front(), volume);
  err << "bench: sweeping steps\n";
  for (bool pre : {false, true})
    for (double step : {2.0, 1.0, 0.5, 0.25, 0.125})
      measure(pre ? "pre-integration" : "step", num(step), [&](FrameParams& f) {
        f.sampling.step = step;
        f.sampling.preIntegration = pre;
      });
  if (sweep.allFamilies) {
    err << "bench: sweeping early termination, delta_p, differential sampling\n";
    for (double eps : {0.0, 1.0 / 512, 1.0 / 128, 1.0 / 32, 0.1})
      measure("early termination", num(eps),
              [&](FrameParams& f) { f.sampling.earlyTermination = eps; });
    for (double dp : {0.0, 1.0 / 2048, 1.0 / 512, 1.0 / 128, 1.0 / 32})
      measure("delta_p", num(dp), [&](FrameParams& f) { f.sampling.deltaP = dp; });
    for (double rda : {0.0005, 0.001, 0.002, 0.005})
      measure("differential", "rda " + num(rda), [&](FrameParams& f) {
        f.sampling.rda = rda;
        f.sampling.dtMin = 0.125 * u;
        f.sampling.dtMax = 2.0 * u;
      });
    err << "bench: the reference's own lattice\n";
    measure("reference lattice", "step " + num(sweep.referenceStep), [&](FrameParams& f) {
      f = referenceFrame(f, sweep.referenceStep);  // the converged reference's sampling
      f.sampling.deltaP = 0;
    });
  }
  for (const auto& q : qualityPresetNames())
    measure("preset", q, [&](FrameParams& f) { applyQuality(qualityPreset(q), f); });

  if (sweep.allFamilies) {
    // Progressive passes of the `default` preset as the application shows them: each pass's
    // image (coarse passes upsampled as the view does), timed from start() to the pass's end,
    // then jittered refinement passes averaged in.
    err << "bench: progressive passes\n";
    ProgressiveSettings settings;
    settings.refinementPasses = 4;
    const int passes = int(settings.scales.size()) + settings.refinementPasses;
    std::vector<Pooled> pooled(static_cast<std::size_t>(passes));
    std::vector<std::vector<double>> ms(static_cast<std::size_t>(passes));
    for (std::size_t i = 0; i < views.size(); ++i) {
      FrameParams f = views[i];
      applyQuality(qualityPreset("default"), f);
      std::vector<Image> shown(static_cast<std::size_t>(passes), Image(f.width, f.height));
      std::vector<double> doneMs(static_cast<std::size_t>(passes), 0.0);
      std::mutex m;
      Clock::time_point t0;
      {
        ProgressiveRenderer progressive(fast, [&](const PassTile& t) {
          if (t.pass < 0 || t.pass >= passes) return;
          Image& img = shown[static_cast<std::size_t>(t.pass)];
          for (int y = 0; y < t.pixels.height; ++y)
            for (int x = 0; x < t.pixels.width; ++x)
              for (int fy = (t.y + y) * t.scale; fy < std::min((t.y + y + 1) * t.scale, img.height);
                   ++fy)
                for (int fx = (t.x + x) * t.scale;
                     fx < std::min((t.x + x + 1) * t.scale, img.width); ++fx)
                  img.at(fx, fy) = t.pixels.at(x, y);
          if (t.lastOfPass) {
            std::lock_guard<std::mutex> lock(m);
            doneMs[static_cast<std::size_t>(t.pass)] = msSince(t0);
          }
        });
        t0 = Clock::now();
        progressive.start(f, settings);
        if (!progressive.waitIdle(600000))
          fail("bench: a progressive frame did not finish in 10 minutes");
        const std::string e = progressive.status().error;
        if (!e.empty()) fail("bench: progressive rendering failed: ", e);
      }
      for (int p = 0; p < passes; ++p) {
        pooled[static_cast<std::size_t>(p)].add(
            compareImages(shown[static_cast<std::size_t>(p)], converged[i]));
        ms[static_cast<std::size_t>(p)].push_back(doneMs[static_cast<std::size_t>(p)]);
      }
    }
    for (int p = 0; p < passes; ++p) {
      const int scales = int(settings.scales.size());
      const std::string value =
          p < scales ? "pass 1/" + std::to_string(settings.scales[static_cast<std::size_t>(p)])
                     : "refined x" + std::to_string(p - scales + 1);
      AccuracyPoint point{"progressive", value};
      point.ms = median(ms[static_cast<std::size_t>(p)]);
      pooled[static_cast<std::size_t>(p)].into(point);
      points.push_back(point);
    }
  }
  markParetoFront(points);
  return points;
}

void markParetoFront(std::vector<AccuracyPoint>& points) {
  for (auto& p : points) {
    p.pareto = true;
    for (const auto& q : points)
      if (&q != &p && q.ms <= p.ms && q.rmse <= p.rmse && (q.ms < p.ms || q.rmse < p.rmse)) {
        p.pareto = false;
        break;
      }
  }
}

double distanceFromFront(const AccuracyPoint& p, const std::vector<AccuracyPoint>& points) {
  double worst = 1.0;
  for (const auto& q : points)
    if (q.ms > 0 && q.rmse > 0) worst = std::max(worst, std::min(p.ms / q.ms, p.rmse / q.rmse));
  return worst - 1.0;
}

std::string frontStatus(const AccuracyPoint& p, const std::vector<AccuracyPoint>& points) {
  if (p.pareto) return "on the front";
  const double d = distanceFromFront(p, points);
  if (d <= 0.05)
    return format(std::fixed, std::setprecision(1), "within ", 100 * d, "% of the front");
  return format(std::fixed, std::setprecision(0), 100 * d, "% from the front");
}

void writeAccuracyMarkdown(const std::vector<AccuracyPoint>& points, std::ostream& out) {
  out << "| family | setting | ms | RMSE | PSNR dB | max abs | max abs x255 | front |\n"
      << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& p : points) {
    out << "| " << p.family << " | " << p.value << " | " << std::fixed << std::setprecision(1)
        << p.ms << " | " << std::defaultfloat << std::setprecision(3) << p.rmse << " | "
        << std::fixed << std::setprecision(1) << p.psnr << " | " << std::defaultfloat
        << std::setprecision(3) << p.maxAbs << " | " << std::fixed << std::setprecision(2)
        << p.maxAbs * 255 << " | " << frontStatus(p, points) << std::defaultfloat << " |\n";
  }
}

namespace {
/// QPainter's text needs a QGuiApplication; the command line has none, so one is made here on
/// the offscreen platform.
void ensureGuiApplication() {
  if (QGuiApplication::instance()) return;
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  static int argc = 1;
  static char name[] = "voxplore";
  static char* argv[] = {name, nullptr};
  static QGuiApplication* app = new QGuiApplication(argc, argv);
  (void)app;
}
}  // namespace

void writeAccuracyPlot(const std::vector<AccuracyPoint>& points, const std::string& title,
                       const std::string& path, double referenceRmse) {
  ensureGuiApplication();
  const int W = 1400, H = 900, left = 110, right = 330, top = 70, bottom = 90;
  QImage image(W, H, QImage::Format_RGB32);
  image.fill(Qt::white);
  QPainter p(&image);
  p.setRenderHint(QPainter::Antialiasing);
  double xmin = 1e300, xmax = 0, ymin = 1e300, ymax = 0;
  for (const auto& pt : points) {
    xmin = std::min(xmin, std::max(pt.ms, 1e-3));
    xmax = std::max(xmax, pt.ms);
    ymin = std::min(ymin, std::max(pt.rmse, 1e-7));
    ymax = std::max(ymax, pt.rmse);
  }
  if (referenceRmse > 0) ymin = std::min(ymin, referenceRmse);
  const double lx0 = std::floor(std::log10(xmin / 1.2)), lx1 = std::ceil(std::log10(xmax * 1.2));
  const double ly0 = std::floor(std::log10(ymin / 1.2)), ly1 = std::ceil(std::log10(ymax * 1.2));
  const double pw = W - left - right, ph = H - top - bottom;
  auto X = [&](double ms) {
    return left + pw * (std::log10(std::max(ms, 1e-3)) - lx0) / std::max(lx1 - lx0, 1.0);
  };
  auto Y = [&](double e) {
    return top + ph * (1.0 - (std::log10(std::max(e, 1e-7)) - ly0) / std::max(ly1 - ly0, 1.0));
  };
  // Grid and decade labels (with 2 and 5 in between on the time axis).
  QFont font = p.font();
  font.setPixelSize(16);
  p.setFont(font);
  for (double d = lx0; d <= lx1; ++d)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, d);
      if (std::log10(v) > lx1 + 1e-9) continue;
      p.setPen(QPen(QColor(m == 1 ? 200 : 230, m == 1 ? 200 : 230, m == 1 ? 200 : 230), 1));
      p.drawLine(QPointF(X(v), top), QPointF(X(v), top + ph));
      p.setPen(Qt::black);
      p.drawText(QRectF(X(v) - 40, top + ph + 6, 80, 22), Qt::AlignCenter,
                 QString::number(v, 'g', 6));
    }
  for (double d = ly0; d <= ly1; ++d) {
    const double v = std::pow(10.0, d);
    p.setPen(QPen(QColor(200, 200, 200), 1));
    p.drawLine(QPointF(left, Y(v)), QPointF(left + pw, Y(v)));
    p.setPen(Qt::black);
    p.drawText(QRectF(0, Y(v) - 11, left - 10, 22), Qt::AlignRight | Qt::AlignVCenter,
               QString("1e%1").arg(int(d)));
  }
  p.setPen(QPen(Qt::black, 1.5));
  p.drawRect(QRectF(left, top, pw, ph));
  p.drawText(QRectF(left, H - 50, pw, 30), Qt::AlignCenter,
             "ms per frame (median over the views; progressive: from start to the pass's end)");
  p.save();
  p.translate(28, top + ph / 2);
  p.rotate(-90);
  p.drawText(QRectF(-ph / 2, -14, ph, 28), Qt::AlignCenter, "RMSE against the converged reference");
  p.restore();
  font.setPixelSize(20);
  font.setBold(true);
  p.setFont(font);
  p.drawText(QRectF(left, 15, pw, 40), Qt::AlignCenter, QString::fromStdString(title));
  font.setPixelSize(15);
  font.setBold(false);
  p.setFont(font);

  // One curve per family, in the order the families first appear, points sorted by time.
  const QColor palette[] = {QColor(31, 119, 180),  QColor(255, 127, 14),  QColor(44, 160, 44),
                            QColor(214, 39, 40),   QColor(148, 103, 189), QColor(140, 86, 75),
                            QColor(227, 119, 194), QColor(23, 190, 207)};
  std::vector<std::string> families;
  for (const auto& pt : points)
    if (std::find(families.begin(), families.end(), pt.family) == families.end())
      families.push_back(pt.family);
  for (std::size_t fi = 0; fi < families.size(); ++fi) {
    std::vector<AccuracyPoint> fam;
    for (const auto& pt : points)
      if (pt.family == families[fi]) fam.push_back(pt);
    std::sort(fam.begin(), fam.end(), [](const auto& a, const auto& b) { return a.ms < b.ms; });
    const QColor c = palette[fi % 8];
    QPainterPath curve;
    for (std::size_t i = 0; i < fam.size(); ++i) {
      const QPointF q(X(fam[i].ms), Y(fam[i].rmse));
      if (i == 0)
        curve.moveTo(q);
      else
        curve.lineTo(q);
    }
    p.setPen(QPen(c, 2));
    p.setBrush(Qt::NoBrush);
    p.drawPath(curve);
    p.setBrush(c);
    for (const auto& pt : fam) p.drawEllipse(QPointF(X(pt.ms), Y(pt.rmse)), 4.5, 4.5);
    // Legend.
    const double ly = top + 10 + 26.0 * double(fi);
    p.setPen(QPen(c, 3));
    p.drawLine(QPointF(W - right + 20, ly + 10), QPointF(W - right + 50, ly + 10));
    p.setPen(Qt::black);
    p.drawText(QRectF(W - right + 58, ly, right - 60, 22), Qt::AlignLeft | Qt::AlignVCenter,
               QString::fromStdString(families[fi]));
  }
  // The Pareto front, as a dashed line through its points.
  std::vector<AccuracyPoint> front;
  for (const auto& pt : points)
    if (pt.pareto) front.push_back(pt);
  std::sort(front.begin(), front.end(), [](const auto& a, const auto& b) { return a.ms < b.ms; });
  QPainterPath frontPath;
  for (std::size_t i = 0; i < front.size(); ++i) {
    const QPointF q(X(front[i].ms), Y(front[i].rmse));
    if (i == 0)
      frontPath.moveTo(q);
    else
      frontPath.lineTo(q);
  }
  p.setBrush(Qt::NoBrush);
  p.setPen(QPen(Qt::black, 2.5, Qt::DashLine));
  p.drawPath(frontPath);
  for (const auto& pt : front) p.drawEllipse(QPointF(X(pt.ms), Y(pt.rmse)), 8, 8);
  const double fy = top + 10 + 26.0 * double(families.size()) + 10;
  p.drawLine(QPointF(W - right + 20, fy + 10), QPointF(W - right + 50, fy + 10));
  p.setPen(Qt::black);
  p.drawText(QRectF(W - right + 58, fy, right - 60, 22), Qt::AlignLeft | Qt::AlignVCenter,
             "Pareto front (ringed)");
  // The converged reference's own error (the reference at twice its step against it).
  if (referenceRmse > 0) {
    const double y = Y(referenceRmse);
    p.setPen(QPen(QColor(120, 120, 120), 2, Qt::DotLine));
    p.drawLine(QPointF(left, y), QPointF(left + pw, y));
    p.drawLine(QPointF(W - right + 20, fy + 36), QPointF(W - right + 50, fy + 36));
    p.setPen(Qt::black);
    p.drawText(QRectF(W - right + 58, fy + 26, right - 60, 22), Qt::AlignLeft | Qt::AlignVCenter,
               "reference at 2x its step");
  }
  // The default preset.
  for (const auto& pt : points)
    if (pt.family == "preset" && pt.value == "default") {
      const QPointF q(X(pt.ms), Y(pt.rmse));
      p.setPen(QPen(QColor(200, 0, 0), 3));
      p.drawEllipse(q, 13, 13);
      p.drawText(QRectF(q.x() + 16, q.y() - 30, 460, 22), Qt::AlignLeft | Qt::AlignVCenter,
                 QString("default preset: %1, max abs %2/255")
                     .arg(QString::fromStdString(frontStatus(pt, points)))
                     .arg(pt.maxAbs * 255, 0, 'f', 2));
    }
  p.end();
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!image.save(&buffer, "PNG")) fail(baseName(path), ": cannot encode the plot as PNG");
  writeFileAtomic(path, std::string(bytes.constData(), static_cast<std::size_t>(bytes.size())));
}

}  // namespace voxplore::cli
