// The progressive session without Qt: converged images equal FastRenderer::render whatever the
// pass schedule, generations and stale tiles, cancellation, unchanged frames, interaction, pause.
#include "render/progressive.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "procedural/procedural.h"

namespace voxplore {
namespace {

using Clock = std::chrono::steady_clock;

/// Assembles the tiles it receives into per-pass images and records generations.
struct Collector {
  std::mutex mutex;
  std::map<int, Image> passes;  // by scale
  std::vector<std::uint64_t> generations;
  std::atomic<int> tiles{0};

  ProgressiveRenderer::TileSink sink() {
    return [this](const PassTile& t) {
      std::lock_guard lk(mutex);
      Image& img = passes[t.scale];
      if (img.width != t.passWidth || img.height != t.passHeight)
        img = Image(t.passWidth, t.passHeight);
      for (int y = 0; y < t.pixels.height; ++y)
        for (int x = 0; x < t.pixels.width; ++x) img.at(t.x + x, t.y + y) = t.pixels.at(x, y);
      generations.push_back(t.generation);
      ++tiles;
    };
  }
  Image full() {
    std::lock_guard lk(mutex);
    return passes[1];
  }
};

struct Fixture : ::testing::Test {
  Volume volume = generateVolume(ProceduralKind::MarschnerLobb, {41, 41, 41}, VoxelType::UInt8);
  std::shared_ptr<FastRenderer> renderer = std::make_shared<FastRenderer>(volume, 8);

