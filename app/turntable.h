// Turntable animations: N frames of a scene turning once about the camera's up axis, written as
// numbered images (`frame_%04d.png`) and, when ffmpeg is on the PATH, encoded as an MP4 beside
// them. The command line's `render --turntable N` and the window's File > Export animation
// share it.
#pragma once

#include <functional>
#include <string>

#include "core/image.h"
#include "io/image_io.h"
#include "render/frame.h"

namespace voxplore {

/// Throws Error unless `pattern` holds exactly one printf-style frame number (%d, or with a
/// zero flag and a width such as %04d; %% is a percent sign).
void checkFramePattern(const std::string& pattern);
/// The file name of frame `index` under the pattern.
std::string frameFileName(const std::string& pattern, int index);
/// The MP4 beside the frames: the pattern without its number and extension
/// ("out/frame_%04d.png" -> "out/frame.mp4"; "%04d.png" -> "turntable.mp4").
std::string turntableVideoName(const std::string& pattern);
/// The full path of `program` on the PATH, or empty.
std::string findOnPath(const std::string& program);

struct TurntableResult {
  int frames = 0;     ///< frames written
  std::string video;  ///< the MP4 written, or empty (no ffmpeg)
};

/// Renders `frames` views of `frame`, frame i turned by 360 i / frames degrees about the up
/// axis (turnAboutUp), each with `render` and written with `options` under `pattern`; then, when
/// `ffmpeg` is not empty, encodes them as an MP4 at 30 frames a second. `progress(done, total)`
/// returning false cancels before the next frame (Error "cancelled"). Throws Error with one
/// sentence when a frame cannot be written or ffmpeg fails.
TurntableResult renderTurntable(const FrameParams& frame, int frames, const std::string& pattern,
                                const std::function<Image(const FrameParams&)>& render,
                                const ImageWriteOptions& options, const std::string& ffmpeg,
                                const std::function<bool(int, int)>& progress = {});

}  // namespace voxplore
