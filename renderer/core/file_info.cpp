#include "core/file_info.h"

#include <filesystem>

#include "core/error.h"

namespace voxplore {

namespace fs = std::filesystem;

std::string baseName(const std::string& path) {
  const std::string name = fs::path(path).filename().string();
  return name.empty() ? path : name;
}

std::uint64_t fileSize(const std::string& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) fail(baseName(path), ": no such file");
  if (!fs::is_regular_file(status)) fail(baseName(path), ": not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) fail(baseName(path), ": cannot read its size (", ec.message(), ")");
  return size;
}

}  // namespace voxplore