  FrameParams frame(int w = 100, int h = 76, double azimuth = 30) const {
    FrameParams f;
    f.width = w;
    f.height = h;
    f.tf = preset("viridis", volume.minValue(), volume.maxValue());
    f.camera = fitCamera(volume.boxMin(), volume.boxMax(), azimuth, 20, double(w) / h,
                         Projection::Perspective);
    return f;
  }
};

bool identical(const Image& a, const Image& b) {
  return a.width == b.width && a.height == b.height &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(a.pixels[0])) == 0;
}

TEST_F(Fixture, ConvergedImageEqualsTheDirectRenderForEverySchedule) {
  const FrameParams f = frame();
  const Image direct = renderer->render(f);
  for (const std::vector<int>& scales : {std::vector<int>{8, 4, 2, 1}, {1}, {3, 1}, {16, 5, 1}}) {
    for (int tile : {8, 24, 64}) {
      Collector c;
      ProgressiveRenderer session(renderer, c.sink());
      ProgressiveSettings s;
      s.scales = scales;
      s.tileSize = tile;
      s.coarseStep = tile == 24 ? 0.0 : 1.0;  // coarse passes at the frame's step, or coarser
      session.start(f, s);
      ASSERT_TRUE(session.waitIdle(60000));
      const ProgressiveStatus st = session.status();
      EXPECT_TRUE(st.converged);
      EXPECT_EQ(st.passesDone, int(scales.size()));
      EXPECT_DOUBLE_EQ(st.progress, 1.0);
      EXPECT_GE(st.firstTileMs, 0.0);
      EXPECT_TRUE(identical(c.full(), direct))
          << "schedule of " << scales.size() << " passes, tile " << tile;
      // Coarse passes are the frame rendered at their own size with the same camera, at
      // the coarse-pass step.
      for (int scale : scales) {
        if (scale == 1) continue;
        FrameParams g = f;
        g.width = (f.width + scale - 1) / scale;
        g.height = (f.height + scale - 1) / scale;
        if (s.coarseStep > 0) g.sampling.step = std::max(f.sampling.step, s.coarseStep);
        std::lock_guard lk(c.mutex);
        EXPECT_TRUE(identical(c.passes[scale], renderer->render(g))) << "scale " << scale;
      }
    }
  }
}

TEST_F(Fixture, ImageIsIdenticalForAnyThreadCount) {
  Image first;
  for (int threads : {1, 2, 4}) {
    FrameParams f = frame();
    f.threads = threads;
    Collector c;
    ProgressiveRenderer session(renderer, c.sink());
    session.start(f);
    ASSERT_TRUE(session.waitIdle(60000));
    if (threads == 1)
      first = c.full();
    else
      EXPECT_TRUE(identical(c.full(), first)) << threads << " threads";
  }
}

TEST_F(Fixture, NoStaleTileAfterStartReturnsAndTheStormEndsWithTheFreshImage) {
  std::atomic<std::uint64_t> latest{0};
  std::atomic<int> stale{0};
  Collector c;
  auto collect = c.sink();
  ProgressiveRenderer session(renderer, [&](const PassTile& t) {
    // Older than the last generation start() returned: stale. (A newer one may arrive
    // before start() has returned its number.)
    if (t.generation < latest.load()) ++stale;
    collect(t);
  });
  // 200 camera changes 1 ms apart (a storm of camera input, here without Qt).
  FrameParams f;
  std::uint64_t previous = 0;
  for (int i = 0; i < 200; ++i) {
    f = frame(160, 120, 30 + i);
    latest = session.start(f);
    if (i > 0) {
      EXPECT_EQ(latest.load(), previous + 1);  // a new frame, a new generation
    }
    previous = latest.load();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(session.waitIdle(60000));
  EXPECT_EQ(stale.load(), 0);
  EXPECT_TRUE(session.status().converged);
  const Image full = c.full(), direct = renderer->render(f);
  int differ = 0;
  for (std::size_t i = 0; i < direct.pixels.size(); ++i)
    differ += full.pixels[i] != direct.pixels[i];
  EXPECT_EQ(differ, 0) << "of " << direct.pixels.size();
}

TEST_F(Fixture, CancelStopsTheFrameAndDeliversNothingMore) {
  // A frame slow enough to be in flight: large, fine steps.
  FrameParams f = frame(512, 512);
  f.sampling.step = 0.05;
  std::atomic<int> tiles{0};
  ProgressiveRenderer session(renderer, [&](const PassTile&) { ++tiles; });
  ProgressiveSettings s;
  s.scales = {1};
  s.tileSize = 32;
  session.start(f, s);
  while (tiles.load() == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
  const auto t0 = Clock::now();
  session.cancel();
  const int atCancel = tiles.load();
  ASSERT_TRUE(session.waitIdle(10000));
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  EXPECT_EQ(tiles.load(), atCancel);
  EXPECT_FALSE(session.status().converged);
  EXPECT_LT(
      ms,
      5000.0);  // one packet per thread, not the rest of the frame (generous for loaded machines)
  std::cout << "cancel to idle: " << ms << " ms\n";
  // Starting the cancelled frame again renders it.
  session.start(f, s);
  ASSERT_TRUE(session.waitIdle(120000));
  EXPECT_TRUE(session.status().converged);
}

TEST_F(Fixture, UnchangedFrameIsNotRenderedAgain) {
  Collector c;
  ProgressiveRenderer session(renderer, c.sink());
  const FrameParams f = frame();
  const std::uint64_t g = session.start(f);
  ASSERT_TRUE(session.waitIdle(60000));
  const int tiles = c.tiles.load();
  EXPECT_EQ(session.start(f), g);
  ASSERT_TRUE(session.waitIdle(60000));
  EXPECT_EQ(c.tiles.load(), tiles);
  // A resized frame or a changed TF renders again, under a new generation.
  EXPECT_EQ(session.start(frame(104, 76)), g + 1);
  ASSERT_TRUE(session.waitIdle(60000));
  EXPECT_GT(c.tiles.load(), tiles);
  FrameParams h = frame(104, 76);
  for (auto& point : h.tf.opacity) point.opacity *= 0.5;
  EXPECT_EQ(session.start(h), g + 2);
}

TEST_F(Fixture, InteractionRendersCoarsePassesThenResumesWithoutRepeatingThem) {
  Collector c;
  ProgressiveRenderer session(renderer, c.sink());
  const FrameParams f = frame();
  ProgressiveSettings s;  // 8, 4, 2, 1
  s.interacting = true;
  const std::uint64_t g = session.start(f, s);
  ASSERT_TRUE(session.waitIdle(60000));
  ProgressiveStatus st = session.status();
  EXPECT_EQ(st.passesDone, 2);  // scales 8 and 4
  EXPECT_FALSE(st.converged);
  {
    std::lock_guard lk(c.mutex);
    EXPECT_EQ(c.passes.count(2), 0u);
    EXPECT_EQ(c.passes.count(1), 0u);
  }
  const int coarseTiles = c.tiles.load();
  s.interacting = false;
  EXPECT_EQ(session.start(f, s), g);  // same image: same generation, only the missing passes
  ASSERT_TRUE(session.waitIdle(60000));
  st = session.status();
  EXPECT_TRUE(st.converged);
  EXPECT_EQ(st.passesDone, 4);
  std::lock_guard lk(c.mutex);
  std::size_t fineTiles = 0;
  for (std::uint64_t gen : c.generations) EXPECT_EQ(gen, g);
  fineTiles = c.generations.size() - std::size_t(coarseTiles);
  // Passes 2 and 1 only: (50x38 + 100x76 pixels) in 64-pixel tiles = 1 + 4 tiles.
  EXPECT_EQ(fineTiles, 5u);
  EXPECT_TRUE(identical(c.passes[1], renderer->render(f)));
}

TEST_F(Fixture, PauseHoldsTilesUntilResumed) {
  Collector c;
  ProgressiveRenderer session(renderer, c.sink());
  session.setPaused(true);
  session.start(frame());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(c.tiles.load(), 0);
  EXPECT_TRUE(session.status().running);
  EXPECT_TRUE(session.status().paused);
  EXPECT_FALSE(session.waitIdle(20));
  session.setPaused(false);
  ASSERT_TRUE(session.waitIdle(60000));
  EXPECT_TRUE(session.status().converged);
}

TEST_F(Fixture, TimeBudgetStopsAfterAPass) {
  Collector c;
  ProgressiveRenderer session(renderer, c.sink());
  ProgressiveSettings s;
  s.timeBudgetMs = 1e-6;  // any pass exceeds it
  session.start(frame(), s);
  ASSERT_TRUE(session.waitIdle(60000));
  const ProgressiveStatus st = session.status();
  EXPECT_TRUE(st.budgetReached);
  EXPECT_EQ(st.passesDone, 1);
  EXPECT_FALSE(st.converged);
}

TEST_F(Fixture, InvalidSettingsAreRefused) {
  ProgressiveRenderer session(renderer, [](const PassTile&) {});
  ProgressiveSettings s;
  s.scales = {4, 2};
  EXPECT_THROW(session.start(frame(), s), Error);
  s.scales = {2, 4, 1};
  EXPECT_THROW(session.start(frame(), s), Error);
  s.scales = {1};
  s.tileSize = 12;
  EXPECT_THROW(session.start(frame(), s), Error);
  FrameParams bad = frame();
  bad.width = 0;
  EXPECT_THROW(session.start(bad), Error);
}

}  // namespace
}  // namespace voxplore

namespace voxplore {
namespace {

/// The session's running mean: the full pass, then each jittered pass added, times 1/(n+1).
Image meanOfPasses(FastRenderer& r, FrameParams f, int refinements) {
  Image sum = r.render(f);
  Image mean = sum;
  for (int k = 1; k <= refinements; ++k) {
    FrameParams g = f;
    g.sampling.jitter = true;
    g.sampling.jitterSeed = k;
    const Image pass = r.render(g);
    for (std::size_t i = 0; i < sum.pixels.size(); ++i) {
      sum.pixels[i] = sum.pixels[i] + pass.pixels[i];
      mean.pixels[i] = sum.pixels[i] * (1.0f / float(k + 1));
    }
  }
  return mean;
}

TEST_F(Fixture, RefinementPassesAverageJitteredLatticesAndContinue) {
  const FrameParams f = frame();
  Collector c;
  ProgressiveRenderer session(renderer, c.sink());
  ProgressiveSettings s;
  s.scales = {2, 1};
  s.refinementPasses = 3;
  const std::uint64_t g = session.start(f, s);
  ASSERT_TRUE(session.waitIdle(60000));
  ProgressiveStatus st = session.status();
  EXPECT_TRUE(st.converged);
  EXPECT_TRUE(st.fullResolution);
  EXPECT_EQ(st.refinementsDone, 3);
  EXPECT_EQ(st.passesDone, 5);
  EXPECT_DOUBLE_EQ(st.progress, 1.0);
  EXPECT_TRUE(identical(c.full(), meanOfPasses(*renderer, f, 3)));
  // The mean differs from the unjittered image, but not by much.
  const ImageError e = compareImages(c.full(), renderer->render(f));
  EXPECT_GT(e.maxAbs, 0.0);
  EXPECT_LT(e.maxAbs, 0.2);
  // More refinement on the same frame: the same generation, only the new passes.
  const int tiles = c.tiles.load();
  s.refinementPasses = 5;
  EXPECT_EQ(session.start(f, s), g);
  ASSERT_TRUE(session.waitIdle(60000));
  st = session.status();
  EXPECT_EQ(st.refinementsDone, 5);
  EXPECT_EQ(c.tiles.load() - tiles,
            2 * 4);  // two passes of 2 x 2 tiles (100 x 76 in 64-pixel tiles)
  EXPECT_TRUE(identical(c.full(), meanOfPasses(*renderer, f, 5)));
}

TEST_F(Fixture, CancelledRefinementRestartsFromTheFullPass) {
  FrameParams f = frame(256, 256);
  f.sampling.step = 0.1;
  std::atomic<int> refinementTiles{0};
  Collector c;
  auto collect = c.sink();
  ProgressiveRenderer session(renderer, [&](const PassTile& t) {
    if (t.pass >= 1) ++refinementTiles;
    collect(t);
  });
  ProgressiveSettings s;
  s.scales = {1};
  s.tileSize = 16;
  s.refinementPasses = 40;
  session.start(f, s);
  while (refinementTiles.load() < 300) std::this_thread::sleep_for(std::chrono::microseconds(200));
  // Asking for fewer passes mid-refinement cuts the current pass: the sum restarts cleanly.
  s.refinementPasses = 2;
  session.start(f, s);
  ASSERT_TRUE(session.waitIdle(120000));
  EXPECT_TRUE(session.status().converged);
  EXPECT_TRUE(identical(c.full(), meanOfPasses(*renderer, f, 2)));
}

}  // namespace
}  // namespace voxplore
