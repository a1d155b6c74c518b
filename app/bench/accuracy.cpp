#include "bench/accuracy.h"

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

std::string stepName(double step) {
  const double inv = 1.0 / step;
  if (inv == std::floor(inv)) return format("1/", static_cast<long long>(inv));
  return num(step);
}

}  // namespace

FrameParams referenceFrame(FrameParams f, double step) {
  f.sampling = Sampling();
  f.sampling.step = step;
  f.sampling.earlyTermination = 0;
  return f;
}

ConvergedStep findConvergedStep(const Volume& volume, const FrameParams& frame, double start,
                                std::ostream& err, double tolerance, double finest) {
  ConvergedStep c;
  c.step = start;
  auto render = [&](double step) {
    err << "bench: finding the converged reference's step: step " << stepName(step) << "\n";
    return renderReference(volume, referenceFrame(frame, step));
  };
  Image coarse = render(c.step);
  while (true) {
    Image fine = render(c.step / 2);
    c.maxAbs = compareImages(coarse, fine).maxAbs;
    c.converged = c.maxAbs <= tolerance;
    if (c.converged || c.step / 4 < finest) return c;
    c.step /= 2;
    coarse = std::move(fine);
  }
}

std::string describeConvergedStep(const ConvergedStep& c) {
  return format("step ", stepName(c.step), " (against ", stepName(c.step / 2), ": max abs ",
                num(c.maxAbs * 255.0), "/255, ",
                c.converged ? "shown converged" : "not shown converged within the finest step",
                ")");
}

std::vector<Image> convergedReferences(const Volume& volume, const std::vector<FrameParams>& views,
                                       std::ostream& err, double step) {
  if (!(step > 0 && step <= kConvergedStep))
    fail(
        "the converged reference needs a step from 0 to 1/32 (docs/rendering-model.md, section 7), "
        "not ",
        step);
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

}  // namespace voxplore::cli
