// The quality presets against the converged reference.
#include "render/quality.h"

#include <gtest/gtest.h>

#include "procedural/procedural.h"
#include "render/fast_renderer.h"
#include "render/reference_renderer.h"
#include "test_util.h"

namespace voxplore {
namespace {

// The quality presets: against the converged reference (docs/rendering-model.md, section 7: the
// reference renderer at step 1/32, no early termination) `default` is within 1/255 on lit scenes,
// and each preset is at least as accurate as the one before it, fastest first.
TEST(QualityPresets, DefaultIsWithinOneOf255OfTheConvergedReferenceAndPresetsOrderByError) {
  struct Case {
    ProceduralKind kind;
    Dims dims;
    VoxelType type;
    LightingMode lighting;
  };
  const Case cases[] = {
      {ProceduralKind::MarschnerLobb, {33, 33, 33}, VoxelType::UInt8, LightingMode::Phong},
      {ProceduralKind::Potential, {40, 36, 32}, VoxelType::Float32, LightingMode::Phong},
      {ProceduralKind::Turbulence, {33, 40, 29}, VoxelType::UInt16, LightingMode::Diffuse},
  };
  for (const Case& c : cases) {
    const Volume v = generateVolume(c.kind, c.dims, c.type, 3);
    FrameParams f;
    f.width = 40;
    f.height = 32;
    f.tf = c.kind == ProceduralKind::Potential
               ? potentialTransferFunction(v.minValue(), v.maxValue())
               : preset("viridis", v.minValue(), v.maxValue());
    f.camera = fitCamera(v.boxMin(), v.boxMax(), 35, 25, 40.0 / 32.0);
    f.lighting.mode = c.lighting;
    FrameParams converged = f;
    converged.sampling.step = kConvergedStep;
    converged.sampling.earlyTermination = 0;
    const Image ref = renderReference(v, converged);
    FastRenderer fast(v, 8);
    double previous = std::numeric_limits<double>::infinity();
    for (const std::string& name : qualityPresetNames()) {
      FrameParams q = f;
      applyQuality(qualityPreset(name), q);
      const ImageError e = compareImages(fast.render(q), ref);
      SCOPED_TRACE(testing::Message() << int(c.kind) << " " << name << ": RMSE " << e.rmse
                                      << ", max abs " << e.maxAbs * 255 << "/255");
      EXPECT_LE(e.rmse, previous * 1.01);
      previous = e.rmse;
      if (name == "default") {
        EXPECT_LE(e.maxAbs, 1.0 / 255);
      }
    }
  }
}

}  // namespace
}  // namespace voxplore
