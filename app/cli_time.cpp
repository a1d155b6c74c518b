#include "cli_time.h"

#include <nlohmann/json.hpp>
#include <ostream>

#include "core/error.h"
#include "core/parse.h"

namespace voxplore::cli {

std::optional<std::size_t> timeOption(const Args& args) {
  if (!args.has("--time")) return std::nullopt;
  const std::string text = args.get("--time");
  const auto v = parseInt64(text);
  if (!v || *v < 0) fail("--time = '", text, "', must be a time step, a whole number >= 0");
  return static_cast<std::size_t>(*v);
}

std::size_t shownStep(const TimeSeriesInfo& info, const std::optional<std::size_t>& time) {
  return time.value_or(info.initialStep);
}

void printTimeSeries(const TimeSeriesInfo& info, std::size_t step, std::ostream& out) {
  if (info.steps <= 1 && step == 0) return;
  out << "  time      step " << step << " of " << info.steps << " (0 to " << info.steps - 1 << ")";
  if (info.kind == "numbered files")
    out << ", numbered files " << info.pattern << ": " << info.firstFile << " to " << info.lastFile;
  else if (!info.kind.empty())
    out << ", a " << info.kind;
  out << "\n";
}

nlohmann::json timeSeriesJson(const TimeSeriesInfo& info, std::size_t step) {
  nlohmann::json j = {{"steps", info.steps}, {"step", step}};
  if (!info.kind.empty()) j["kind"] = info.kind;
  if (info.kind == "numbered files") {
    j["pattern"] = info.pattern;
    j["first"] = info.firstFile;
    j["last"] = info.lastFile;
  }
  return j;
}

}  // namespace voxplore::cli
