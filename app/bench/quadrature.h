// The quadrature study (`voxplore bench --quadrature`): the same rendering integral (model
// section 3) discretised five ways, in double precision without skipping or early termination,
// each against a fine midpoint reference. It shows why lit images converge only to first order
// in the step: the gradient of the trilinear interpolant (docs/rendering-model.md, section 5) jumps
// at every cell face, so the shaded colour is discontinuous along a ray, and only quadratures that
// respect the faces gain from smoothness.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/volume.h"
#include "render/frame.h"

namespace voxplore::cli {

enum class Quadrature {
  SegmentStart,   ///< each segment's sample at its start (the model's; both renderers)
  Trapezoid,      ///< both ends, the colours weighted by their extinction
  Midpoint,       ///< the segment's centre
  FaceTrapezoid,  ///< both ends, weighted by where the segment crosses a cell face
  FaceSplit,      ///< split at every cell face, the midpoint of each piece
};

const std::vector<Quadrature>& allQuadratures();
const char* quadratureName(Quadrature q);

/// Renders the frame with quadrature q at `step` (in units of the reference length), in double
/// precision over all threads, without early termination or jitter (the frame's sampling is
/// otherwise ignored).
Image renderQuadrature(const Volume& volume, const FrameParams& frame, double step, Quadrature q);

struct QuadratureRow {
  Quadrature quadrature;
  double step = 0;
  double rmse = 0, maxAbs = 0;
  long long pixelsOver = 0;  ///< pixels with some channel off by more than 1/255
};

/// Every quadrature at every step against the midpoint quadrature at `referenceStep`.
std::vector<QuadratureRow> quadratureStudy(const Volume& volume, const FrameParams& frame,
                                           const std::vector<double>& steps, double referenceStep,
                                           std::ostream& err);

/// The rows as a markdown table.
void writeQuadratureMarkdown(const std::vector<QuadratureRow>& rows, std::ostream& out);

}  // namespace voxplore::cli
