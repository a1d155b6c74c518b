// Strict parsing of one token: the whole text must be the number (no trailing characters);
// callers say in their own words what was wrong.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace voxplore {

/// The token as a double (as std::stod reads it: "nan" and "inf" included), or nothing.
std::optional<double> parseDouble(const std::string& token);
/// The token as a 64-bit integer, or nothing (also when out of range).
std::optional<std::int64_t> parseInt64(const std::string& token);

}  // namespace voxplore
