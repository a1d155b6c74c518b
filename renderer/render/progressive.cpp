#include "render/progressive.h"

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <glm/vec4.hpp>

#include "core/error.h"
#include "core/timing.h"
#include "render/arena.h"

namespace voxplore {

namespace {

int passSize(int frameSize, int scale) {
  return (frameSize + scale - 1) / scale;
}

/// Generations are unique in the process, so a view that outlives one session never takes a
/// tile of another session for its own.
std::atomic<std::uint64_t> gGenerations{0};

void validateSettings(const ProgressiveSettings& s) {
  if (s.scales.empty() || s.scales.back() != 1)
    fail("the progressive pass schedule must end at full resolution (scale 1)");
  for (std::size_t i = 0; i < s.scales.size(); ++i) {
    if (s.scales[i] < 1 || s.scales[i] > 64)
      fail("a progressive pass scale must be 1 to 64, not ", s.scales[i]);
    if (i > 0 && s.scales[i] >= s.scales[i - 1])
      fail("progressive pass scales must fall from coarse to fine");
  }
  if (s.refinementPasses < 0 || s.refinementPasses > 4096)
    fail("the refinement passes must be 0 to 4096, not ", s.refinementPasses);
  if (s.tileSize < 8 || s.tileSize % 8 != 0 || s.tileSize > 4096)
    fail("the progressive tile size must be a multiple of 8 from 8 to 4096, not ", s.tileSize);
  if (!(s.coarseStep >= 0.0) || s.coarseStep > 16)
    fail("the coarse-pass step must be 0 (the frame's) to 16");
  if (!(s.timeBudgetMs >= 0.0)) fail("the time budget per frame must be 0 (none) or positive");
}

/// Passes a request wants: all, or while interacting those at least interactionScale (at least
/// the first).
int passesWanted(const ProgressiveSettings& s) {
  if (!s.interacting) return int(s.scales.size()) + s.refinementPasses;
  int n = 0;
  while (n < int(s.scales.size()) && s.scales[std::size_t(n)] >= s.interactionScale) ++n;
  return std::max(n, 1);
}

}  // namespace

ProgressiveRenderer::ProgressiveRenderer(std::shared_ptr<FastRenderer> renderer, TileSink sink)
    : renderer_(std::move(renderer)), sink_(std::move(sink)) {
  if (!renderer_) fail("a progressive renderer needs a renderer");
  thread_ = std::thread([this] { run(); });
}

ProgressiveRenderer::~ProgressiveRenderer() {
  {
    std::lock_guard lk(mutex_);
    quit_ = true;
    cancel_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

std::uint64_t ProgressiveRenderer::start(const FrameParams& frame,
                                         const ProgressiveSettings& settings) {
  frame.validate("frame");
  validateSettings(settings);
  std::unique_lock lk(mutex_);
  const bool sameFrame = shownValid_ && frame == shownFrame_ && settings.scales == shownScales_ &&
                         settings.tileSize == shownTileSize_;
  const int wanted = passesWanted(settings);
  if (sameFrame) {
    const bool inFlight = busy_ || pending_;
    // Nothing new: everything wanted is shown, or the frame in flight already asks for it.
    if ((!inFlight && shownPasses_ >= wanted) || (inFlight && settings == requestSettings_))
      return generation_.load();
    // The same image, more (or fewer) passes: carry on from the last finished pass, timed
    // from now (the budget is per request, not counting the idle time before it).
    cancel_ = true;
    requestFirstPass_ = shownPasses_;
    started_ = Clock::now();
    status_.passes = int(settings.scales.size()) + settings.refinementPasses;
    status_.converged = shownPasses_ >= wanted && status_.converged;
  } else {
    {
      std::unique_lock delivering(deliver_);  // tiles being delivered finish first
      generation_ = ++gGenerations;
      cancel_ = true;
    }
    shownValid_ = true;
    shownFrame_ = frame;
    shownScales_ = settings.scales;
    shownTileSize_ = settings.tileSize;
    shownPasses_ = 0;
    requestFirstPass_ = 0;
    started_ = Clock::now();
    status_ = ProgressiveStatus{};
    status_.generation = generation_.load();
    status_.passes = int(settings.scales.size()) + settings.refinementPasses;
  }
  requestFrame_ = frame;
  requestSettings_ = settings;
  pending_ = true;
  status_.running = true;
  status_.budgetReached = false;
  lk.unlock();
  wake_.notify_all();
  return generation_.load();
}

void ProgressiveRenderer::cancel() {
  {
    std::unique_lock lk(mutex_);
    std::unique_lock delivering(deliver_);
    cancel_ = true;
    pending_ = false;
    // The frame is no longer what is shown: starting it again renders it again.
    shownValid_ = false;
  }
  wake_.notify_all();
  idle_.notify_all();  // waiters see at once that nothing is pending
}

void ProgressiveRenderer::setPaused(bool paused) {
  {
    std::lock_guard lk(mutex_);
    paused_ = paused;
    status_.paused = paused;
  }
  wake_.notify_all();
}

ProgressiveStatus ProgressiveRenderer::status() const {
  std::lock_guard lk(mutex_);
  ProgressiveStatus s = status_;
  s.running = busy_ || pending_;
  s.paused = paused_;
  return s;
}

bool ProgressiveRenderer::waitIdle(double timeoutMs) const {
  std::unique_lock lk(mutex_);
  return idle_.wait_for(lk, std::chrono::duration<double, std::milli>(timeoutMs),
                        [&] { return !busy_ && !pending_; });
}

void ProgressiveRenderer::run() {
  for (;;) {
    std::unique_lock lk(mutex_);
    busy_ = false;
    status_.running = pending_;
    idle_.notify_all();
    wake_.wait(lk, [&] { return quit_ || pending_; });
    if (quit_) return;
    pending_ = false;
    busy_ = true;
    cancel_ = false;
    const FrameParams frame = requestFrame_;
    const ProgressiveSettings settings = requestSettings_;
    const int firstPass = requestFirstPass_;
    const std::uint64_t generation = generation_.load();
    lk.unlock();
    try {
      renderPasses(generation, frame, settings, firstPass);
    } catch (const std::exception& e) {
      // Validated frames do not throw; a frame that still fails (out of memory, say) stays
      // unrendered, with its reason, rather than ending the thread.
      std::lock_guard g(mutex_);
      if (generation == generation_.load()) {
        shownValid_ = false;
        status_.error = e.what();
      }
    }
  }
}

void ProgressiveRenderer::renderPasses(std::uint64_t generation, const FrameParams& frame,
                                       const ProgressiveSettings& settings, int firstPass) {
  tbb::task_arena& arena = arenaFor(frame.threads);
  const int scalePasses = int(settings.scales.size());
  const int wanted = passesWanted(settings);
  // Refinement accumulates over the full-resolution pass: it must be in the buffer.
  const bool refine = wanted > scalePasses;
  if (refine && firstPass >= scalePasses && accumulatedFor_ != generation)
    firstPass = scalePasses - 1;
  // Progress counts the resolution passes and the refinement passes asked for.
  double schedulePixels = 0.0, donePixels = 0.0;
  for (int p = 0; p < wanted; ++p) {
    const int s = settings.scales[std::size_t(std::min(p, scalePasses - 1))];
    const double px = double(passSize(frame.width, s)) * passSize(frame.height, s);
    schedulePixels += px;
    if (p < firstPass) donePixels += px;
  }
  if (firstPass >= wanted) {
    // Nothing to render: what is shown already covers the request.
    std::lock_guard lk(mutex_);
    if (generation == generation_.load()) {
      status_.converged = shownPasses_ >= scalePasses + settings.refinementPasses;
      status_.progress = 1.0;
    }
    return;
  }
  std::atomic<std::uint64_t> pixelsDone{0};
  for (int p = firstPass; p < wanted; ++p) {
    if (cancel_.load()) return;
    const int refinement = std::max(0, p - (scalePasses - 1));  // 0: not a refinement pass
    const int scale = settings.scales[std::size_t(std::min(p, scalePasses - 1))];
    FrameParams pf = frame;
    pf.width = passSize(frame.width, scale);
    pf.height = passSize(frame.height, scale);
    if (scale > 1 && settings.coarseStep > 0)
      pf.sampling.step = std::max(pf.sampling.step, settings.coarseStep);
    if (refinement > 0) {
      pf.sampling.jitter = true;
      pf.sampling.jitterSeed = frame.sampling.jitterSeed + refinement;
    }
    const bool accumulate = refine && scale == 1;
    if (accumulate && refinement == 0) {
      accumulated_ = Image(frame.width, frame.height);
      accumulatedFor_ = 0;
    }
    const float weight = 1.0f / float(refinement + 1);  // the mean of refinement + 1 passes
    const auto passStart = Clock::now();
    const std::shared_ptr<const FramePlan> plan = renderer_->plan(pf);
    // Tiles nearest the image centre first: that is where users look.
    const int T = settings.tileSize;
    const int nx = (pf.width + T - 1) / T, ny = (pf.height + T - 1) / T;
    std::vector<int> order(std::size_t(nx) * std::size_t(ny));
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = int(i);
    auto distance = [&](int i) {
      const double dx = (i % nx + 0.5) * T - 0.5 * pf.width,
                   dy = (i / nx + 0.5) * T - 0.5 * pf.height;
      return dx * dx + dy * dy;
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return distance(a) < distance(b); });
    std::atomic<int> remaining{int(order.size())};
    tbb::combinable<FastStats> counters;
    // Paused tiles return at once (no render thread blocks); the control thread waits for
    // resume and renders the rest.
    std::vector<char> tileDone(order.size(), 0);
    for (;;) {
      arena.execute([&] {
        tbb::parallel_for(std::size_t(0), order.size(), [&](std::size_t i) {
          if (tileDone[i] || cancel_.load(std::memory_order_relaxed) || paused_.load()) return;
          const int t = order[i];
          PassTile tile;
          tile.generation = generation;
          tile.pass = p;
          tile.scale = scale;
          tile.x = (t % nx) * T;
          tile.y = (t / nx) * T;
          tile.passWidth = pf.width;
          tile.passHeight = pf.height;
          tile.frameWidth = frame.width;
          tile.frameHeight = frame.height;
          if (!FastRenderer::renderTile(*plan, tile.x, tile.y, T, T, tile.pixels, &counters.local(),
                                        &cancel_))
            return;
          if (accumulate) {
            // Tiles do not overlap: each thread owns its part of the buffer.
            for (int y = 0; y < tile.pixels.height; ++y)
              for (int x = 0; x < tile.pixels.width; ++x) {
                glm::vec4& sum = accumulated_.at(tile.x + x, tile.y + y);
                sum = refinement == 0 ? tile.pixels.at(x, y) : sum + tile.pixels.at(x, y);
                if (refinement > 0) tile.pixels.at(x, y) = sum * weight;
              }
          }
          tileDone[i] = 1;
          tile.lastOfPass = remaining.fetch_sub(1) == 1;
          {
            std::shared_lock delivering(deliver_);
            if (generation != generation_.load() || cancel_.load()) return;
            sink_(tile);
          }
          pixelsDone += std::uint64_t(tile.pixels.width) * std::uint64_t(tile.pixels.height);
          std::lock_guard lk(mutex_);
          if (status_.generation == generation) {
            if (status_.firstTileMs < 0) status_.firstTileMs = msSince(started_);
            status_.progress =
                std::min(1.0, (donePixels + double(pixelsDone.load())) / schedulePixels);
          }
        });
      });
      if (cancel_.load() || remaining.load() == 0) break;
      std::unique_lock lk(mutex_);
      wake_.wait(lk, [&] { return !paused_ || cancel_.load() || quit_; });
      if (cancel_.load() || quit_) break;
    }
    std::lock_guard lk(mutex_);
    if (cancel_.load() || generation != generation_.load() || remaining.load() != 0) {
      // A pass cut short leaves a partial sum: refinement restarts from the full pass.
      if (accumulate) accumulatedFor_ = 0;
      return;
    }
    if (accumulate && refinement == 0) accumulatedFor_ = generation;
    shownPasses_ = p + 1;
    status_.passesDone = p + 1;
    status_.fullResolution = p + 1 >= scalePasses;
    status_.refinementsDone = refinement;
    status_.converged = p + 1 >= scalePasses + settings.refinementPasses;
    status_.frameMs = msSince(started_);
    status_.lastPassMs = msSince(passStart);
    status_.lastPass = FastStats{};
    counters.combine_each([&](const FastStats& c) { status_.lastPass.add(c); });
    FastRenderer::describePlan(*plan, &status_.lastPass);
    if (settings.timeBudgetMs > 0 && p + 1 < wanted && status_.frameMs > settings.timeBudgetMs) {
      status_.budgetReached = true;
      return;
    }
  }
}

}  // namespace voxplore
