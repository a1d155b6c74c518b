// Strict parsing of one token: the whole text must be the number (no trailing characters);
// callers say in their own words what was wrong. And the text helpers the header readers share.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace voxplore {

/// The token as a double (as std::stod reads it: "nan" and "inf" included), or nothing.
std::optional<double> parseDouble(const std::string& token);
/// The token as a 64-bit integer, or nothing (also when out of range).
std::optional<std::int64_t> parseInt64(const std::string& token);

/// The text without leading and trailing white space (space, tab, CR, form feed, vertical tab).
std::string trimSpace(const std::string& s);
/// The text with ASCII letters in lower case.
std::string asciiLower(std::string s);
/// The words of the text, split at white space.
std::vector<std::string> splitWords(const std::string& s);

}  // namespace voxplore
