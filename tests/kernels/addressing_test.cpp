// The SIMD kernels address volumes of any size: a small field laid out with huge row and slice
// strides in a sparse memory mapping (untouched pages cost nothing), so that its voxels lie at
// indices and byte offsets beyond 2^31 and 2^32. Every kernel that reads voxels (the march lit
// and unlit, pre-integrated, with kept corners; the projections; the isosurface search and its
// bisection) on every instruction set compiled in gives there the bits it gives on the same
// field packed, and agrees with the scalar twin as it does on small volumes.
#include <gtest/gtest.h>
#include <sys/mman.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <glm/geometric.hpp>
#include <random>
#include <string>
#include <vector>

#include "kernel_test_util.h"
#include "kernels/dispatch.h"
#include "kernels/march.h"
#include "procedural/procedural.h"
#include "render/kernel_binding.h"
#include "render/tf_tables.h"

namespace voxplore {
namespace {

using test::expectSameRaysBitForBit;
using test::expectSimdMatchesScalar;

/// An anonymous private mapping reserved without backing: pages read as zero until written.
class SparseMapping {
 public:
  explicit SparseMapping(std::size_t bytes) : bytes_(bytes) {
    void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    data_ = p == MAP_FAILED ? nullptr : static_cast<std::uint8_t*>(p);
  }
  ~SparseMapping() {
    if (data_) munmap(data_, bytes_);
  }
  SparseMapping(const SparseMapping&) = delete;
  SparseMapping& operator=(const SparseMapping&) = delete;
  std::uint8_t* data() const { return data_; }

 private:
  std::size_t bytes_;
  std::uint8_t* data_ = nullptr;
};

/// A field's voxels copied into a mapping at row stride sy and slice stride sz (in voxels).
struct StridedCopy {
  StridedCopy(const Volume& v, std::int64_t sy, std::int64_t sz) {
    const std::int64_t size = std::int64_t(voxelSize(v.type()));
    const std::int64_t last = (v.dims()[0] - 1) + (v.dims()[1] - 1) * sy + (v.dims()[2] - 1) * sz;
    lastByte = (last + 1) * size;
    map = std::make_unique<SparseMapping>(std::size_t(lastByte + Volume::kPaddingBytes));
    if (!map->data()) return;
    view = marchVolumeOf(v);
    view.data = map->data();
    view.stride[1] = sy;
    view.stride[2] = sz;
    const std::int64_t row = v.dims()[0] * size;
    for (std::int64_t z = 0; z < v.dims()[2]; ++z)
      for (std::int64_t y = 0; y < v.dims()[1]; ++y)
        std::memcpy(map->data() + (y * sy + z * sz) * size,
                    v.data() + (y * v.dims()[0] + z * v.dims()[0] * v.dims()[1]) * size,
                    std::size_t(row));
  }
  std::unique_ptr<SparseMapping> map;
  MarchVolume view;
  std::int64_t lastByte = 0;
};

/// Random rays through the field, each with a job of up to 39 samples; `flat`, rays that stay
/// within a few slices of z = 6, as a packet's rays are near each other.
struct RandomRays {
  RandomRays(const Volume& v, unsigned seed, bool flat) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0, 1);
    for (int r = 0; r < kPacketRays; ++r) {
      const glm::vec3 d = glm::normalize(
          glm::vec3(u01(rng) - 0.5f, u01(rng) - 0.5f, (u01(rng) - 0.5f) * (flat ? 0.05f : 1.0f)));
      for (int a = 0; a < 3; ++a) {
        rays.o[a][r] = a == 2 && flat ? 6 + u01(rng) : u01(rng) * float(v.dims()[a] - 1);
        rays.dir[a][r] = d[a];
        rays.w[a][r] = d[a];
      }
      rays.len[r] = 16.2f;  // (past every job's last sample, tau at most 16)
      rays.jitter[r] = u01(rng);
      jobs[r] = {r, int(u01(rng) * 3), 4 + int(u01(rng) * 36)};
      reduced.vmax[r] = -INFINITY;
      reduced.vmin[r] = INFINITY;
      reduced.crossing[r] = -1;
    }
  }
  MarchRays rays{};
  ProjectRays reduced{};
  MarchJob jobs[kPacketRays];
};

