// The fast renderer: coherent 8x8 ray packets traverse the implicit min-max BVH front to back
// (Knoll et al. 2011, Listing 1), skip nodes the transfer function makes empty, and march the
// samples of each leaf with the SIMD kernel. It computes the reference renderer's image (same
// lattice, same segments, same compositing) in single precision with table lookups.
//
// The traversal and its exactness: render/packet_tracer.h; the kernels' parameters:
// render/kernel_binding.h; the per-TF node classes: render/classify.h.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>

#include "bvh/bvh.h"
#include "core/image.h"
#include "core/volume.h"
#include "kernels/march.h"
#include "render/classify.h"
#include "render/frame.h"
#include "render/kernel_binding.h"
#include "render/tf_tables.h"

namespace voxplore {

enum class KernelKind { Simd, Scalar };

/// How the fast renderer traces a frame: the variants the paper's table and the tests compare.
struct RenderOptions {
  /// False marches every ray through the whole volume (the paper's "SIMD without BVH" column).
  bool bvh = true;
  /// The scalar twin marches and sets up the rays instead of the SIMD kernels.
  KernelKind kernel = KernelKind::Simd;
};

/// Counters of one frame.
struct FastStats {
  std::uint64_t rays = 0;
  std::uint64_t samples = 0;  ///< samples marched
  /// Lattice samples never marched (empty space, constant nodes).
  std::uint64_t samplesSkipped = 0;
  std::uint64_t nodesVisited = 0;
  std::uint64_t nodesEmpty = 0;  ///< nodes culled as empty by the transfer function
  std::uint64_t leavesMarched = 0;
  std::uint64_t segmentsConstant = 0;  ///< ray segments integrated as constant sub-volumes
  std::uint64_t raysTerminated = 0;    ///< rays stopped by early termination
  double tablesMs = 0.0;               ///< transfer-function tables (0 when reused)
  bool tablesRebuilt = false;          ///< the frame rebuilt the TF tables (its TF or u changed)
  /// The step sampled, in units of u (raised as docs/rendering-model.md, section 8, says).
  double stepUsed = 0.0;
  bool stepRaised = false;  ///< the frame's step (or dtMin) was below the floor and raised
  /// The SIMD kernels were asked for but cannot march this volume (simdSupports: an x size of
  /// 1): the scalar twin marched it, many times slower.
  bool scalarFallback = false;
  double renderMs = 0.0;
  void add(const FastStats& other);  ///< sums the counters (not the times)
};

/// One sentence for the user when the SIMD kernels cannot march a volume (simdSupports) and
/// the scalar twin does instead: why, and what it costs.
std::string scalarFallbackNote(const Volume& volume);

struct FrameContext;  // render/packet_tracer.h

/// A frame prepared for rendering (opaque): parameters, tables and kernel set-up. Tiles of one
/// plan may render concurrently; the plan keeps what it reads alive, but not the volume.
struct FramePlan;

/// What a FastRenderer of a volume of `dims` allocates beside the voxels, with leaves of
/// `leafSize`: its BVH (Bvh::bytesFor) and two sets of transfer-function tables with their
/// node classification (those a frame reads, and those before while a plan still reads them).
std::uint64_t rendererBytesFor(const Dims& dims, int leafSize = kDefaultLeafSize);

/// Throws Error when the volume's own memory (none for voxels mapped from a file) and the
/// renderer's (rendererBytesFor) exceed the memory budget, with both sizes in its sentence.
void checkRendererBudget(const Volume& volume, int leafSize = kDefaultLeafSize);

class FastRenderer {
 public:
  /// Builds the BVH (leaf size L) for the volume, which must outlive the renderer; throws
  /// Error first when the memory budget cannot hold it (checkRendererBudget).
  FastRenderer(const Volume& volume, int leafSize = kDefaultLeafSize,
               const Progress& progress = {});

  /// Renders a frame. The tables are rebuilt only when the TF or u change.
  Image render(const FrameParams& frame, FastStats* stats = nullptr,
               const RenderOptions& options = {});
  /// render() into `image`, whose pixels are reused when it has the frame's size (as a
  /// viewer's framebuffer: a fresh image is pages to fault in and clear, which can cost as
  /// much as the frame); every pixel is written.
  void render(const FrameParams& frame, Image& image, FastStats* stats = nullptr,
              const RenderOptions& options = {});

  /// Prepares a frame: rebuilds the TF tables when the TF or u changed. Thread-safe; a plan
  /// stays valid while later plans are made.
  std::shared_ptr<const FramePlan> plan(const FrameParams& frame,
                                        const RenderOptions& options = {});
  /// Renders pixels [x0, x0+w) x [y0, y0+h) of a planned frame into `tile` (resized to the part
  /// inside the frame) on the calling thread; x0 and y0 are multiples of 8. Pixels equal those
  /// of render(). Adds the counters to `stats`. Checks `cancel` before each 8x8 packet and
  /// returns false, the tile incomplete, once it is set.
  static bool renderTile(const FramePlan& plan, int x0, int y0, int w, int h, Image& tile,
                         FastStats* stats = nullptr, const std::atomic<bool>* cancel = nullptr);

  /// What every packet of the plan reads (its kernels, their parameters, the ray set-up): for
  /// tests that trace the plan's own rays.
  static const FrameContext& context(const FramePlan& plan);

  /// The plan's own figures into `stats`: its tables (time, rebuilt), the step it samples
  /// with (and whether it was raised) and whether it fell back to the scalar kernels.
  static void describePlan(const FramePlan& plan, FastStats* stats);

  /// True when KernelKind::Simd frames of this volume run the SIMD kernels (simdSupports).
  bool simdKernels() const;

  const Bvh& bvh() const { return bvh_; }
  const Volume& volume() const { return volume_; }

 private:
  std::shared_ptr<const TfTables> tablesFor(const TransferFunction& tf, double u, double* buildMs,
                                            bool* rebuilt);
  const Volume& volume_;
  Bvh bvh_;
  TransferFunction tablesTf_;
  double tablesU_ = -1;
  std::mutex planMutex_;  ///< guards the table cache below
  std::shared_ptr<TfTables> tables_;
  std::shared_ptr<TfTables> spare_;  ///< the tables before, while a plan read them
  std::vector<CellBox> leafBoxes_;   ///< classifyNodes' leaf boxes (read through nodeBox)
  /// The node classes a frame traverses with when they are not the tables' own: for a
  /// projection mode what it may skip, with what the clip cuts away marked empty. Cached for
  /// the mode, threshold and clip they were made for (and dropped when the tables change).
  std::shared_ptr<const std::vector<std::uint8_t>> nodeClassesFor(const FrameParams& f,
                                                                  const TfTables& tables);
  std::shared_ptr<const std::vector<std::uint8_t>> classes_;
  RenderMode classesMode_ = RenderMode::Dvr;
  double classesThreshold_ = 0;
  Clip classesClip_;
  std::vector<MarchStep> step_;
  double stepDt_ = -1;
};

}  // namespace voxplore
