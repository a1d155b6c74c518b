// What a frame is rendered from: transfer function, camera, lighting and sampling settings.
// Every renderer path takes a FrameParams and computes the rendering model's image from it.
#pragma once

#include <cstdint>
#include <glm/vec4.hpp>
#include <string>

#include "core/camera.h"
#include "core/lighting.h"
#include "core/transfer_function.h"
#include "core/volume.h"
#include "render/clip.h"
#include "render/opaque_slices.h"

namespace voxplore {

/// docs/rendering-model.md, section 4.
struct Sampling {
  double step = 0.5;                      ///< dt = step * u
  double earlyTermination = 1.0 / 512.0;  ///< stop when A >= 1 - eps; 0 turns it off
  bool preIntegration = false;
  /// Constant sub-volumes (fast renderer, unlit): a node whose TF variation keeps one
  /// closed-form segment within deltaP of any sampling is integrated in closed form; 0 = off.
  double deltaP = 1.0 / 512.0;
  bool jitter = false;  ///< per-pixel j in [0,1) from a fixed hash
  int jitterSeed = 0;   ///< which jitter (pixelJitter's seed)
  /// Differential sampling: dt_k = rda * t_k clamped to [dtMin, dtMax] (world units); 0 = off.
  double rda = 0.0;
  double dtMin = 0.0, dtMax = 0.0;
  void validate(const std::string& what) const;
  bool operator==(const Sampling&) const = default;
};

/// What a ray computes (docs/rendering-model.md, section 10): the volume rendering integral, or
/// the maximum, minimum or mean of its samples mapped through the transfer function.
enum class RenderMode { Dvr, Mip, MinIp, Average, Iso };
const char* renderModeName(RenderMode mode);
RenderMode parseRenderMode(const std::string& name, const std::string& what);
/// The projection modes: MIP, MinIP and average.
inline bool projects(RenderMode m) {
  return m == RenderMode::Mip || m == RenderMode::MinIp || m == RenderMode::Average;
}

/// The isosurface mode's surface (docs/rendering-model.md, section 11).
struct Isosurface {
  double value = 0.0;    ///< V, in data units
  double opacity = 1.0;  ///< a_iso, in [0, 1]
  bool operator==(const Isosurface&) const = default;
};

enum class RendererKind { Fast, Reference };
const char* rendererKindName(RendererKind kind);
RendererKind parseRendererKind(const std::string& name, const std::string& what);

struct FrameParams {
  int width = 512, height = 512;
  TransferFunction tf;
  Camera camera;
  Lighting lighting;
  Sampling sampling;
  Clip clip;  ///< crop box and clip planes (docs/rendering-model.md, section 9)
  /// Opaque slice planes drawn into the image (docs/rendering-model.md, section 12); none by
  /// default.
  OpaqueSlices slices;
  RenderMode mode = RenderMode::Dvr;
  Isosurface iso;   ///< for RenderMode::Iso
  int threads = 0;  ///< 0 = all cores
  void validate(const std::string& what) const;
  bool operator==(const FrameParams&) const = default;
};

/// Counters a renderer reports per frame.
struct RenderStats {
  std::uint64_t rays = 0;     ///< rays that entered the volume's box
  std::uint64_t samples = 0;  ///< samples marched
  double ms = 0.0;
};

/// The frame's reference length u for a volume: the TF's, else the smallest spacing
/// (docs/rendering-model.md, section 2).
double referenceLength(const FrameParams& f, const Volume& v);

/// The most sample intervals a ray's lattice may put on the volume box's diagonal (model
/// section 8): no ray takes more than this many samples plus one.
inline constexpr double kMaxSamplesPerRay = 131072.0;  // 2^17

/// How finely a frame samples a volume, after the limits of docs/rendering-model.md, section 8: the
/// step in world units, dt = max(step u, D / 2^17) with D the length of the volume box's diagonal,
/// and differential sampling's [dtMin, dtMax] raised to the same floor. Both renderers sample with
/// these; where the floor changes nothing they are the frame's own values, bit for bit.
struct SampleSpacing {
  double dt = 0;                ///< world units
  double step = 0;              ///< dt in units of the reference length: the step used
  double dtMin = 0, dtMax = 0;  ///< differential sampling's bounds (world units)
  bool raised = false;          ///< the frame asked for a finer step than the floor allows
};
SampleSpacing sampleSpacing(const FrameParams& f, const Volume& v);
/// One sentence for the user when the floor raised a frame's step: what was asked, what is
/// taken, and why.
std::string stepRaisedNote(const FrameParams& f, const SampleSpacing& s);
/// The transfer function's transparent floor and ceiling (docs/rendering-model.md, section 10):
/// the largest v0 with a(v) = 0 for every v <= v0 (-inf when a > 0 below every point, +inf when
/// a = 0 everywhere), and the smallest v1 with a(v) = 0 for every v >= v1.
double transparentFloor(const TransferFunction& tf);
double transparentCeiling(const TransferFunction& tf);
/// A projection mode's pixel for the ray's value v: (a(v) c(v), a(v)), premultiplied.
glm::dvec4 projectedPixel(const TransferFunction& tf, double v);

/// Gradients at or below this length are unlit (docs/rendering-model.md, section 5).
double gradientFloor(const Volume& v);
/// The world direction towards a fixed light given relative to the camera (docs/rendering-model.md,
/// section 5).
glm::dvec3 fixedLightDirection(const Lighting& l, const CameraFrame& camera);

/// The transfer function a volume opens with when none is given: CT presets for CT-like data,
/// else grayscale over the data range.
TransferFunction defaultTransferFunction(const Volume& v);
/// The same for values [lo, hi] (a series' range over all its steps) of the volume's type.
TransferFunction defaultTransferFunction(const Volume& v, double lo, double hi);

/// The isovalue a volume's isosurface mode starts at: the middle of the values the transfer
/// function shows (between its transparent floor and ceiling, within the volume's range), as
/// contour filters start in the middle of the data range.
double defaultIsovalue(const TransferFunction& tf, const Volume& v);

/// The per-pixel jitter j in [0, 1) (a fixed hash of the pixel, so frames repeat exactly);
/// seed s > 0 rotates it by s times the golden ratio (progressive refinement passes).
double pixelJitter(int px, int py, int seed = 0);

}  // namespace voxplore
