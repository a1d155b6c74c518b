#include "render/fast_renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>

#include "core/error.h"
#include "core/timing.h"
#include "kernels/dispatch.h"
#include "render/arena.h"
#include "render/packet_tracer.h"
#include "render/reference_renderer.h"

namespace voxplore {

namespace {

/// Flush denormals to zero (and treat them as zero) while a render task runs.
class DenormalsAreZero {
 public:
  DenormalsAreZero() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040); }
  ~DenormalsAreZero() { _mm_setcsr(saved_); }

 private:
  unsigned saved_;
};

}  // namespace

std::uint64_t rendererBytesFor(const Dims& dims, int leafSize) {
  const std::uint64_t bricks = Bvh::bricksFor(dims, leafSize);
  const std::uint64_t nodes = 2 * bricks - 1;
  // Per set of tables: per node its class, box and boxed cells, per leaf its occupancy bits;
  // the sample, pre-integration and step tables at their largest, and the range table.
  const std::uint64_t perNode = sizeof(std::uint8_t) + sizeof(NodeBox) + sizeof(double);
  const std::uint64_t entries = 16384;
  const std::uint64_t perEntry = 4 * sizeof(float) * 2 + sizeof(std::uint32_t) + sizeof(MarchStep);
  const std::uint64_t ranges =
      std::uint64_t(TfTables::kRangeBins) * TfTables::kRangeBins * 8 * sizeof(float);
  const std::uint64_t tables =
      nodes * perNode + bricks * sizeof(std::uint64_t) + entries * perEntry + ranges;
  return Bvh::bytesFor(dims, leafSize) + 2 * tables + bricks * sizeof(CellBox);
}

void checkRendererBudget(const Volume& volume, int leafSize) {
  const std::uint64_t voxels = volume.mapped() ? 0 : volume.bytes();
  const std::uint64_t renderer = rendererBytesFor(volume.dims(), leafSize);
  const std::uint64_t budget = memoryBudget();
  if (voxels + renderer <= budget) return;
  const std::string name = volume.source.empty()
                               ? "the volume"
                               : std::filesystem::path(volume.source).filename().string();
  if (voxels == 0)
    fail(name, ": its BVH and tables need ", formatBytes(double(renderer)),
         ", more than the memory budget of ", formatBytes(double(budget)));
  fail(name, ": needs ", formatBytes(double(voxels + renderer)), " (", formatBytes(double(voxels)),
       " of voxels and ", formatBytes(double(renderer)),
       " for its BVH and tables), more than the memory budget of ", formatBytes(double(budget)));
}

namespace {
/// The volume, once the memory budget is known to hold it and its renderer.
const Volume& budgeted(const Volume& volume, int leafSize) {
  checkRendererBudget(volume, leafSize);
  return volume;
}
}  // namespace

FastRenderer::FastRenderer(const Volume& volume, int leafSize, const Progress& progress)
    : volume_(volume), bvh_(budgeted(volume, leafSize), leafSize, progress) {}

std::string scalarFallbackNote(const Volume&) {
  // (The SIMD kernels take every volume but those one voxel wide in x: simdSupports.)
  return "a volume one voxel wide in x renders with the scalar kernel (the SIMD kernels "
         "fetch voxels in pairs along x)";
}

bool FastRenderer::simdKernels() const {
  return simdSupports(marchVolumeOf(volume_));
}

std::shared_ptr<const TfTables> FastRenderer::tablesFor(const TransferFunction& tf, double u,
                                                        double* buildMs, bool* rebuilt) {
  *buildMs = 0.0;
  *rebuilt = false;
  if (!tables_ || tablesU_ != u || !(tf == tablesTf_)) {
    *rebuilt = true;
    // Rebuilt in place unless a frame plan still reads the old tables; then in the spare
    // unless a plan reads that too. Either keeps its last classification, so a drag of the
    // transfer function, whose frames alternate between the two, re-examines only what the
    // edit can change (reclassifyNodes).
    if (!tables_ || tables_.use_count() > 1) {
      if (spare_ && spare_.use_count() == 1) {
        std::swap(tables_, spare_);
      } else {
        spare_ = std::move(tables_);
        tables_ = std::make_shared<TfTables>();
      }
    }
    // The last plan that read the old tables released them with an acq_rel decrement; this
    // fence orders its reads before the rebuild below.
    std::atomic_thread_fence(std::memory_order_acquire);
    rebuildTfTables(*tables_, tf, u, volume_.minValue(), volume_.maxValue());
    const auto start = Clock::now();
    reclassifyNodes(bvh_, *tables_, leafBoxes_);
    tables_->buildMs += msSince(start);
    tablesTf_ = tf;
    tablesU_ = u;
    *buildMs = tables_->buildMs;
  }
  return tables_;
}