void expectSameReductions(const ProjectRays& a, const ProjectRays& b, const std::string& what) {
  for (int r = 0; r < kPacketRays; ++r) {
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.vmax[r]), std::bit_cast<std::uint32_t>(b.vmax[r]))
        << what << " ray " << r;
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.vmin[r]), std::bit_cast<std::uint32_t>(b.vmin[r]))
        << what << " ray " << r;
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.vsum[r]), std::bit_cast<std::uint32_t>(b.vsum[r]))
        << what << " ray " << r;
    EXPECT_EQ(a.vcount[r], b.vcount[r]) << what << " ray " << r;
    EXPECT_EQ(a.crossing[r], b.crossing[r]) << what << " ray " << r;
  }
}

/// The march kernel on `view` and on the packed field `packed` (same parameters otherwise),
/// for every target: the same bits; and against the scalar twin on the view.
void expectMarchAddressesTheView(MarchParams p, const MarchVolume& packed, const MarchVolume& view,
                                 const RandomRays& in, const std::string& what) {
  // Marches the packet's rays with `fn` on `vol` into `out`; returns the samples taken.
  const auto march = [&](MarchFn fn, const MarchVolume& vol, MarchRays& out) {
    std::uint64_t n = 0;
    p.vol = vol;
    fn(p, out, in.jobs, kPacketRays, &n);
    return n;
  };
  MarchRays scalarPacked = in.rays, scalarView = in.rays;
  EXPECT_EQ(march(&marchScalar, packed, scalarPacked), march(&marchScalar, view, scalarView))
      << what;
  expectSameRaysBitForBit(scalarPacked, scalarView, kPacketRays, "scalar " + what);
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    MarchRays a = in.rays, b = in.rays;
    const std::uint64_t na = march(marchSimd(), packed, a), nb = march(marchSimd(), view, b);
    EXPECT_EQ(na, nb) << simdTargetName() << " " << what;
    expectSameRaysBitForBit(a, b, kPacketRays, simdTargetName() + " " + what);
  }
  forceSimdTarget(0);
  p.vol = view;
  expectSimdMatchesScalar(p, in.rays, in.jobs, what);
}

/// The projection and isosurface search kernels (`fn`, with `scalar` its twin) likewise.
void expectReductionAddressesTheView(MarchParams p, const MarchVolume& packed,
                                     const MarchVolume& view, const RandomRays& in, ProjectFn fn,
                                     ProjectFn scalar, float tol, const std::string& what) {
  // Reduces the packet's rays with `kernel` on `vol` into `out`; returns the samples taken.
  const auto reduce = [&](ProjectFn kernel, const MarchVolume& vol, ProjectRays& out) {
    std::uint64_t n = 0;
    p.vol = vol;
    kernel(p, in.rays, out, in.jobs, kPacketRays, &n);
    return n;
  };
  ProjectRays scalarPacked = in.reduced, scalarView = in.reduced;
  const std::uint64_t n0 = reduce(scalar, packed, scalarPacked);
  const std::uint64_t n1 = reduce(scalar, view, scalarView);
  EXPECT_EQ(n0, n1) << what;
  expectSameReductions(scalarPacked, scalarView, "scalar " + what);
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    ProjectRays a = in.reduced, b = in.reduced;
    const std::uint64_t na = reduce(fn, packed, a), nb = reduce(fn, view, b);
    const std::string at = simdTargetName() + " " + what;
    EXPECT_EQ(na, nb) << at;
    EXPECT_EQ(nb, n1) << at;
    expectSameReductions(a, b, at);
    for (int r = 0; r < kPacketRays; ++r) {
      EXPECT_EQ(b.vcount[r], scalarView.vcount[r]) << at << " ray " << r;
      EXPECT_EQ(b.crossing[r], scalarView.crossing[r]) << at << " ray " << r;
      if (b.vcount[r] == 0) continue;
      EXPECT_NEAR(b.vmax[r], scalarView.vmax[r], tol) << at << " ray " << r;
      EXPECT_NEAR(b.vmin[r], scalarView.vmin[r], tol) << at << " ray " << r;
    }
  }
  forceSimdTarget(0);
}

