// OpenImageIO's error texts, cut to fit in one sentence of ours.
#pragma once

#include <cctype>
#include <string>

namespace voxplore {

/// First line of an OIIO error text, without trailing blanks or full stop (fits in a sentence).
inline std::string oiioText(std::string text) {
  const auto nl = text.find('\n');
  if (nl != std::string::npos) text.erase(nl);
  const std::string noise = "Could not open file: ";  // we say that ourselves
  if (text.compare(0, noise.size(), noise) == 0) text.erase(0, noise.size());
  while (!text.empty() &&
         (std::isspace(static_cast<unsigned char>(text.back())) || text.back() == '.'))
    text.pop_back();
  return text.empty() ? "unknown error" : text;
}

}  // namespace voxplore
