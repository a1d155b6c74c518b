#include "render/quality.h"

#include "core/error.h"

namespace voxplore {

std::vector<std::string> qualityPresetNames() { return {"interactive", "default", "high"}; }

Quality qualityPreset(const std::string& name) {
  Quality q;
  // Post-classified sampling: on the benchmark scenes pre-integration lowers no error at equal
  // time (their transfer functions are smooth next to the data's own detail).
  if (name == "interactive") {
    q.step = 1.0;
  } else if (name == "default") {
    q.step = 0.5;
  } else if (name == "high") {
    q.step = 0.25;
    q.earlyTermination = 1.0 / 2048.0;
    q.deltaP = 1.0 / 2048.0;
  } else {
    fail("unknown quality preset '", name, "', must be interactive, default or high");
  }
  return q;
}

void applyQuality(const Quality& q, FrameParams& f) {
  f.sampling.step = q.step;
  f.sampling.earlyTermination = q.earlyTermination;
  f.sampling.preIntegration = q.preIntegration;
  f.sampling.deltaP = q.deltaP;
}

}  // namespace voxplore
