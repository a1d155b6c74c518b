// The render command's option handling, apart from loading and rendering, so that tests and
// the command-line fuzzer drive exactly what `voxplore render` parses.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cli_args.h"
#include "core/volume.h"
#include "render/fast_renderer.h"
#include "session/session.h"

namespace voxplore::cli {

/// What `voxplore render` options set that is not part of the session.
struct RenderCommandOptions {
  int repeat = 1;
  int leafSize = kDefaultLeafSize;
  KernelKind kernel = KernelKind::Simd;
  std::int64_t simdTarget = 0;  ///< a forced instruction set (Highway target bit), 0 = the best
};

/// Parses the render command's arguments (excluding "render"); throws Error for unknown options.
Args renderArgs(const std::vector<std::string>& argv);

/// Applies the options that shape the frame (size, TF, camera, sampling, lighting, renderer,
/// background, threads) to `session` for `volume`, validates the frame, and returns the rest.
/// Throws Error with one sentence for any invalid value.
RenderCommandOptions applyRenderOptions(const Args& args, const Volume& volume, bool fromSession,
                                        Session& session);

}  // namespace voxplore::cli
