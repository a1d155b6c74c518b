#include "turntable.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "core/error.h"

extern char** environ;

namespace voxplore {

namespace {

/// Where the pattern's frame number is: [begin, end) of its conversion; throws unless exactly one.
std::pair<std::size_t, std::size_t> numberIn(const std::string& p) {
  std::size_t at = std::string::npos, end = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') continue;
    if (i + 1 < p.size() && p[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < p.size() && std::isdigit(static_cast<unsigned char>(p[j]))) ++j;
    if (j >= p.size() || p[j] != 'd' || j - i > 4)
      fail("the turntable's output '", p,
           "' may hold only %d (or %04d) for the frame number and %% for a percent sign");
    if (at != std::string::npos)
      fail("the turntable's output '", p, "' holds more than one frame number");
    at = i;
    end = j + 1;
  }
  if (at == std::string::npos)
    fail("the turntable's output '", p, "' needs a frame number, e.g. frame_%04d.png");
  return {at, end};
}

}  // namespace

void checkFramePattern(const std::string& pattern) {
  numberIn(pattern);
}

std::string frameFileName(const std::string& pattern, int index) {
  numberIn(pattern);
  const int n = std::snprintf(nullptr, 0, pattern.c_str(), index);
  std::string out(std::size_t(n) + 1, '\0');
  std::snprintf(out.data(), out.size(), pattern.c_str(), index);
  out.resize(std::size_t(n));
  return out;
}

std::string turntableVideoName(const std::string& pattern) {
  const auto [at, end] = numberIn(pattern);
  namespace fs = std::filesystem;
  const fs::path path(pattern);
  std::string stem = pattern.substr(0, at) + pattern.substr(end);
  stem = fs::path(stem).filename().string();
  if (const std::size_t dot = stem.rfind('.'); dot != std::string::npos) stem.resize(dot);
  while (!stem.empty() && (stem.back() == '_' || stem.back() == '-' || stem.back() == '.'))
    stem.pop_back();
  if (stem.empty()) stem = "turntable";
  return (path.parent_path() / (stem + ".mp4")).string();
}

std::string findOnPath(const std::string& program) {
  const char* env = std::getenv("PATH");
  if (!env) return {};
  const std::string path(env);
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t colon = std::min(path.find(':', start), path.size());
    const std::string dir = path.substr(start, colon - start);
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = colon + 1;
  }
  return {};
}

TurntableResult renderTurntable(const FrameParams& frame, int frames, const std::string& pattern,
                                const std::function<Image(const FrameParams&)>& render,
                                const ImageWriteOptions& options, const std::string& ffmpeg,
                                const std::function<bool(int, int)>& progress) {
  if (frames < 1 || frames > 100000) fail("--turntable = ", frames, ", must be 1 to 100000");
  checkFramePattern(pattern);
  TurntableResult result;
  for (int i = 0; i < frames; ++i) {
    if (progress && !progress(i, frames)) fail("cancelled");
    FrameParams f = frame;
    f.camera = turnAboutUp(frame.camera, 360.0 * i / frames);
    writeImage(render(f), frameFileName(pattern, i), options);
    result.frames = i + 1;
  }
  if (progress) progress(frames, frames);
  if (ffmpeg.empty()) return result;
  // H.264 at 30 frames a second, in the pixel format every player takes (even sizes: scaled).
  const std::string video = turntableVideoName(pattern);
  std::vector<std::string> args = {
      ffmpeg, "-y",      "-loglevel", "error",   "-framerate",
      "30",   "-i",      pattern,     "-vf",     "scale=trunc(iw/2)*2:trunc(ih/2)*2",
      "-c:v", "libx264", "-pix_fmt",  "yuv420p", video};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, ffmpeg.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    fail("could not start ", ffmpeg, " to encode ", video);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    fail("ffmpeg could not encode ", video, " from the frames (they are written)");
  result.video = video;
  return result;
}

}  // namespace voxplore
