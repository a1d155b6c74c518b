// Small helpers for reading JSON documents with one-sentence errors.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace voxplore {

/// nlohmann's message without its "[json.exception.x.y] " prefix.
inline std::string jsonErrorText(const nlohmann::json::exception& e) {
  std::string s = e.what();
  const auto close = s.find("] ");
  return close == std::string::npos ? s : s.substr(close + 2);
}

}  // namespace voxplore