/// A frame ready to render: its own copy of the parameters and of the step-opacity table, the
/// shared TF tables, and the context every packet reads.
struct FramePlan {
  FrameParams frame;
  std::shared_ptr<const TfTables> tables;
  /// The node classes the traversal reads when they are not the tables' (nodeClassesFor).
  std::shared_ptr<const std::vector<std::uint8_t>> classes;
  std::optional<Shader> capShader;  ///< capped cuts' shading (FrameContext::capShader)
  std::vector<MarchStep> step;
  FrameContext ctx{};
  SampleSpacing spacing;
  double tablesMs = 0.0;
  bool tablesRebuilt = false;
  bool scalarFallback = false;  ///< SIMD asked for, the volume one voxel wide in x
};

std::shared_ptr<const std::vector<std::uint8_t>> FastRenderer::nodeClassesFor(
    const FrameParams& f, const TfTables& tables) {
  if (f.mode == RenderMode::Dvr && !f.clip.active()) return nullptr;  // the tables' own
  // What the projection modes may skip (docs/rendering-model.md, section 10).
  const double threshold = f.mode == RenderMode::Mip     ? transparentFloor(f.tf)
                           : f.mode == RenderMode::MinIp ? transparentCeiling(f.tf)
                           : f.mode == RenderMode::Iso   ? f.iso.value
                                                         : 0.0;
  if (classes_ && classesMode_ == f.mode && classesThreshold_ == threshold &&
      classesClip_ == f.clip)
    return classes_;
  std::vector<std::uint8_t> c =
      f.mode == RenderMode::Dvr ? tables.nodeClass : projectionNodeClasses(bvh_, f.mode, threshold);
  if (f.clip.active()) c = clipNodeClasses(bvh_, volume_, c, f.clip);
  classes_ = std::make_shared<const std::vector<std::uint8_t>>(std::move(c));
  classesMode_ = f.mode;
  classesThreshold_ = threshold;
  classesClip_ = f.clip;
  return classes_;
}

