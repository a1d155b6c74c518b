#include "render/quality.h"

#include "core/error.h"

namespace voxplore {

std::vector<std::string> qualityPresetNames() {
  return {"interactive", "balanced", "default", "high"};
}

Quality qualityPreset(const std::string& name) {
  Quality q;
  // Post-classified sampling: on the benchmark scenes pre-integration lowers no error at equal
  // time (their transfer functions are smooth next to the data's own detail). Unlit error falls
  // as step^2, lit error only as step (the trilinear gradient jumps at cell faces,
  // docs/rendering-model.md, section 5), so a lit image within 1/255 of the converged reference
  // (the reference renderer at step 1/32, docs/rendering-model.md, section 7) needs the reference's
  // own lattice: `default` samples it, with early termination at 1/2048 (docs/accuracy.md: within
  // 1/255 on the MRI, several times the time of `balanced`, step 0.25, which is about 12/255 off);
  // `high` the same lattice with termination at 2^-14 (a several times lower RMSE). The application
  // renders coarse passes at the `interactive` step first, so a finer preset costs only the time to
  // the converged image.
  if (name == "interactive") {
    q.step = 1.0;
  } else if (name == "balanced") {
    q.step = 0.25;
  } else if (name == "default") {
    q.step = kConvergedStep;
    q.earlyTermination = 1.0 / 2048.0;
    q.deltaP = 1.0 / 2048.0;
  } else if (name == "high") {
    q.step = kConvergedStep;
    q.earlyTermination = 1.0 / 16384.0;
    q.deltaP = 1.0 / 16384.0;
  } else {
    fail("unknown quality preset '", name, "', must be interactive, balanced, default or high");
  }
  return q;
}

void applyQuality(const Quality& q, Sampling& s) {
  s.step = q.step;
  s.earlyTermination = q.earlyTermination;
  s.preIntegration = q.preIntegration;
  s.deltaP = q.deltaP;
}

void applyQuality(const Quality& q, FrameParams& f) {
  applyQuality(q, f.sampling);
}

}  // namespace voxplore
