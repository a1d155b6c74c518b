// The fast renderer: coherent 8x8 ray packets traverse the implicit min-max BVH front to back
// (Knoll et al. 2011, Listing 1), skip nodes the transfer function makes empty, and march the
// samples of each leaf with the SIMD kernel. It computes the reference renderer's image (same
// lattice, same segments, same compositing) in single precision with table lookups.
//
// Exactness of the skipping: leaves are bricks of a grid, so along each axis a ray's time in
// successive slabs is partitioned by the brick planes, and every sample t_k falls in exactly
// one leaf (half-open intervals, one formula per plane). An empty node's samples have opacity 0
// under the model; with pre-integration the sample just before a non-empty leaf is marched too,
// since its segment ends inside it. Within a leaf, only the box of cells that its empty slabs
// and blocks leave is marched (classifyNodes), and each ray only from its first to its last
// crossing of a block that can contribute (leafSpans); a dense node marched whole, only over
// the box of its leaves' boxes: the samples cut off lie in cells whose corners all have
// opacity 0, as do those of an empty node.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>

#include "bvh/bvh.h"
#include "core/image.h"
#include "core/volume.h"
#include "kernels/march.h"
#include "render/frame.h"
#include "render/tf_tables.h"

namespace voxplore {

enum class KernelKind { Simd, Scalar };

/// The kernels' read-only view of a volume (it must outlive the view).
MarchVolume marchVolumeOf(const Volume& volume);
/// Points the kernel parameters at the TF tables and the step table (kept alive by the caller)
/// and sets the lookup range and the gradient units (setGradientUnits).
void bindTables(MarchParams& p, const TfTables& tables, const std::vector<MarchStep>& step,
                const Volume& volume);
/// The factors the kernels multiply index-space differences by (invSpacing) and the unlit
/// floor in the same units, scaled so gradients stay within single precision for any data.
void setGradientUnits(MarchParams& p, const Volume& volume);

/// TfTables::nodeClass, leafOccupancy and nodeBox for `bvh` from the tables, and per brick the
/// leaf's box (`boxes`, in the leaf's cells; nodeBox holds it in the volume's). A leaf's box
/// holds its cells outside every slab and block the tables call empty (on the slab's or
/// block's conservative range): every cell outside it has all its corners, so every value its
/// trilinear interpolant takes, where the transfer function's opacity is 0; a leaf whose box
/// is empty (a whole axis of slabs, or every block, ruled out) is classified empty. The
/// occupancy bits mark the blocks not ruled out; a node's box is the box of its leaves' boxes.
/// Below a node classified empty, classes, boxes and bits are left as they were: the traversal
/// never reads them.
void classifyNodes(const Bvh& bvh, const TfTables& tables, std::vector<CellBox>& boxes,
                   std::vector<std::uint64_t>& occupancy, std::vector<std::uint8_t>& classes,
                   std::vector<NodeBox>& nodeBoxes);

/// The cells of a leaf that its rays march: those of its box, and with occupancy bits only
/// those in the blocks marked (the dense test of classifyNodes counts these).
double markedCells(const Bvh& bvh, const BvhNode& leaf, const CellBox& box, std::uint64_t occupied);

/// Counters of one frame.
struct FastStats {
  std::uint64_t rays = 0;
  std::uint64_t samples = 0;  ///< samples marched
  std::uint64_t samplesSkipped =
      0;  ///< lattice samples never marched (empty space, constant nodes)
  std::uint64_t nodesVisited = 0;
  std::uint64_t nodesEmpty = 0;  ///< nodes culled as empty by the transfer function
  std::uint64_t leavesMarched = 0;
  std::uint64_t segmentsConstant = 0;  ///< ray segments integrated as constant sub-volumes
  std::uint64_t raysTerminated = 0;    ///< rays stopped by early termination
  double tablesMs = 0.0;               ///< transfer-function tables (0 when reused)
  double renderMs = 0.0;
  void add(const FastStats& other);  ///< sums the counters (not the times)
};

/// A frame prepared for rendering (opaque): parameters, tables and kernel set-up. Tiles of one
/// plan may render concurrently; the plan keeps what it reads alive, but not the volume.
struct FramePlan;

class FastRenderer {
 public:
  /// Builds the BVH (leaf size L) for the volume, which must outlive the renderer.
  FastRenderer(const Volume& volume, int leafSize = kDefaultLeafSize,
               const Progress& progress = {});

  /// Renders a frame. `useBvh` false marches every ray through the whole volume (the paper's
  /// "SIMD without BVH" column). The tables are rebuilt only when the TF or u change.
  Image render(const FrameParams& frame, FastStats* stats = nullptr, bool useBvh = true,
               KernelKind kernel = KernelKind::Simd);
  /// render() into `image`, whose pixels are reused when it has the frame's size (as a
  /// viewer's framebuffer: a fresh 512x512 image is 4 MB of pages to fault in and clear, ~12 ms
  /// on this kind of VM, against a 14 ms frame); every pixel is written.
  void render(const FrameParams& frame, Image& image, FastStats* stats = nullptr,
              bool useBvh = true, KernelKind kernel = KernelKind::Simd);

  /// Prepares a frame: rebuilds the TF tables when the TF or u changed. Thread-safe; a plan
  /// stays valid while later plans are made.
  std::shared_ptr<const FramePlan> plan(const FrameParams& frame, bool useBvh = true,
                                        KernelKind kernel = KernelKind::Simd);
  /// Renders pixels [x0, x0+w) x [y0, y0+h) of a planned frame into `tile` (resized to the part
  /// inside the frame) on the calling thread; x0 and y0 are multiples of 8. Pixels equal those
  /// of render(). Adds the counters to `stats`. Checks `cancel` before each 8x8 packet and
  /// returns false, the tile incomplete, once it is set.
  static bool renderTile(const FramePlan& plan, int x0, int y0, int w, int h, Image& tile,
                         FastStats* stats = nullptr, const std::atomic<bool>* cancel = nullptr);

  const Bvh& bvh() const { return bvh_; }
  const Volume& volume() const { return volume_; }

 private:
  std::shared_ptr<const TfTables> tablesFor(const TransferFunction& tf, double u, double* buildMs);
  const Volume& volume_;
  Bvh bvh_;
  TransferFunction tablesTf_;
  double tablesU_ = -1;
  std::mutex planMutex_;  ///< guards the table cache below
  std::shared_ptr<TfTables> tables_;
  std::vector<CellBox> leafBoxes_;  ///< classifyNodes' leaf boxes (read through nodeBox)
  std::vector<MarchStep> step_;
  double stepDt_ = -1;
};

}  // namespace voxplore
