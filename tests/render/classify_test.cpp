// The per-TF node classification: constant sub-volumes within their bound, and cells outside
// leaf boxes and blocks that never contribute, under random transfer functions.
#include "render/classify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "procedural/procedural.h"
#include "render/fast_renderer.h"
#include "render/reference_renderer.h"
#include "render_test_util.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::expectClose;

TEST(ConstantSubVolumes, PlateausAreIntegratedInClosedFormWithinTheirBound) {
  const Volume v = generateVolume(ProceduralKind::Shells, {48, 48, 48}, VoxelType::Float32);
  FrameParams f;
  f.width = f.height = 40;
  f.camera = fitCamera(v.boxMin(), v.boxMax(), 25, 30, 1.0);
  f.lighting.mode = LightingMode::Off;
  FastRenderer fast(v, 4);
  // A plateau TF (constant almost everywhere) and one that mixes plateaus with ramps.
  const std::vector<std::vector<OpacityPoint>> opacities = {
      {{0.0, 0.2}, {1.0, 0.2}},
      {{0.0, 0.05}, {0.5, 0.05}, {0.8, 0.5}, {1.0, 0.5}},
  };
  for (const auto& op : opacities) {
    f.tf.opacity = op;
    f.tf.color = {{0.0, {0.8, 0.5, 0.2}}, {0.5, {0.8, 0.5, 0.2}}, {1.0, {0.2, 0.5, 0.9}}};
    const Image ref = renderReference(v, f);
    FastStats st;
    const Image img = fast.render(f, &st);
    EXPECT_GT(st.segmentsConstant, 0u);
    expectClose(img, ref, 1.0 / 255, "constant sub-volumes");
    // Off, the same frame marches everything and agrees as well.
    FrameParams g = f;
    g.sampling.deltaP = 0;
    FastStats off;
    expectClose(fast.render(g, &off), ref, 1.0 / 255, "deltaP 0");
    EXPECT_EQ(off.segmentsConstant, 0u);
    EXPECT_GT(off.samples, st.samples);
  }
  // Lighting needs per-sample gradients: no closed form then.
  f.lighting.mode = LightingMode::Phong;
  FastStats lit;
  fast.render(f, &lit);
  EXPECT_EQ(lit.segmentsConstant, 0u);
}

TEST(Classification, ConstantNodesStayWithinDeltaPOfBruteForceSampling) {
  const unsigned seed = 77;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    TransferFunction tf;
    double v = 0;
    for (int i = 0; i < 5; ++i) {
      v += u01(rng) * 60;
      const double a = u01(rng) < 0.5 ? 0.3 : u01(rng);
      tf.opacity.push_back({v, a});
      tf.opacity.push_back({v + u01(rng) * 30, a});  // plateaus
      tf.color.push_back({v, {u01(rng), u01(rng), u01(rng)}});
    }
    const TfTables t = buildTfTables(tf, 1.0, 0, 400);
    const float deltaP = 1.0f / 512, length = 4.0f;
    for (int q = 0; q < 100; ++q) {
      double a = u01(rng) * 400, b = a + u01(rng) * 20;
      float sigma, rgb[3];
      if (!t.constant(float(a), float(b), length, deltaP, &sigma, rgb)) continue;
      ++checked;
      // Any sampling of values in [a, b] over a segment of that length stays within deltaP.
      for (int s = 0; s < 20; ++s) {
        double tau = 0;
        for (int k = 0; k < 16; ++k)
          tau += extinction(tf.opacityAt(a + (b - a) * u01(rng)), 1.0) * (length / 16);
        const double sampled = -std::expm1(-tau), closed = -std::expm1(-double(sigma) * length);
        ASSERT_LE(std::abs(sampled - closed), deltaP * 1.01)
            << "seed " << seed << " trial " << trial;
        const glm::dvec3 c = tf.colorAt(a + (b - a) * u01(rng));
        for (int ch = 0; ch < 3; ++ch)
          ASSERT_LE(std::abs(c[ch] - rgb[ch]), deltaP * 1.01) << "seed " << seed;
      }
    }
  }
  EXPECT_GT(checked, 20) << "too few constant nodes to test";
}

