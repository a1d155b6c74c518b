// What every reader and writer asks of a path before touching it: its name for messages and its
// size. In core/, the bottom layer, because core/ reads files of its own (transfer functions).
#pragma once

#include <cstdint>
#include <string>

namespace voxplore {

/// The file's name without folders, for messages.
std::string baseName(const std::string& path);

/// Size of a regular file in bytes; throws Error ("x: no such file", "x: not a regular file").
std::uint64_t fileSize(const std::string& path);

}  // namespace voxplore
