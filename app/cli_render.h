// The render command's option handling, apart from loading and rendering, so that tests and
// the command-line fuzzer drive exactly what `voxplore render` parses.
#pragma once

#include <cstdint>
#include <optional>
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

/// The values presets, the default transfer function and --slice windows span.
struct ValueSpan {
  double lo = 0.0, hi = 1.0;
};

/// Applies the options that shape the frame (size, TF, camera, sampling, lighting, renderer,
/// background, threads) to `session` for `volume`, validates the frame, and returns the rest.
/// `span`: a series' values over all its steps (session.volume.valueRange), else the volume's.
/// Throws Error with one sentence for any invalid value.
RenderCommandOptions applyRenderOptions(const Args& args, const Volume& volume, bool fromSession,
                                        Session& session,
                                        std::optional<ValueSpan> span = std::nullopt);

}  // namespace voxplore::cli