TEST(Classification, CellsOutsideLeafBoxesAndBlocksNeverContributeUnderRandomTransferFunctions) {
  const unsigned seed = 20261214;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  const Volume volumes[] = {
      generateVolume(ProceduralKind::Turbulence, {37, 29, 22}, VoxelType::UInt16, 5),
      generateVolume(ProceduralKind::Shells, {33, 1, 26}, VoxelType::Float32, 3),
      // A radial field: a band of values is a shell, whole subtrees outside it are empty.
      generateVolume(ProceduralKind::Sphere, {41, 36, 30}, VoxelType::UInt8, 1)};
  std::int64_t cut = 0, kept = 0, denseNodes = 0, sparseNodes = 0, unreachedNodes = 0,
               fullNodes = 0, cutByBlocks = 0, shrunkNodes = 0;
  for (const Volume& v : volumes) {
    const double lo = v.minValue(), span = v.maxValue() - v.minValue();
    for (int L : {4, 8, 16}) {
      const Bvh bvh(v, L);
      for (int trial = 0; trial < 25; ++trial) {
        // Opacity 0 outside one or two random bands, some with steps (two points at a value);
        // every fifth a band open to the top, over which whole subtrees are full.
        TransferFunction tf;
        double x = lo + u01(rng) * 0.5 * span;
        if (trial % 5 == 4) {
          tf.opacity.push_back({x, 0.0});
          tf.opacity.push_back({x + 0.05 * span, 0.2 + 0.8 * u01(rng)});
          tf.opacity.push_back({lo + 2 * span, 0.5});
        }
        for (int band = 0; band < (trial % 5 == 4 ? 0 : 1 + trial % 2); ++band) {
          const double width = u01(rng) * 0.3 * span;
          tf.opacity.push_back({x, 0.0});
          tf.opacity.push_back({x + (trial % 3 == 0 ? 0.0 : 0.1 * width), 0.2 + 0.8 * u01(rng)});
          tf.opacity.push_back({x + width, 0.0});
          x += width + u01(rng) * 0.3 * span;
        }
        const TfTables t = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
        // Kept across trials, as the renderer keeps them across edits: what the classification
        // leaves unwritten (below empty nodes) holds the previous transfer function's values.
        static std::vector<CellBox> boxes;
        static std::vector<std::uint64_t> occupancy;
        static std::vector<std::uint8_t> classes;
        static std::vector<NodeBox> nodeBoxes;
        classifyNodes(bvh, t, boxes, occupancy, classes, nodeBoxes);
        ASSERT_EQ(nodeBoxes.size(), bvh.nodes().size());
        ASSERT_EQ(boxes.size(), bvh.leafCount());
        ASSERT_EQ(occupancy.size(), bvh.leafCount());
        ASSERT_EQ(classes.size(), bvh.nodes().size());
        // Cells inside the boxes of the leaves under a node (nodes classified empty have none).
        std::function<double(std::size_t)> boxedCells = [&](std::size_t ni) -> double {
          const BvhNode& n = bvh.nodes()[ni];
          if (classes[ni] & TfTables::kNodeEmpty) return 0.0;
          if (n.child() != 0) return boxedCells(n.child()) + boxedCells(n.child() + 1);
          const CellBox& box = boxes[bvh.brickIndex(n)];
          EXPECT_FALSE(box.empty()) << "a leaf with an empty box is classified empty";
          // The box's cells, or with occupancy bits those of its marked blocks.
          const std::uint64_t bits = occupancy[bvh.brickIndex(n)];
          double c = 0;
          for (int k = 0; k < std::max(1, box.hi[2] - box.lo[2]); ++k)
            for (int j = 0; j < std::max(1, box.hi[1] - box.lo[1]); ++j)
              for (int i = 0; i < std::max(1, box.hi[0] - box.lo[0]); ++i) {
                if (bits != TfTables::kAllBlocks) {
                  const int B = bvh.blockSize();
                  const int bit =
                      (box.lo[0] + i) / B + 4 * ((box.lo[1] + j) / B) + 16 * ((box.lo[2] + k) / B);
                  if (!((bits >> bit) & 1)) continue;
                }
                c += 1;
              }
          EXPECT_EQ(c, markedCells(bvh, n, box, bits));
          return c;
        };
        // The nodes the traversal can reach: those with no ancestor classified empty. The
        // leaves below an empty node are checked cell by cell like leaves classified empty.
        std::vector<char> reachable(bvh.nodes().size(), 0);
        std::function<void(std::size_t)> reach = [&](std::size_t ni) {
          reachable[ni] = 1;
          const BvhNode& n = bvh.nodes()[ni];
          if (!(classes[ni] & TfTables::kNodeEmpty) && n.child() != 0) {
            reach(n.child());
            reach(n.child() + 1);
          }
        };
        reach(0);
        for (std::size_t ni = 0; ni < bvh.nodes().size(); ++ni) {
          const BvhNode& n = bvh.nodes()[ni];
          if (!reachable[ni]) ++unreachedNodes;
          if (!reachable[ni] && n.child() != 0) continue;
          // A leaf out of reach has every cell cut, as one classified empty.
          const bool empty = !reachable[ni] || (classes[ni] & TfTables::kNodeEmpty);
          if (n.child() != 0) {
            // An inner node is empty by its range or because both children are; a node empty
            // by its range is always classified empty.
            if (empty && !t.empty(n.vmin, n.vmax)) {
              ASSERT_TRUE(classes[n.child()] & TfTables::kNodeEmpty);
              ASSERT_TRUE(classes[n.child() + 1] & TfTables::kNodeEmpty);
            }
            if (t.empty(n.vmin, n.vmax)) {
              ASSERT_TRUE(empty) << "node " << ni;
            }
            ASSERT_EQ((classes[ni] & TfTables::kNodeFull) != 0, t.full(n.vmin, n.vmax))
                << "node " << ni;
            fullNodes += t.full(n.vmin, n.vmax);
            // A node's box (over which a dense one is marched) is the box of its leaves'
            // boxes, in the volume's cells.
            if (!empty) {
              NodeBox u = {{1e30f, 1e30f, 1e30f}, {-1e30f, -1e30f, -1e30f}};
              std::function<void(std::size_t)> unite = [&](std::size_t ci) {
                const BvhNode& c = bvh.nodes()[ci];
                if (classes[ci] & TfTables::kNodeEmpty) return;
                if (c.child() != 0) {
                  unite(c.child());
                  unite(c.child() + 1);
                  return;
                }
                const CellBox& box = boxes[bvh.brickIndex(c)];
                for (int a = 0; a < 3; ++a) {
                  u.lo[a] = std::min(u.lo[a], bvh.plane(a, c.lo[a]) + float(box.lo[a]));
                  u.hi[a] = std::max(u.hi[a], bvh.plane(a, c.lo[a]) + float(box.hi[a]));
                }
              };
              unite(ni);
              bool smaller = false;
              for (int a = 0; a < 3; ++a) {
                ASSERT_EQ(nodeBoxes[ni].lo[a], u.lo[a]) << "node " << ni << " axis " << a;
                ASSERT_EQ(nodeBoxes[ni].hi[a], u.hi[a]) << "node " << ni << " axis " << a;
                smaller =
                    smaller || u.lo[a] > bvh.plane(a, n.lo[a]) || u.hi[a] < bvh.plane(a, n.hi[a]);
              }
              shrunkNodes += smaller;
            }
            // Dense (marched whole) exactly when its leaves' boxes hold kDenseFraction of its
            // cells: marching it whole then adds at most a tenth of samples of opacity 0.
            if (!empty) {
              double cells = 1;
              for (int a = 0; a < 3; ++a)
                cells *= std::max(1.0f, bvh.plane(a, n.hi[a]) - bvh.plane(a, n.lo[a]));
              const bool dense = boxedCells(ni) >= TfTables::kDenseFraction * cells;
              ASSERT_EQ((classes[ni] & TfTables::kNodeDense) != 0, dense) << "node " << ni;
              (dense ? denseNodes : sparseNodes) += 1;
            } else {
              ASSERT_FALSE(classes[ni] & TfTables::kNodeDense);
            }
            continue;
          }
          // A leaf classified empty has every cell cut, whatever its box.
          const CellBox box = empty ? CellBox{{255, 0, 0}, {0, 0, 0}} : boxes[bvh.brickIndex(n)];
          std::int64_t c0[3], cells[3];
          for (int a = 0; a < 3; ++a) {
            c0[a] = std::int64_t(bvh.plane(a, n.lo[a]));
            cells[a] = std::max<std::int64_t>(std::int64_t(bvh.plane(a, n.hi[a])) - c0[a], 1);
            if (!box.empty()) {
              ASSERT_LT(box.lo[a], box.hi[a]);
              ASSERT_LE(box.hi[a], cells[a]);
            }
          }
          for (std::int64_t k = 0; k < cells[2]; ++k)
            for (std::int64_t j = 0; j < cells[1]; ++j)
              for (std::int64_t i = 0; i < cells[0]; ++i) {
                const std::int64_t c[3] = {i, j, k};
                bool inside = !box.empty();
                for (int a = 0; a < 3; ++a)
                  inside = inside && c[a] >= box.lo[a] && c[a] < box.hi[a];
                // Inside the box, a cell in a block without its occupancy bit is cut too.
                const std::uint64_t bits = empty ? 0 : occupancy[bvh.brickIndex(n)];
                if (inside && bits != TfTables::kAllBlocks) {
                  const int B = bvh.blockSize();
                  ASSERT_GT(B, 0) << "occupancy bits for a leaf without blocks";
                  inside = (bits >> (i / B + 4 * (j / B) + 16 * (k / B))) & 1;
                  cutByBlocks += !inside;
                }
                if (inside) {
                  ++kept;
                  continue;
                }
                ++cut;
                // Every value of the cut cell's interpolant has opacity 0.
                double vmin = 1e300, vmax = -1e300;
                for (int corner = 0; corner < 8; ++corner) {
                  std::int64_t p[3];
                  for (int a = 0; a < 3; ++a)
                    p[a] = std::min(c0[a] + c[a] + ((corner >> a) & 1), v.dims()[a] - 1);
                  vmin = std::min(vmin, v.at(p[0], p[1], p[2]));
                  vmax = std::max(vmax, v.at(p[0], p[1], p[2]));
                }
                for (int s = 0; s <= 64; ++s)
                  ASSERT_EQ(tf.opacityAt(vmin + (vmax - vmin) * s / 64.0), 0.0)
                      << "seed " << seed << " L " << L << " trial " << trial << " cell "
                      << c0[0] + i << "," << c0[1] + j << "," << c0[2] + k;
              }
        }
      }
    }
  }
  EXPECT_GT(cut, 0) << "no box cut anything: the test proves nothing";
  EXPECT_GT(cutByBlocks, 0) << "no block cut a cell inside a box: the blocks are untested";
  EXPECT_GT(unreachedNodes, 0) << "no node below an empty one: the pruning is untested";
  EXPECT_GT(fullNodes, 0) << "no full node: their shortcut is untested";
  EXPECT_GT(shrunkNodes, 0) << "no node box smaller than its node: the node boxes are untested";
  EXPECT_GT(kept, 0);
  EXPECT_GT(denseNodes, 0);
  EXPECT_GT(sparseNodes, 0);
}