/// The isosurface bisection on brackets along the rays, on the view and packed: the same bits.
void expectRefineAddressesTheView(MarchParams p, const MarchVolume& packed, const MarchVolume& view,
                                  const RandomRays& in, const std::string& what) {
  IsoBrackets start;
  start.count = 37;  // (not a multiple of any lane count)
  for (int i = 0; i < start.count; ++i) {
    for (int a = 0; a < 3; ++a) {
      start.o[a][i] = in.rays.o[a][i];
      start.d[a][i] = in.rays.dir[a][i];
    }
    start.lo[i] = 0.25f * float(i % 5);
    start.hi[i] = start.lo[i] + 3.0f;
    start.before[i] = i % 2;
  }
  auto run = [&](IsoRefineFn fn, const MarchVolume& v) {
    IsoBrackets b = start;
    p.vol = v;
    fn(p, b, 1e-3f);
    return b;
  };
  auto same = [&](const IsoBrackets& a, const IsoBrackets& b, const std::string& at) {
    for (int i = 0; i < start.count; ++i) {
      EXPECT_EQ(std::bit_cast<std::uint32_t>(a.hit[i]), std::bit_cast<std::uint32_t>(b.hit[i]))
          << at << " bracket " << i;
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(std::bit_cast<std::uint32_t>(a.g[c][i]), std::bit_cast<std::uint32_t>(b.g[c][i]))
            << at << " bracket " << i;
    }
  };
  same(run(isoRefineScalar, packed), run(isoRefineScalar, view), "scalar " + what);
  for (std::int64_t target : simdTargets()) {
    forceSimdTarget(target);
    same(run(isoRefineSimd(), packed), run(isoRefineSimd(), view), simdTargetName() + " " + what);
  }
  forceSimdTarget(0);
}

/// Every kernel on the field laid out with strides (sy, sz): the largest voxel index, and for
/// every type the largest byte offset, beyond `beyond`.
void expectEveryKernelAddresses(std::int64_t sy, std::int64_t sz, std::int64_t beyond) {
  for (VoxelType type :
       {VoxelType::UInt8, VoxelType::Int16, VoxelType::UInt16, VoxelType::Float32}) {
    const Volume v = generateVolume(ProceduralKind::Turbulence, {24, 12, 16}, type, 3);
    const StridedCopy copy(v, sy, sz);
    ASSERT_NE(copy.map->data(), nullptr) << "a sparse mapping of " << copy.lastByte << " bytes";
    ASSERT_GT(copy.lastByte / std::int64_t(voxelSize(type)), beyond);
    const MarchVolume packed = marchVolumeOf(v);
    const std::string base = std::string(voxelTypeName(type)) + " strides " + std::to_string(sy) +
                             ", " + std::to_string(sz);
    TransferFunction tf = preset("viridis", v.minValue(), v.maxValue());
    const TfTables tables = buildTfTables(tf, 1.0, v.minValue(), v.maxValue());
    const std::vector<MarchStep> step = stepTable(tables, 0.4);
    for (bool flat : {false, true}) {
      const RandomRays in(v, 17, flat);
      const std::string name = base + (flat ? " flat rays" : " rays anywhere");
      for (bool pre : {false, true})
        for (int lighting : {0, 2}) {
          MarchParams p;
          p.vol = packed;
          bindTables(p, tables, step, v);
          p.dt = 0.4f;
          p.termination = 1.0f - 1.0f / 512;
          p.preIntegration = pre;
          p.lighting = static_cast<LightingMode>(lighting);
          for (bool reuse : {false, true}) {
            p.tuning.reuseCorners = reuse;
            expectMarchAddressesTheView(p, packed, copy.view, in,
                                        name + " pre " + std::to_string(pre) + " light " +
                                            std::to_string(lighting) + " reuse " +
                                            std::to_string(reuse));
          }
        }
      MarchParams p;
      p.vol = packed;
      p.dt = 0.4f;
      const float tol = 1e-4f * float(v.maxValue() - v.minValue());
      expectReductionAddressesTheView(p, packed, copy.view, in, projectSimd(), projectScalar, tol,
                                      name + " projection");
      p.isoValue = float(v.minValue() + 0.5037 * (v.maxValue() - v.minValue()));
      expectReductionAddressesTheView(p, packed, copy.view, in, isoSimd(), isoScalar, tol,
                                      name + " isosurface");
      expectRefineAddressesTheView(p, packed, copy.view, in, name + " bisection");
    }
  }
}

TEST(KernelAddressing, VoxelsPastTwoToTheThirtyOneAreReadByEveryKernelOnEveryTarget) {
  // The largest index about 3.2 * 10^9: 32-bit offsets from the volume's middle.
  expectEveryKernelAddresses(17000003, 12 * std::int64_t{17000003}, std::int64_t{1} << 31);
}

TEST(KernelAddressing, VoxelsPastTwoToTheThirtyTwoAreReadByEveryKernelOnEveryTarget) {
  // The largest index about 4.8 * 10^9: past what 32-bit offsets reach from any one voxel, but
  // the flat rays' lanes lie within 2^31 of their lowest slice.
  expectEveryKernelAddresses(25000009, 12 * std::int64_t{25000009}, std::int64_t{1} << 32);
}

}  // namespace
}  // namespace voxplore
