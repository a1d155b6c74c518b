// Helpers shared by the tests: temporary folders, small volumes, and files written on the fly.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>

#include "core/error.h"
#include "core/volume.h"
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

}  // namespace voxplore::test
