// How samples are lit (docs/rendering-model.md, section 5): the lighting mode and the Phong
// coefficients. Below render/ because the kernels' parameters name the mode too.
#pragma once

#include <string>

namespace voxplore {

enum class LightingMode { Off, Diffuse, Phong };
/// "off", "diffuse" or "phong".
const char* lightingModeName(LightingMode mode);
/// The mode of its name; throws Error naming `what` for any other text.
LightingMode parseLightingMode(const std::string& name, const std::string& what);

/// docs/rendering-model.md, section 5.
struct Lighting {
  LightingMode mode = LightingMode::Phong;
  double ka = 0.2, kd = 0.7, ks = 0.3, shininess = 16.0;
  bool headlight = true;   ///< l = -w; otherwise azimuth/elevation relative to the camera
  double azimuth = 0.0;    ///< degrees, 0 = towards the eye; positive to the right
  double elevation = 0.0;  ///< degrees, positive up
  /// Throws Error naming `what` and the key for a coefficient or angle out of range.
  void validate(const std::string& what) const;
  bool operator==(const Lighting&) const = default;
};

}  // namespace voxplore