// A transfer function edited step by step, as a drag does: the tables kept across the edits
// and re-examined only where the edit can change them give, at every node the traversal can
// reach, what a whole classification from nothing gives.
TEST(Classification, AnEditKeepsWhatItCannotChangeAndGivesTheWholeClassification) {
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<double> u01(0, 1);
  const Volume volumes[] = {
      generateVolume(ProceduralKind::Turbulence, {45, 38, 33}, VoxelType::UInt16, 7),
      generateVolume(ProceduralKind::Sphere, {41, 36, 30}, VoxelType::UInt8, 1),
      generateVolume(ProceduralKind::Potential, {30, 27, 33}, VoxelType::Float32, 2)};
  int edits = 0;
  for (const Volume& v : volumes) {
    const double lo = v.minValue(), span = v.maxValue() - v.minValue();
    for (int L : {4, 8, 16}) {
      const Bvh bvh(v, L);
      TfTables kept;
      std::vector<CellBox> keptBoxes;
      // A band [a, b] with its peak; each edit moves one of its values, its peak's opacity, or
      // swaps to another band (far edits), as dragging control points does.
      double a = lo + 0.4 * span, b = lo + 0.5 * span, peak = 0.6;
      for (int step = 0; step < 30; ++step) {
        const int kind = int(u01(rng) * 4);
        if (kind == 0) a = std::clamp(a + (u01(rng) - 0.5) * 0.05 * span, lo, b);
        if (kind == 1) b = std::clamp(b + (u01(rng) - 0.5) * 0.05 * span, a, lo + span);
        if (kind == 2) peak = 0.1 + 0.9 * u01(rng);
        if (kind == 3) {
          a = lo + u01(rng) * 0.8 * span;
          b = a + u01(rng) * 0.3 * span;
        }
        TransferFunction tf;
        tf.opacity = {{a, 0.0}, {0.5 * (a + b), peak}, {b, 0.0}};
        if (step % 7 == 6) tf.opacity.push_back({lo + 0.95 * span, 0.3});  // open to the top
        tf.color = {{lo, {0.9, 0.4, 0.1}}, {lo + span, {0.1, 0.5, 0.9}}};
        rebuildTfTables(kept, tf, 1.0, v.minValue(), v.maxValue());
        reclassifyNodes(bvh, kept, keptBoxes);
        const TfTables whole = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
        std::vector<CellBox> boxes;
        std::vector<std::uint64_t> occupancy;
        std::vector<std::uint8_t> classes;
        std::vector<NodeBox> nodeBoxes;
        classifyNodes(bvh, whole, boxes, occupancy, classes, nodeBoxes);
        ++edits;
        std::vector<std::uint32_t> stack{0};
        while (!stack.empty()) {
          const std::uint32_t i = stack.back();
          stack.pop_back();
          const BvhNode& n = bvh.nodes()[i];
          SCOPED_TRACE(testing::Message() << "L " << L << " step " << step << " node " << i);
          ASSERT_EQ(kept.nodeClass[i], classes[i]);
          if (classes[i] & TfTables::kNodeEmpty) continue;
          for (int k = 0; k < 3; ++k) {
            ASSERT_EQ(kept.nodeBox[i].lo[k], nodeBoxes[i].lo[k]);
            ASSERT_EQ(kept.nodeBox[i].hi[k], nodeBoxes[i].hi[k]);
          }
          if (n.child() == 0) {
            ASSERT_EQ(kept.leafOccupancy[bvh.brickIndex(n)], occupancy[bvh.brickIndex(n)]);
            continue;
          }
          stack.push_back(n.child());
          stack.push_back(n.child() + 1);
        }
      }
    }
  }
  EXPECT_EQ(edits, 270);
}

