// TransferFunction: piecewise-linear colour c(v) and opacity a(v) over data values (rendering
// model, section 2). a(v) is the opacity of a slab of `referenceLength` world units; the
// extinction is sigma(v) = -ln(1 - a(v)) / u with a clamped to 1 - 1e-6.
#pragma once

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace voxplore {

struct OpacityPoint {
  double value = 0.0;
  double opacity = 0.0;
  bool operator==(const OpacityPoint&) const = default;
};

struct ColorPoint {
  double value = 0.0;
  glm::dvec3 color{0.0};
  bool operator==(const ColorPoint&) const = default;
};

/// Opacities at or above this are clamped to it (docs/rendering-model.md, section 2).
inline constexpr double kMaxOpacity = 1.0 - 1e-6;

struct TransferFunction {
  std::vector<OpacityPoint> opacity;  ///< sorted by value
  std::vector<ColorPoint> color;      ///< sorted by value
  /// World length the opacities refer to; <= 0 means "the volume's smallest spacing".
  double referenceLength = 0.0;

  bool operator==(const TransferFunction&) const = default;

  /// a(v), piecewise linear, constant outside the points; 0 when there are no points.
  double opacityAt(double v) const;
  /// c(v), piecewise linear, constant outside the points; white when there are no points.
  glm::dvec3 colorAt(double v) const;
  /// The reference length to use for a volume whose smallest spacing is `minSpacing`.
  double referenceLengthFor(double minSpacing) const {
    return referenceLength > 0.0 ? referenceLength : minSpacing;
  }
  /// Throws Error naming `what` and the field when points are unsorted, non-finite or out of
  /// range, or the reference length is not finite.
  void validate(const std::string& what) const;
};

/// Extinction sigma(v) for opacity a per length u: -ln(1 - min(a, kMaxOpacity)) / u.
double extinction(double opacity, double u);

/// The exact mean of sigma over values [va, vb] (either order) for the piecewise-linear opacity:
/// sum of closed-form integrals of -ln(1 - a(v)) per piece, divided by |vb - va|; for
/// |vb - va| below one part in 1e12 of the values' scale, sigma at the midpoint (never divides
/// by a vanishing difference). docs/rendering-model.md, section 4, pre-integration.
double meanExtinction(const TransferFunction& tf, double va, double vb, double u);
/// The mean of c(v) * sigma(v) over [va, vb] (Gauss-Legendre on every piece between the merged
/// colour and opacity breakpoints), used with meanExtinction for pre-integrated colour.
glm::dvec3 meanEmission(const TransferFunction& tf, double va, double vb, double u);

/// JSON form of the session format's `transferFunction` object.
nlohmann::json toJson(const TransferFunction& tf);
/// Parses and validates; `what` names the source in errors ("tf.json: opacity[2] ...").
TransferFunction transferFunctionFromJson(const nlohmann::json& j, const std::string& what);
/// Reads a transfer function file (or the transfer function of a session file).
TransferFunction loadTransferFunction(const std::string& path);
/// Writes the JSON file atomically (core/atomic_file.h); throws Error with one sentence.
void saveTransferFunction(const TransferFunction& tf, const std::string& path);

/// Built-in presets: ct-bone, ct-skin-bone, mri-brain, grayscale, cool-warm, viridis.
std::vector<std::string> presetNames();
/// A preset for a volume with values in [lo, hi]: presets in data units (the CT ones, in
/// Hounsfield units) are returned as they are; the others are mapped onto [lo, hi].
TransferFunction preset(const std::string& name, double lo, double hi);

/// The transfer function of the built-in sample (potential): clear near zero potential, blue
/// and red shells of growing opacity towards negative and positive charges.
TransferFunction potentialTransferFunction(double lo, double hi);

}  // namespace voxplore
