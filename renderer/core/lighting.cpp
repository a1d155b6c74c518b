#include "core/lighting.h"

#include "core/error.h"

namespace voxplore {

const char* lightingModeName(LightingMode m) {
  switch (m) {
    case LightingMode::Off:
      return "off";
    case LightingMode::Diffuse:
      return "diffuse";
    case LightingMode::Phong:
      return "phong";
  }
  return "phong";
}

LightingMode parseLightingMode(const std::string& n, const std::string& what) {
  if (n == "off") return LightingMode::Off;
  if (n == "diffuse") return LightingMode::Diffuse;
  if (n == "phong") return LightingMode::Phong;
  fail(what, " = '", n, "', must be off, diffuse or phong");
}

void Lighting::validate(const std::string& what) const {
  requireInRange(ka, 0, 1e3, what, "lighting.ka");
  requireInRange(kd, 0, 1e3, what, "lighting.kd");
  requireInRange(ks, 0, 1e3, what, "lighting.ks");
  requireInRange(shininess, 0, 1e4, what, "lighting.shininess");
  requireInRange(azimuth, -360, 360, what, "lighting.light.azimuth");
  requireInRange(elevation, -90, 90, what, "lighting.light.elevation");
}

}  // namespace voxplore
