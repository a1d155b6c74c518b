// The reference renderer: the rendering model's discretised integral (sections 3-5) in double
// precision with no skipping of any kind; early termination only as the frame sets it. It is
// the ground truth every other path is measured against. Multithreaded over rows with oneTBB;
// every pixel is computed independently, so the image is identical for any thread count.
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include "core/image.h"
#include "core/volume.h"
#include "render/frame.h"

namespace voxplore {

/// Trilinear interpolant of the voxels and its analytic gradient in world units
/// (docs/rendering-model.md, sections 1 and 5).
class TrilinearField {
 public:
  explicit TrilinearField(const Volume& volume);
  /// f at world position p (clamped into the box); gradient written when `gradient` != null.
  double sample(glm::dvec3 p, glm::dvec3* gradient = nullptr) const;

 private:
  const Volume& v_;
  glm::dvec3 origin_, invSpacing_;
};

/// docs/rendering-model.md, section 5 in double precision: the lit colour of a sample of unlit
/// colour c with gradient g (world units) on a ray of unit direction w, clamped to [0, 1]. Lighting
/// off gives c.
class Shader {
 public:
  Shader(const Volume& volume, const FrameParams& frame);
  glm::dvec3 shade(glm::dvec3 c, glm::dvec3 g, glm::dvec3 w) const;
  /// shade() with a unit normal given, whatever the gradient floor (a cap's cut face).
  glm::dvec3 shadeNormal(glm::dvec3 c, glm::dvec3 n, glm::dvec3 w) const;
  bool lit() const { return lit_; }

 private:
  Lighting lighting_;
  bool lit_, specular_;
  glm::dvec3 fixedL_;  ///< world direction towards a fixed light
  double gradientFloor_;
};

/// A capped cut's pixel (docs/rendering-model.md, section 9): for a ray entering the clipped
/// region through a cut with unit normal `normal` where the field's value is v, (c_lit, 1) when
/// the transfer function's opacity at v is above 0; nothing otherwise.
std::optional<glm::dvec4> capPixel(const TransferFunction& tf, const Shader& shader, double v,
                                   glm::dvec3 normal, glm::dvec3 w);

/// The colour and opacity a ray accumulates; exposed for tests of single rays.
struct RaySample {
  glm::dvec4 rgba{0.0};  ///< premultiplied
  std::uint64_t samples = 0;
  bool entered = false;
  /// The ray's parameter at the point its pixel shows (probePixel): DVR the first sample where
  /// the accumulated opacity reaches one half, MIP and MinIP the sample holding the maximum or
  /// minimum; NaN where there is none (the average, or too little opacity).
  double shown = std::numeric_limits<double>::quiet_NaN();
  /// A projection mode's value of the ray (its maximum, minimum or mean); NaN for DVR.
  double projected = std::numeric_limits<double>::quiet_NaN();
};

/// Integrates one ray (docs/rendering-model.md, sections 3-5), jitter j in [0, 1). With `trace`,
/// appends the accumulated (C, A) after every sample (for tests of how a ray accumulates).
RaySample integrateRayReference(const Volume& volume, const FrameParams& frame, const Ray& ray,
                                double jitter = 0.0, std::vector<glm::dvec4>* trace = nullptr);

/// What the pixel under the cursor shows: the world point of RaySample::shown on the pixel's
/// ray (the reference renderer's, of the model), its voxel-index position and the field's value
/// there; `hit` false where the pixel shows no point. The average shows no one point: its
/// `value` is the ray's mean (`hasValue`).
struct Probe {
  bool hit = false;
  bool hasValue = false;
  glm::dvec3 world{0.0}, index{0.0};
  double value = 0.0;
};
Probe probePixel(const Volume& volume, const FrameParams& frame, int px, int py);

/// Renders the frame; stats (rays, samples, ms) are written when given.
Image renderReference(const Volume& volume, const FrameParams& frame, RenderStats* stats = nullptr,
                      const Progress& progress = {});

}  // namespace voxplore
