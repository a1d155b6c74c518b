// Which compiled Highway target the SIMD kernels dispatch to.
#include "kernels/dispatch.h"

#include <hwy/targets.h>

#include <cctype>

namespace voxplore {

namespace {
std::int64_t gForced = 0;
}

std::string simdTargetName() {
  // The best of the compiled targets that are supported (and allowed by forceSimdTarget).
  for (std::int64_t t : hwy::SupportedAndGeneratedTargets()) return hwy::TargetName(t);
  return "none";
}

std::string simdTargetNameOf(std::int64_t target) {
  return hwy::TargetName(target);
}

std::vector<std::int64_t> simdTargets() {
  hwy::SetSupportedTargetsForTest(0);
  std::vector<std::int64_t> all = hwy::SupportedAndGeneratedTargets();
  hwy::SetSupportedTargetsForTest(gForced);
  return all;
}

void forceSimdTarget(std::int64_t target) {
  gForced = target;
  hwy::SetSupportedTargetsForTest(target);
}

std::int64_t simdTargetByName(const std::string& name) {
  auto upper = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
  };
  for (std::int64_t t : simdTargets())
    if (upper(hwy::TargetName(t)) == upper(name)) return t;
  return 0;
}

bool simdSupports(const MarchVolume& v) {
  return v.n[0] >= 2;
}

}  // namespace voxplore
