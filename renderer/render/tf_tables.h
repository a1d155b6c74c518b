// Per-transfer-function tables for the fast renderer, rebuilt whenever the transfer function
// (or the reference length) changes; the BVH never is.
//
// - Sample table: sigma and colour at `entries` values evenly spaced over the volume's range,
//   interleaved as (r, g, b, sigma) so one lookup touches one cache line; nearest entry. An
//   entry whose values differ from the transfer function somewhere on the values it stands for
//   by more than kEntryTolerance (a step, a spike narrower than an entry, a steep ramp) is
//   marked (kExactEntry): a sample there is evaluated from the control points, so the table
//   reproduces the transfer function exactly at its control points and its steps
//   (docs/rendering-model.md, section 7).
// - Pre-integration (docs/rendering-model.md, section 4): prefix integrals of sigma and of
//   c * sigma at the same values, so a segment from va to vb of any length d gets alpha = 1 -
//   exp(-D d) with D = (S(vb) - S(va)) / (vb - va), and below one entry's width the sample table's
//   sigma directly: no division by a vanishing difference, no dependence on the step.
// - Classification: per bin of 256, whether the opacity can be above 0 on it (and whether it is
//   above 0 all over it), as prefix counts; ranges round outward to whole bins, so a node
//   whose bins all have opacity 0 provably contributes nothing under the model.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "bvh/bvh.h"
#include "core/transfer_function.h"
#include "kernels/march.h"

namespace voxplore {

/// Cells [lo, hi) per axis in the volume's cell coordinates (lo > hi when there is none).
struct NodeBox {
  float lo[3], hi[3];
};

struct TfTables {
  static constexpr int kBins = 256;
  int entries = 0;
  float lo = 0.0f;     ///< value of entry 0
  float scale = 1.0f;  ///< entries per data unit: entry i holds the value lo + i / scale
  /// The same grid in double, as the tables were computed: entry i at valueLo + i valueStep.
  double valueLo = 0.0, valueStep = 1.0;
  std::vector<float> rgbs;  ///< entries x (r, g, b, sigma), sigma per world unit
  /// entries x colour packed 10:10:10 (r in the low bits), copied beside each full step's
  /// opacity into the step table (stepTable) so the kernel fetches both with one load;
  /// quantisation 1/1023 changes no 8-bit pixel.
  std::vector<std::uint32_t> packedRgb;
  /// entries x (Er, Eg, Eb, S): integrals from lo. S's sign bit (S itself is never negative)
  /// marks interval [i, i + 1] when entry i or i + 1 is marked: a pre-integrated segment with an
  /// end in it is evaluated from the control points (exactSegment), and its emission here is
  /// integrated exactly rather than by the trapezoid rule.
  std::vector<float> prefix;
  /// An entry is marked kExactEntry (in packedRgb and the step table) unless, over every value
  /// it stands for (half an entry each side, and a little for rounding), the optical depth per
  /// reference length -ln(1 - a) and each colour channel stay within this of the entry's own.
  static constexpr double kEntryTolerance = 1.0 / 256;
  int exactEntries = 0;  ///< how many entries are marked
  /// The transfer function and reference length the marked entries are evaluated from
  /// (MarchTf).
  TransferFunction tf;
  double u = 1;
  float binLo = 0.0f, binScale = 1.0f;
  /// Prefix counts over the kBins bins: [i] = how many bins below i have an opacity that can be
  /// above 0 somewhere on them (positiveBefore), or that is above 0 everywhere on them
  /// (fullBefore). A range of bins is then classified with two loads from 1 KB tables that
  /// stay in L1, whatever the range.
  std::array<std::int32_t, kBins + 1> positiveBefore{};
  std::array<std::int32_t, kBins + 1> fullBefore{};
  /// Over [bin lo, bin hi] of kRangeBins coarser bins: sigma's range and each colour channel's
  /// range, for constant sub-volumes: [lo * kRangeBins + hi] x (sigmaMin, sigmaMax, rMin, rMax,
  /// gMin, gMax, bMin, bMax).
  static constexpr int kRangeBins = 128;
  std::vector<float> ranges;
  /// Per brick of the fast renderer's BVH (filled by FastRenderer, empty otherwise, for the
  /// leaves the traversal can march: not classified empty, nor below a node that is): bit
  /// x + 4 y + 16 z set when block (x, y, z) of the leaf (Bvh::blocks) has a corner value where
  /// the opacity can be above 0; kAllBlocks when every block of the leaf has, or the leaf has
  /// no blocks: its spans are not trimmed.
  static constexpr std::uint64_t kAllBlocks = ~std::uint64_t{0};
  std::vector<std::uint64_t> leafOccupancy;
  /// Per node of the same BVH (filled with leafOccupancy): kNodeEmpty when the node provably
  /// contributes nothing (its range's bins all have opacity 0, or every leaf under it has an
  /// empty box), kNodeFull when the opacity is above 0 all over its range (full()), kNodeDense
  /// when the boxes of its leaves hold at least kDenseFraction of its cells (descending would
  /// skip too little to pay for itself: the node is marched whole, which adds only samples of
  /// opacity 0, so the image is the same). Filled for the nodes the traversal can reach: those
  /// with no ancestor classified empty.
  static constexpr std::uint8_t kNodeEmpty = 1, kNodeFull = 2, kNodeDense = 4;
  static constexpr double kDenseFraction = 0.9;
  std::vector<std::uint8_t> nodeClass;
  /// Per node (filled with nodeClass, for the nodes traversal can reach), in the volume's
  /// cells: for a leaf the box of cells its slabs and blocks with opacity 0 do not rule out, for
  /// an inner node the box of its leaves' boxes. Traversal marches a leaf or a dense node over
  /// it alone (in a dense node at the surface of the head in the MRI, the cells its rays enter
  /// by first are often those cut).
  std::vector<NodeBox> nodeBox;
  /// Per node (filled with nodeClass): the cells inside its leaves' boxes; and the bins' bits
  /// (binBits) nodeClass was classified with, empty before the first classification:
  /// reclassifyNodes re-examines only the nodes a change of bits can reach.
  std::vector<double> nodeCells;
  std::vector<std::uint8_t> classifiedBins;
  double buildMs = 0.0;

