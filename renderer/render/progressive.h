// Progressive rendering: a session that owns its render threads, renders a frame in passes
// from coarse to full resolution, and hands every finished tile to a sink, tagged with the
// frame's generation. A new start() cancels the frame in flight; once start() returns, the sink
// never again receives a tile of an older generation. An unchanged frame is not re-rendered: a
// start() with the frame already shown returns its generation and renders only the passes it
// still lacks (e.g. full quality after interaction stopped).
//
// The full-resolution pass renders exactly the packets of FastRenderer::render, so the converged
// image is identical whatever the pass schedule, tile size or thread count.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/image.h"
#include "render/fast_renderer.h"
#include "render/frame.h"

namespace voxplore {

/// One finished tile of one pass. A pass renders the frame at (ceil(W/scale), ceil(H/scale))
/// pixels with the same camera (coarse passes with ProgressiveSettings::coarseStep); pass pixel
/// (x, y) covers frame pixels [x*scale, (x+1)*scale).
struct PassTile {
  std::uint64_t generation = 0;
  int pass = 0;                       ///< index into the schedule
  int scale = 1;                      ///< frame pixels per pass pixel and axis
  int x = 0, y = 0;                   ///< the tile's origin in pass pixels
  int passWidth = 0, passHeight = 0;  ///< the pass image's size
  int frameWidth = 0, frameHeight = 0;
  /// The last tile of its pass to finish rendering (others of the pass may still be on their
  /// way to the sink: sinks run concurrently).
  bool lastOfPass = false;
  Image pixels;  ///< premultiplied linear RGBA, pixels.width x pixels.height
};

struct ProgressiveSettings {
  std::vector<int> scales{8, 4, 2, 1};  ///< the pass schedule, coarse to fine; must end at 1
  int tileSize = 64;                    ///< pass pixels per tile side, a multiple of 8
  /// Coarse passes (scale > 1) sample at least this step (the `interactive` preset's), since
  /// they are previews; 0 = the frame's own step. The full-resolution pass always uses the
  /// frame's step.
  double coarseStep = 1.0;
  /// While the user drags the camera only passes of at least this scale run; the rest follow
  /// when a start() with interacting = false asks for the same frame.
  bool interacting = false;
  int interactionScale = 4;
  /// After the full-resolution pass, this many passes with jittered sample lattices (seeds 1,
  /// 2, ...) are averaged with it: tiles then carry the running mean, which converges to the
  /// integral as the lattice offsets cover each step.
  int refinementPasses = 0;
  /// Stop refining once a frame has taken this long (the last finished pass stays); 0 = none.
  double timeBudgetMs = 0.0;
  bool operator==(const ProgressiveSettings&) const = default;
};

struct ProgressiveStatus {
  std::uint64_t generation = 0;
  bool running = false;  ///< a pass is being rendered (or waits, paused)
  bool paused = false;
  bool converged = false;       ///< every pass asked for is complete (full resolution, refinements)
  bool fullResolution = false;  ///< the full-resolution pass is complete
  int refinementsDone = 0;
  bool budgetReached = false;
  int passesDone = 0, passes = 0;
  double progress = 0.0;      ///< of the schedule's pixels, 0 to 1
  double firstTileMs = -1.0;  ///< from start() to the first tile of this generation
  double frameMs = 0.0;       ///< from start() to the last finished pass
  double lastPassMs = 0.0;    ///< the last finished pass alone
  FastStats lastPass;         ///< counters of the last finished pass
  std::string error;          ///< why the frame could not be rendered, or empty
};

class ProgressiveRenderer {
 public:
  /// Called on the render threads, concurrently, for every tile of the current generation; it
  /// must be thread-safe, return quickly, and never call back into this object.
  using TileSink = std::function<void(const PassTile&)>;

  ProgressiveRenderer(std::shared_ptr<FastRenderer> renderer, TileSink sink);
  ~ProgressiveRenderer();  ///< cancels the frame and joins the threads
  ProgressiveRenderer(const ProgressiveRenderer&) = delete;
  ProgressiveRenderer& operator=(const ProgressiveRenderer&) = delete;

  /// Renders `frame` (validated here; throws Error when invalid) and returns its generation.
  std::uint64_t start(const FrameParams& frame, const ProgressiveSettings& settings = {});
  /// Stops the frame in flight; no further tile of it is delivered. Returns at once.
  void cancel();
  void setPaused(bool paused);
  ProgressiveStatus status() const;
  /// Waits until nothing is rendering (converged, stopped by interaction or budget, cancelled);
  /// false on timeout.
  bool waitIdle(double timeoutMs) const;

  const FastRenderer& renderer() const { return *renderer_; }

 private:
  void run();
  void renderPasses(std::uint64_t generation, const FrameParams& frame,
                    const ProgressiveSettings& settings, int firstPass);

  std::shared_ptr<FastRenderer> renderer_;
  TileSink sink_;

  mutable std::mutex mutex_;
  mutable std::condition_variable wake_;  ///< the control thread: a request, pause or quit
  mutable std::condition_variable idle_;  ///< waiters: the control thread became idle
  std::shared_mutex deliver_;  ///< shared while a tile is delivered, exclusive to change generation
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<bool> cancel_{false};
  std::atomic<bool> paused_{false};
  bool quit_ = false, pending_ = false, busy_ = false;
  FrameParams requestFrame_;
  ProgressiveSettings requestSettings_;
  int requestFirstPass_ = 0;
  // What has been shown: the frame, its settings' schedule, and the passes finished for it.
  bool shownValid_ = false;
  FrameParams shownFrame_;
  std::vector<int> shownScales_;
  int shownTileSize_ = 0;
  int shownPasses_ = 0;
  ProgressiveStatus status_;
  std::chrono::steady_clock::time_point started_;
  /// Refinement: the sum of the full-resolution pass and the refinement passes so far.
  Image accumulated_;
  std::uint64_t accumulatedFor_ = 0;  ///< the generation whose full pass it holds (0 = none)
  std::thread thread_;
};

}  // namespace voxplore
