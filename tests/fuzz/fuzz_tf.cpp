// Transfer-function files (JSON): a TF that loads is valid, saves and loads back equal, and
// evaluates to finite opacities and colours in [0, 1] with finite, non-negative extinction.
#include <cmath>

#include "core/transfer_function.h"
#include "fuzz_util.h"

namespace {
bool unit(double x) {
  return std::isfinite(x) && x >= 0.0 && x <= 1.0;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace voxplore;
  using namespace voxplore::fuzz;
  TransferFunction tf;
  try {
    tf = loadTransferFunction(writeInput("in.json", data, size));
  } catch (const Error& e) {
    checkMessage(e);
    return 0;
  }
  try {
    tf.validate("fuzz");
    const std::string saved = (scratch() / "saved.json").string();
    saveTransferFunction(tf, saved);
    if (!(loadTransferFunction(saved) == tf))
      die("a transfer function does not load back as saved");
  } catch (const Error& e) {
    die(std::string("a loaded transfer function fails to validate or round-trip: ") + e.what());
  }
  std::vector<double> values;
  for (const auto& p : tf.opacity) values.push_back(p.value);
  for (const auto& p : tf.color) values.push_back(p.value);
  const std::size_t n = values.size();
  for (std::size_t i = 0; i + 1 < n; ++i) values.push_back(0.5 * values[i] + 0.5 * values[i + 1]);
  const double u = tf.referenceLengthFor(1.0);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    const glm::dvec3 c = tf.colorAt(v);
    if (!unit(tf.opacityAt(v)) || !unit(c.r) || !unit(c.g) || !unit(c.b))
      die("opacity or colour outside [0, 1] or not finite");
    const double w = values[(i + 1) % values.size()];
    const double m = meanExtinction(tf, v, w, u);
    if (!std::isfinite(m) || m < 0.0) die("mean extinction negative or not finite");
    const glm::dvec3 e = meanEmission(tf, v, w, u);
    if (!std::isfinite(e.r + e.g + e.b) || e.r < 0 || e.g < 0 || e.b < 0)
      die("mean emission negative or not finite");
  }
  return 0;
}
