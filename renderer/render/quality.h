// Quality settings in one place: the sampling and acceleration parameters a user trades
// against time, and the named presets whose errors `voxplore bench` reports.
#pragma once

#include <string>
#include <vector>

#include "bvh/bvh.h"
#include "render/frame.h"

namespace voxplore {

/// The converged reference's step (docs/rendering-model.md, section 7: the reference renderer at
/// step <= 1/32, no early termination); the `default` and `high` presets sample its lattice.
inline constexpr double kConvergedStep = 1.0 / 32.0;

struct Quality {
  double step = 0.5;                      ///< in units of the reference length
  double earlyTermination = 1.0 / 512.0;  ///< 0 turns it off
  bool preIntegration = false;
  double deltaP = 1.0 / 512.0;      ///< constant sub-volume tolerance (unlit frames)
  int leafSize = kDefaultLeafSize;  ///< BVH leaf bricks of leafSize^3 cells
};

/// "interactive", "balanced", "default", "high", fastest first.
std::vector<std::string> qualityPresetNames();
/// Throws Error for an unknown name.
Quality qualityPreset(const std::string& name);
/// Copies the sampling part of a quality into a frame (the leaf size belongs to the BVH).
void applyQuality(const Quality& q, FrameParams& frame);
void applyQuality(const Quality& q, Sampling& sampling);

}  // namespace voxplore