TEST(Classification, NodesCalledEmptyNeverContributeUnderRandomTransferFunctions) {
  const unsigned seed = 20261213;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  // Counted, so that a classification that never says "empty" (trivially safe) fails too.
  int emptyRanges = 0, ranges = 0;
  for (int trial = 0; trial < 200; ++trial) {
    TransferFunction tf;
    const int points = 1 + int(u01(rng) * 6);
    double v = -50 + u01(rng) * 20;
    for (int i = 0; i < points; ++i) {
      v += u01(rng) * 40;
      tf.opacity.push_back({v, u01(rng) < 0.5 ? 0.0 : u01(rng)});
    }
    const TfTables t = buildTfTables(tf, 1.0, -50, 250);
    for (int q = 0; q < 50; ++q) {
      double a = -50 + u01(rng) * 300, b = -50 + u01(rng) * 300;
      if (a > b) std::swap(a, b);
      ++ranges;
      if (!t.empty(float(a), float(b))) continue;
      ++emptyRanges;
      for (int s = 0; s <= 200; ++s) {
        const double x = a + (b - a) * s / 200.0;
        ASSERT_EQ(tf.opacityAt(x), 0.0)
            << "seed " << seed << " trial " << trial << " range " << a << " " << b;
      }
    }
  }
  // Of the random ranges, those inside a stretch of zero opacity are empty: many, not all.
  std::printf("%d of %d ranges classified empty\n", emptyRanges, ranges);
  EXPECT_GT(emptyRanges, ranges / 10) << "seed " << seed;
  EXPECT_LT(emptyRanges, ranges) << "seed " << seed;
}

}  // namespace
}  // namespace voxplore
