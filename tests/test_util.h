// Helpers shared by the tests: temporary folders, small volumes, and files written on the fly.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/volume.h"
#include "file_size_limit.h"
#include "io/volume_header.h"

namespace voxplore::test {

/// A header probe agrees with the volume loaded from the same file.
inline void expectProbeMatches(const VolumeHeader& h, const Volume& v) {
  EXPECT_EQ(h.dims, v.dims());
  EXPECT_EQ(h.storedAs, v.type());
  EXPECT_EQ(h.spacing, v.spacing());
  EXPECT_EQ(h.memoryBytes(), v.bytes());
  EXPECT_FALSE(h.format.empty());
  EXPECT_FALSE(h.fileType.empty());
}

/// Two volumes hold the same voxels on the same grid: dims, type, spacing, origin, direction
/// and every byte.
inline void expectSameVoxels(const Volume& a, const Volume& b) {
  ASSERT_EQ(a.dims(), b.dims());
  ASSERT_EQ(a.type(), b.type());
  EXPECT_EQ(a.spacing(), b.spacing());
  EXPECT_EQ(a.origin(), b.origin());
  EXPECT_EQ(a.direction(), b.direction());
  ASSERT_EQ(a.bytes(), b.bytes());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.bytes()), 0);
}

/// A fresh folder under the system's temporary directory, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("voxplore-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A float32 volume whose voxel (i, j, k) holds f(i, j, k), finalized.
inline Volume makeVolume(const Dims& dims, const std::function<double(int, int, int)>& f,
                         glm::dvec3 spacing = {1, 1, 1}, glm::dvec3 origin = {0, 0, 0}) {
  Volume v(dims, VoxelType::Float32, spacing, origin);
  float* p = v.as<float>();
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i)
        p[i + dims[0] * (j + dims[1] * k)] =
            static_cast<float>(f(static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)));
  v.finalize();
  return v;
}

/// Expects `fn` to throw voxplore::Error whose message contains every one of `parts`.
template <typename Fn>
void expectErrorContaining(Fn&& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "expected an Error containing '" << *parts.begin() << "'";
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const auto& p : parts)
      EXPECT_NE(msg.find(p), std::string::npos) << "message: " << msg << "\nmissing: " << p;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one sentence, one line: " << msg;
  }
}

/// The message of the voxplore::Error thrown by f (a test failure when none is thrown).
inline std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a voxplore::Error";
  return {};
}

/// The names of the entries of a folder, sorted.
inline std::vector<std::string> folderEntries(const std::filesystem::path& folder) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(folder))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Runs `write`, which writes the file `path` (alone in its folder), while files may hold only
/// `limit` bytes, twice: with no file there, then over an earlier file. Each time `write` must
/// throw the one sentence "<name>: cannot write (File too large); the file was not created" (or
/// "...; the earlier file is unchanged"), leave no temporary file, create no file where none
/// was and leave the earlier one byte for byte as it was.
inline void expectFailedWriteLeavesNoTrace(const std::string& path,
                                           const std::function<void()>& write,
                                           rlim_t limit = 4096) {
  const std::filesystem::path file(path);
  const std::string name = file.filename().string();
  const std::filesystem::path folder = file.parent_path();
  std::filesystem::remove(file);
  ASSERT_TRUE(folderEntries(folder).empty()) << "the folder must hold only the file written";
  std::string message;
  {
    FileSizeLimit full(limit);
    message = errorOf(write);
  }
  EXPECT_EQ(message, name + ": cannot write (File too large); the file was not created");
  EXPECT_TRUE(folderEntries(folder).empty()) << "a failed write left a file";

  // Longer than the limit: a writer that rewrote it in place would be cut short.
  std::string earlier = "an earlier file that must survive the failed write\n";
  while (earlier.size() < 2 * limit) earlier += earlier;
  writeBytes(path, earlier);
  {
    FileSizeLimit full(limit);
    message = errorOf(write);
  }
  EXPECT_EQ(message, name + ": cannot write (File too large); the earlier file is unchanged");
  EXPECT_EQ(folderEntries(folder), std::vector<std::string>{name}) << "a temporary file is left";
  EXPECT_TRUE(readBytes(path) == earlier) << "the earlier file was changed";
}

}  // namespace voxplore::test