  /// True when the transfer function's opacity is 0 everywhere on [vmin, vmax] (conservative:
  /// false whenever in doubt).
  bool empty(float vmin, float vmax) const { return emptyBins(bin(vmin, kBins), bin(vmax, kBins)); }
  /// The same over bins [lo, hi] of kBins.
  bool emptyBins(int lo, int hi) const {
    return positiveBefore[std::size_t(hi) + 1] == positiveBefore[std::size_t(lo)];
  }

  /// A node is a constant sub-volume (Knoll et al. Section 5.2) when over its value range the
  /// transfer function varies so little that one closed-form segment of length at most
  /// `maxLength` differs from any sampling of it by at most deltaP in opacity (half the sigma
  /// spread times the length) and deltaP in colour. Gives the midpoint sigma and colour.
  bool constant(float vmin, float vmax, float maxLength, float deltaP, float* sigma,
                float rgb[3]) const {
    if (!(deltaP > 0)) return false;
    const float* r = &ranges[binPair(vmin, vmax, kRangeBins) * 8];
    if (0.5f * (r[1] - r[0]) * maxLength > deltaP) return false;
    for (int c = 0; c < 3; ++c)
      if (0.5f * (r[3 + 2 * c] - r[2 + 2 * c]) > deltaP) return false;
    *sigma = 0.5f * (r[0] + r[1]);
    for (int c = 0; c < 3; ++c) rgb[c] = 0.5f * (r[2 + 2 * c] + r[3 + 2 * c]);
    return true;
  }

  /// True when the opacity is above 0 everywhere on [vmin, vmax] (conservative: false when in
  /// doubt): nothing inside such a node can be skipped, so it is marched as one leaf.
  bool full(float vmin, float vmax) const {
    const int lo = bin(vmin, kBins), hi = bin(vmax, kBins);
    return fullBefore[std::size_t(hi) + 1] - fullBefore[std::size_t(lo)] == hi - lo + 1;
  }

  /// The bin holding v, of `bins` bins over the volume's range (a bin's closed interval holds
  /// its edges, so ranges round outward).
  int bin(float v, int bins) const {
    const int i = static_cast<int>((v - binLo) * (binScale * (float(bins) / float(kBins))));
    return i < 0 ? 0 : (i >= bins ? bins - 1 : i);
  }

  /// Index [lo * bins + hi] of the bins holding vmin and vmax, for tables of `bins` x `bins`.
  std::size_t binPair(float vmin, float vmax, int bins) const {
    return static_cast<std::size_t>(bin(vmin, bins)) * bins +
           static_cast<std::size_t>(bin(vmax, bins));
  }
};

/// Per entry, the opacity of one full step dt, alpha = -expm1(-sigma dt), beside the packed
/// colour: the kernels look both up with one load instead of evaluating an exponential for
/// every sample but the shortened last one.
std::vector<MarchStep> stepTable(const TfTables& t, double dt);

/// Builds the tables for values in [volumeMin, volumeMax] and reference length u. With
/// entries = 0 the count adapts to the transfer function: at least 4096, and 8 entries across
/// its narrowest feature (the closest two distinct points), up to 16384.
TfTables buildTfTables(const TransferFunction& tf, double u, double volumeMin, double volumeMax,
                       int entries = 0);
/// The same, reusing `t`'s storage (no fresh pages for an interactive edit).
void rebuildTfTables(TfTables& t, const TransferFunction& tf, double u, double volumeMin,
                     double volumeMax, int entries = 0);

}  // namespace voxplore
