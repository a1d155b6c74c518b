// The per-transfer-function classification of the BVH's nodes, rebuilt with the TF tables
// (render/tf_tables.h) whenever the transfer function changes: one class byte per node (empty,
// full, dense), per leaf the box of cells its empty slabs and blocks leave and the mask of its
// blocks that can contribute, per node the box of its leaves' boxes. Traversal
// (render/packet_tracer.cpp) reads them with one load a node.
#pragma once

#include <cstdint>
#include <vector>

#include "bvh/bvh.h"
#include "core/volume.h"
#include "render/clip.h"
#include "render/frame.h"
#include "render/tf_tables.h"

namespace voxplore {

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

/// The same into the tables' own nodeClass, leafOccupancy and nodeBox, re-examining only what
/// can have changed since they were last classified (TfTables::classifiedBins): the nodes whose
/// range meets a bin whose opacity bits (positive somewhere, positive all over) changed, and
/// what lies below a node that was empty. Every other node keeps its outputs, which are what a
/// whole classification would give (its range and everything below hold only unchanged bins).
/// Dragging a colour or an opacity that stays above 0 changes no bin: nothing is re-examined.
void reclassifyNodes(const Bvh& bvh, TfTables& tables, std::vector<CellBox>& boxes);

/// Per bin of the tables, bit 0 when the opacity can be above 0 on it and bit 1 when it is
/// above 0 all over it: all that the classification depends on besides the BVH.
std::vector<std::uint8_t> binBits(const TfTables& tables);

/// `classes` with every node that the clip cuts away (its box wholly outside the clipped region,
/// docs/rendering-model.md, section 9) marked kNodeEmpty: the traversal never visits it. Walks
/// down only through the nodes the region's boundary crosses.
std::vector<std::uint8_t> clipNodeClasses(const Bvh& bvh, const Volume& volume,
                                          const std::vector<std::uint8_t>& classes,
                                          const Clip& clip);

/// The node classes of a projection mode (docs/rendering-model.md, section 10): kNodeEmpty for
/// MIP where the node's range reaches no higher than the transfer function's transparent floor
/// `threshold`, for MinIP where it reaches no lower than its transparent ceiling; no class for
/// the average (every sample counts); for an isosurface where the range does not hold the
/// isovalue `threshold` (section 11).
std::vector<std::uint8_t> projectionNodeClasses(const Bvh& bvh, RenderMode mode, double threshold);

/// The cells of a leaf that its rays march: those of its box, and with occupancy bits only
/// those in the blocks marked (the dense test of classifyNodes counts these).
double markedCells(const Bvh& bvh, const BvhNode& leaf, const CellBox& box, std::uint64_t occupied);

}  // namespace voxplore