std::shared_ptr<const FramePlan> FastRenderer::plan(const FrameParams& f,
                                                    const RenderOptions& options) {
  f.validate("frame");
  std::lock_guard lock(planMutex_);
  auto plan = std::make_shared<FramePlan>();
  plan->frame = f;
  const glm::dvec3 sp = volume_.spacing();
  const double u = referenceLength(f, volume_);
  plan->tables = tablesFor(f.tf, u, &plan->tablesMs, &plan->tablesRebuilt);
  const TfTables& tables = *plan->tables;
  if (plan->tablesRebuilt) classes_.reset();  // (made from the old classes)

  FrameContext& ctx = plan->ctx;
  ctx.bvh = &bvh_;
  ctx.tables = &tables;
  ctx.frame = &plan->frame;
  ctx.useBvh = options.bvh;
  const CameraFrame camera = cameraFrame(f.camera);
  // Rays outside the projection of the volume's box met with the crop box see nothing.
  const CropBox seen = clippedBox(f.clip, volume_.boxMin(), volume_.boxMax());
  if (seen.lo.x <= seen.hi.x && seen.lo.y <= seen.hi.y && seen.lo.z <= seen.hi.z)
    ctx.pixels = boxPixels(f.camera, camera, seen.lo, seen.hi, f.width, f.height);
  else
    ctx.pixels = PixelRect{};  // (no pixel)
  ctx.clip = f.clip.active() ? &plan->frame.clip : nullptr;
  ctx.capShader = nullptr;
  if (ctx.clip && f.clip.capped && f.mode == RenderMode::Dvr) {
    plan->capShader.emplace(volume_, f);
    ctx.capShader = &*plan->capShader;
  }
  ctx.slices = f.slices.active() ? &plan->frame.slices : nullptr;
  ctx.volume = &volume_;
  ctx.mode = f.mode;
  ctx.pruneBound = 0.0f;
  if (f.mode == RenderMode::Mip) {  // (rounded down: never above the floor's top)
    const double v0 = transparentFloor(f.tf);
    ctx.pruneBound = float(v0);
    if (double(ctx.pruneBound) > v0)
      ctx.pruneBound = std::nextafter(ctx.pruneBound, -std::numeric_limits<float>::infinity());
  } else if (f.mode == RenderMode::MinIp) {  // (rounded up)
    const double v1 = transparentCeiling(f.tf);
    ctx.pruneBound = float(v1);
    if (double(ctx.pruneBound) < v1)
      ctx.pruneBound = std::nextafter(ctx.pruneBound, std::numeric_limits<float>::infinity());
  }
  plan->classes = nodeClassesFor(f, tables);
  ctx.nodeClass = plan->classes ? plan->classes->data() : tables.nodeClass.data();
  ctx.deltaP = float(f.sampling.deltaP);
  for (int a = 0; a < 3; ++a) ctx.spacing[a] = float(sp[a]);
  // The step and differential bounds after the limits of docs/rendering-model.md, section 8; the
  // plan's own frame carries the bounds to the tiles' lattices.
  const SampleSpacing spacing = sampleSpacing(f, volume_);
  plan->frame.sampling.dtMin = spacing.dtMin;
  plan->frame.sampling.dtMax = spacing.dtMax;
  plan->spacing = spacing;
  const float dt = float(spacing.dt);
  if (stepDt_ != double(dt) || plan->tablesRebuilt) {
    step_ = stepTable(tables, dt);
    stepDt_ = dt;
  }
  plan->step = step_;
  MarchParams& m = ctx.march;
  m = marchParamsFor(f, volume_, tables, plan->step, dt, camera);
  // Constant sub-volumes need an unlit, post-classified frame and a TF with a plateau that
  // even a single leaf can sit on; otherwise nodes without empty parts are marched whole.
  ctx.constantPossible = false;
  if (m.lighting == LightingMode::Off && !m.preIntegration && ctx.deltaP > 0) {
    const float L = float(bvh_.leafSize());
    const float leafDiagonal =
        L * std::sqrt(ctx.spacing[0] * ctx.spacing[0] + ctx.spacing[1] * ctx.spacing[1] +
                      ctx.spacing[2] * ctx.spacing[2]);
    float sigma, rgb[3];
    for (int b = 0; b < TfTables::kBins && !ctx.constantPossible; ++b) {
      const float v = tables.binLo + (float(b) + 0.5f) / tables.binScale;
      ctx.constantPossible = tables.constant(v, v, leafDiagonal, ctx.deltaP, &sigma, rgb);
    }
  }
  const bool simd = options.kernel == KernelKind::Simd && simdSupports(m.vol);
  plan->scalarFallback = options.kernel == KernelKind::Simd && !simd;
  if (projects(f.mode)) {
    // Nothing composited: no termination, pre-integration, lighting or closed forms.
    m.termination = 2.0f;
    m.preIntegration = false;
    m.lighting = LightingMode::Off;
    ctx.constantPossible = false;
  }
  if (f.mode == RenderMode::Iso) {
    // The first crossing only: no compositing, termination, pre-integration or closed forms.
    m.termination = 2.0f;
    m.preIntegration = false;
    m.isoValue = float(f.iso.value);
    ctx.constantPossible = false;
    const glm::dvec3 c = f.tf.colorAt(f.iso.value);
    for (int a = 0; a < 3; ++a) ctx.isoColor[a] = float(c[a]);
    ctx.isoOpacity = float(f.iso.opacity);
    ctx.isoTolerance = float(1e-4 * volume_.minSpacing());
  }
  ctx.kernel = simd ? marchSimd() : &marchScalar;
  ctx.project = simd ? projectSimd() : &projectScalar;
  ctx.iso = simd ? isoSimd() : &isoScalar;
  ctx.isoRefine = simd ? isoRefineSimd() : &isoRefineScalar;
  ctx.spans = simd ? leafSpansSimd() : &leafSpansScalar;
  ctx.raySetup = options.kernel == KernelKind::Simd ? raySetupSimd() : &raySetupScalar;
  ctx.rays = raySetupFor(f, volume_, camera);
  return plan;
}

const FrameContext& FastRenderer::context(const FramePlan& plan) {
  return plan.ctx;
}

void FastRenderer::describePlan(const FramePlan& plan, FastStats* stats) {
  stats->tablesMs = plan.tablesMs;
  stats->tablesRebuilt = plan.tablesRebuilt;
  stats->stepUsed = plan.spacing.step;
  stats->stepRaised = plan.spacing.raised;
  stats->scalarFallback = plan.scalarFallback;
}

