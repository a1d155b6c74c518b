#include "render/quality.h"

#include "core/error.h"

namespace voxplore {

std::vector<std::string> qualityPresetNames() { return {"interactive", "default", "high"}; }

Quality qualityPreset(const std::string& name) {
  Quality q;
  // Post-classified sampling: on the benchmark scenes pre-integration lowers no error at equal
  // time (their transfer functions are smooth next to the data's own detail). Unlit error falls
  // as step^2, so `default` (step 0.25) is within 1/255 of the converged MRI; lit error falls
  // only as step (the trilinear gradient jumps at cell faces, model 5): `high` (1/16) is within
  // about 1/170 lit.
  if (name == "interactive") {
    q.step = 1.0;
  } else if (name == "default") {
    q.step = 0.25;
  } else if (name == "high") {
    q.step = 0.0625;
    q.earlyTermination = 1.0 / 2048.0;
    q.deltaP = 1.0 / 2048.0;
  } else {
    fail("unknown quality preset '", name, "', must be interactive, default or high");
  }
  return q;
}

void applyQuality(const Quality& q, Sampling& s) {
  s.step = q.step;
  s.earlyTermination = q.earlyTermination;
  s.preIntegration = q.preIntegration;
  s.deltaP = q.deltaP;
}

void applyQuality(const Quality& q, FrameParams& f) { applyQuality(q, f.sampling); }

}  // namespace voxplore
