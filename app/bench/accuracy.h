// Time against error (`voxplore bench --accuracy`): every quality setting family swept on a set
// of views, each point's median ms per frame against its error versus the converged reference
// (reference renderer, step 1/32), the Pareto front of (ms, RMSE), and a plot of it.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "core/image.h"
#include "render/fast_renderer.h"
#include "render/frame.h"
#include "render/quality.h"

namespace voxplore::cli {

struct AccuracyPoint {
  std::string family;  ///< "step", "pre-integration", "early termination", "progressive", ...
  std::string value;   ///< the setting's value, e.g. "0.25"
  double ms = 0;       ///< median over the views (progressive: from start to the pass's end)
  double rmse = 0, psnr = 0, maxAbs = 0;  ///< pooled over the views
  bool pareto = false;                    ///< on the (ms, RMSE) Pareto front of its scene
};

/// What to sweep: which families, and how many renders per view and point (median).
struct AccuracySweep {
  bool allFamilies = true;  ///< false: steps (with and without pre-integration) and presets only
  int repeats = 1;
  /// The converged reference's step: with allFamilies, the fast renderer is also measured with
  /// the reference's own sampling at that step (referenceFrame: no early termination) and
  /// delta_p off, the floor of its single-precision tables and arithmetic.
  double referenceStep = kConvergedStep;
};

/// The view as the reference renderer draws it for comparisons: at `step`, no jitter, no
/// early termination (the converged image: no termination, no skipping).
FrameParams referenceFrame(FrameParams f, double step);

/// A converged reference's step shown converged (docs/rendering-model.md, section 7): from
/// `start`, halved until the reference renderer at s and at s/2 differ on `frame` by at most
/// `tolerance` (max abs), or until s/2 would pass `finest`. `maxAbs` is the difference of the
/// last pair; `converged` whether it is within the tolerance.
struct ConvergedStep {
  double step = kConvergedStep;
  double maxAbs = 0.0;
  bool converged = false;
};
/// Well under 1/255: where a reference and its own half step agree this closely, the
/// reference's remaining error (about as large again) cannot move an 8-bit pixel's error.
inline constexpr double kConvergedTolerance = 0.25 / 255.0;
inline constexpr double kFinestReferenceStep = 1.0 / 256.0;
ConvergedStep findConvergedStep(const Volume& volume, const FrameParams& frame, double start,
                                std::ostream& err, double tolerance = kConvergedTolerance,
                                double finest = kFinestReferenceStep);
/// "step 1/64 (against 1/128: max abs 0.21/255, converged)" for the reports.
std::string describeConvergedStep(const ConvergedStep& c);

/// Renders the converged reference of every view: the reference renderer at `step` (<= 1/32)
/// without early termination.
std::vector<Image> convergedReferences(const Volume& volume, const std::vector<FrameParams>& views,
                                       std::ostream& err, double step = kConvergedStep);

/// The reference renderer at twice `step` against the converged images (rendered at `step`):
/// how far the reference itself still is from converging (errors fall about as the step, so
/// the converged reference is about that far again from the exact integral). ms is the median
/// reference render time.
AccuracyPoint referenceSelfCheck(const Volume& volume, const std::vector<FrameParams>& views,
                                 const std::vector<Image>& converged, double step,
                                 std::ostream& err);

/// Sweeps the families for the views (each a full frame: camera, TF, lighting, base sampling)
/// against their converged references; marks the Pareto front.
std::vector<AccuracyPoint> sweepAccuracy(const Volume& volume,
                                         const std::shared_ptr<FastRenderer>& fast,
                                         const std::vector<FrameParams>& views,
                                         const std::vector<Image>& converged,
                                         const AccuracySweep& sweep, std::ostream& err);

/// Marks the points on the Pareto front of (ms, RMSE): no other point is at least as fast and
/// at least as accurate and better in one.
void markParetoFront(std::vector<AccuracyPoint>& points);

/// How far `p` is from the front: 0 when on it, else the smallest factor f - 1 such that no
/// point is both faster and more accurate than p by more than f (0.05 = "within 5%").
double distanceFromFront(const AccuracyPoint& p, const std::vector<AccuracyPoint>& points);

/// "on the front", "within 3.2% of the front" (up to 5%) or "12% from the front".
std::string frontStatus(const AccuracyPoint& p, const std::vector<AccuracyPoint>& points);

/// Writes the markdown table of the points.
void writeAccuracyMarkdown(const std::vector<AccuracyPoint>& points, std::ostream& out);

/// Draws ms (log) against RMSE (log), one curve per family, the Pareto front and the default
/// preset marked, and (when > 0) the reference's own RMSE as a dotted line, with Qt's painter,
/// and writes it as PNG. Throws Error when it cannot write.
void writeAccuracyPlot(const std::vector<AccuracyPoint>& points, const std::string& title,
                       const std::string& path, double referenceRmse = 0);

}  // namespace voxplore::cli