void FastStats::add(const FastStats& o) {
  rays += o.rays;
  samples += o.samples;
  samplesSkipped += o.samplesSkipped;
  nodesVisited += o.nodesVisited;
  nodesEmpty += o.nodesEmpty;
  leavesMarched += o.leavesMarched;
  segmentsConstant += o.segmentsConstant;
  raysTerminated += o.raysTerminated;
}

bool FastRenderer::renderTile(const FramePlan& plan, int x0, int y0, int w, int h, Image& tile,
                              FastStats* stats, const std::atomic<bool>* cancel) {
  const FrameContext& ctx = plan.ctx;
  const FrameParams& f = plan.frame;
  if (x0 % kPacket || y0 % kPacket || x0 < 0 || y0 < 0 || w < 0 || h < 0)
    fail("a tile must start at a multiple of ", kPacket, " pixels");
  w = std::min(w, f.width - x0);
  h = std::min(h, f.height - y0);
  if (tile.width != w || tile.height != h)
    tile = Image(w, h);
  else  // rays that miss stay clear (memset: std::fill of vec4 compiled to a loop of stores)
    std::memset(static_cast<void*>(tile.pixels.data()), 0, tile.pixels.size() * sizeof(glm::vec4));
  DenormalsAreZero ftz;
  Counters c;
  Packet packet;
  std::vector<float> lattice;  // differential sampling only
  bool complete = true;
  for (int py = y0; py < y0 + h && complete; py += kPacket) {
    for (int px = x0; px < x0 + w; px += kPacket) {
      if (cancel && cancel->load(std::memory_order_relaxed)) {
        complete = false;
        break;
      }
      // Packets wholly outside the box's projection have no ray to set up.
      if (!ctx.pixels.overlaps(px, py, px + kPacket - 1, py + kPacket - 1)) continue;
      setupRays(ctx, px, py, packet, c);
      if (f.sampling.rda > 0) buildLattice(f.sampling, packet, lattice);
      c.lattice += tracePacket(ctx, packet, c);
      for (int r = 0; r < packet.count; ++r) {
        const int gx = px + packet.pixel[r] % kPacket, gy = py + packet.pixel[r] / kPacket;
        tile.at(gx - x0, gy - y0) =
            glm::vec4(packet.rays.rgba[0][r], packet.rays.rgba[1][r], packet.rays.rgba[2][r],
                      std::min(packet.rays.rgba[3][r], 1.0f));
      }
    }
  }
  if (stats) {
    FastStats s;
    s.rays = c.rays;
    s.samples = c.samples;
    s.nodesVisited = c.nodes;
    s.nodesEmpty = c.empty;
    s.leavesMarched = c.leaves;
    s.raysTerminated = c.terminated;
    s.samplesSkipped = c.lattice > c.samples ? c.lattice - c.samples : 0;
    s.segmentsConstant = c.constant;
    stats->add(s);
  }
  return complete;
}

Image FastRenderer::render(const FrameParams& f, FastStats* stats, const RenderOptions& options) {
  Image image;
  render(f, image, stats, options);
  return image;
}

void FastRenderer::render(const FrameParams& f, Image& image, FastStats* stats,
                          const RenderOptions& options) {
  const auto start = Clock::now();
  const std::shared_ptr<const FramePlan> plan = this->plan(f, options);
  // Tiles of 8x8 rays in rows; the same packets whatever the thread count or tiling, so the
  // image is identical for any of them. The tiles cover the image: no pixel needs clearing.
  if (image.width != f.width || image.height != f.height ||
      image.pixels.size() != std::size_t(f.width) * std::size_t(f.height))
    image = Image(f.width, f.height);
  const int px = (f.width + kPacket - 1) / kPacket, py = (f.height + kPacket - 1) / kPacket;
  tbb::combinable<FastStats> counters;
  arenaFor(f.threads).execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, px * py),
                      [&](const tbb::blocked_range<int>& range) {
                        FastStats& c = counters.local();
                        Image tile;
                        for (int t = range.begin(); t < range.end(); ++t) {
                          const int x0 = (t % px) * kPacket, y0 = (t / px) * kPacket;
                          renderTile(*plan, x0, y0, kPacket, kPacket, tile, &c);
                          for (int y = 0; y < tile.height; ++y)
                            std::copy_n(&tile.at(0, y), tile.width, &image.at(x0, y0 + y));
                        }
                      });
  });
  if (stats) {
    *stats = FastStats{};
    counters.combine_each([&](const FastStats& c) { stats->add(c); });
    describePlan(*plan, stats);
    stats->renderMs = msSince(start);
  }
}

}  // namespace voxplore
