// Shared by the fuzz targets: a scratch folder per process, the properties every input must
// keep (only voxplore::Error escapes, its message is one line; what loads agrees with its
// header probe), and a memory budget small enough that declared sizes cannot exhaust memory.
//
// Each target defines LLVMFuzzerTestOneInput. Built with -DVOXPLORE_FUZZ=ON (clang, the `fuzz`
// preset) it links libFuzzer; otherwise replay_main.cpp runs the committed corpus through it,
// which is what the fuzz.*.Replay ctests do (under ASan+UBSan in the asan preset).
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/volume.h"
#include "io/volume_io.h"

namespace voxplore::fuzz {

/// Budget for volumes the fuzzers load: far below the 2 GB the fuzz runs allow.
inline constexpr std::uint64_t kFuzzMemoryBudget = 256ull << 20;

/// A property failed: prints why and aborts, which libFuzzer and the replay driver report.
[[noreturn]] inline void die(const std::string& why) {
  std::fprintf(stderr, "fuzz property violated: %s\n", why.c_str());
  std::fflush(stderr);
  std::abort();
}

/// This process's scratch folder (removed at exit); sets the memory budget on first use.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    setMemoryBudget(kFuzzMemoryBudget);
    auto d =
        std::filesystem::temp_directory_path() / ("voxplore-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch(), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes bytes to the scratch file `name` and returns its path.
inline std::string writeInput(const std::string& name, const void* data, std::size_t size) {
  const std::string path = (scratch() / name).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) die("cannot write the scratch file " + path);
  return path;
}
inline std::string writeInput(const std::string& name, const std::string& bytes) {
  return writeInput(name, bytes.data(), bytes.size());
}

/// A user error must be one non-empty line.
inline void checkMessage(const Error& e) {
  const std::string m = e.what();
  if (m.empty()) die("an Error with an empty message");
  if (m.find('\n') != std::string::npos) die("an Error message of several lines: " + m);
}

/// Probes and loads `path` as the application does. Only Error may escape either call; a file
/// that loads must have probed successfully with the same dims, type and spacing, and the
/// volume's range must be ordered and finite.
inline void probeAndLoad(const std::string& path, const LoadOptions& options = {}) {
  std::optional<VolumeHeader> header;
  try {
    header = probeVolume(path, options);
    if (header->memoryBytes() == 0) die("a probe that declares no voxels");
  } catch (const Error& e) {
    checkMessage(e);
  }
  try {
    const Volume v = loadVolume(path, options);
    if (!header) die("a file loaded although its header probe failed");
    if (header->dims != v.dims()) die("probe and load disagree on dims");
    if (header->storedAs != v.type()) die("probe and load disagree on the voxel type");
    if (options.origin.value_or(header->origin) != v.origin())
      die("probe and load disagree on the origin");
    if (header->spacing != v.spacing())
      die(format("probe and load disagree on spacing: ", header->spacing.x, " ", header->spacing.y,
                 " ", header->spacing.z, " vs ", v.spacing().x, " ", v.spacing().y, " ",
                 v.spacing().z));
    if (!(v.minValue() <= v.maxValue())) die("value range not ordered");
    if (!std::isfinite(v.minValue()) || !std::isfinite(v.maxValue())) die("value range not finite");
  } catch (const Error& e) {
    checkMessage(e);
  }
}

}  // namespace voxplore::fuzz
