// The generated scenes the fast renderer is held to the reference renderer on (every mode and
// option is tested on these): small images of procedural volumes of every voxel type, every
// lighting mode, both projections, a camera inside the volume and pre-integration.
#pragma once

#include <glm/vec3.hpp>

#include "core/volume.h"
#include "procedural/procedural.h"
#include "render/frame.h"

namespace voxplore::test {

struct Scene {
  const char* name;
  ProceduralKind kind;
  Dims dims;
  VoxelType type;
  LightingMode lighting;
  Projection projection;
  bool inside;          // camera inside the volume
  bool preIntegration;  // both renderers pre-integrate
  double step;
};

inline const Scene kScenes[] = {
    {"ml_uint8_unlit_perspective",
     ProceduralKind::MarschnerLobb,
     {41, 41, 41},
     VoxelType::UInt8,
     LightingMode::Off,
     Projection::Perspective,
     false,
     false,
     0.5},
    {"potential_float_phong_perspective",
     ProceduralKind::Potential,
     {40, 36, 32},
     VoxelType::Float32,
     LightingMode::Phong,
     Projection::Perspective,
     false,
     false,
     0.5},
    {"turbulence_uint16_diffuse_orthographic",
     ProceduralKind::Turbulence,
     {33, 40, 29},
     VoxelType::UInt16,
     LightingMode::Diffuse,
     Projection::Orthographic,
     false,
     false,
     0.7},
    {"shells_float_phong_inside",
     ProceduralKind::Shells,
     {40, 40, 40},
     VoxelType::Float32,
     LightingMode::Phong,
     Projection::Perspective,
     true,
     false,
     0.5},
    {"sphere_uint16_unlit_orthographic",
     ProceduralKind::Sphere,
     {30, 30, 30},
     VoxelType::UInt16,
     LightingMode::Off,
     Projection::Orthographic,
     false,
     false,
     0.25},
    {"mixing_float_unlit_preintegrated",
     ProceduralKind::MixingLayer,
     {36, 36, 36},
     VoxelType::Float32,
     LightingMode::Off,
     Projection::Perspective,
     false,
     true,
     1.0},
    {"ml_uint8_phong_preintegrated",
     ProceduralKind::MarschnerLobb,
     {33, 33, 33},
     VoxelType::UInt8,
     LightingMode::Phong,
     Projection::Perspective,
     false,
     true,
     0.5},
};

inline FrameParams frameFor(const Scene& s, const Volume& v) {
  FrameParams f;
  f.width = 48;
  f.height = 40;
  f.tf = s.kind == ProceduralKind::Potential ? potentialTransferFunction(v.minValue(), v.maxValue())
                                             : preset("viridis", v.minValue(), v.maxValue());
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 35, 25, 48.0 / 40.0, s.projection);
  if (s.inside) {
    const glm::dvec3 c = 0.5 * (v.boxMin() + v.boxMax());
    f.camera.eye = c + glm::dvec3(3, -2, 1);
    f.camera.center = c + glm::dvec3(10, 5, 2);
    f.camera.fovY = 70;
  }
  f.lighting.mode = s.lighting;
  f.sampling.step = s.step;
  f.sampling.preIntegration = s.preIntegration;
  return f;
}

}  // namespace voxplore::test
