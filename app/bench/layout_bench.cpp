// Voxel-layout micro-benchmark: trilinear fetches of coherent 8x8 ray packets from a
// 512^3 volume stored three ways, for each SIMD target Highway compiled:
//   linear       x fastest; 8-/16-bit pair gathers fetch voxels x and x+1 in one load
//                (what the fast renderer uses);
//   bricked      8^3 bricks addressed through separable offset tables ox[x] + oy[y] + oz[z]
//                (the paper's Listing 2): six table gathers and eight voxel gathers;
//   bricked+ghost 8^3-cell bricks stored with a one-voxel apron (9^3 voxels) so a cell's eight
//                corners share one brick: three table gathers, then pair gathers as in linear.
// Rays run along x, along z and diagonally, so the cache behaviour of each layout shows.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "layout_bench.cpp"
#include <benchmark/benchmark.h>
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#ifndef VOXPLORE_LAYOUT_BENCH_TYPES
#define VOXPLORE_LAYOUT_BENCH_TYPES
namespace voxplore::layout {

constexpr int kN = 512;                      // voxels per axis
constexpr int kB = 8;                        // cells per brick and axis
constexpr int kNb = (kN - 1 + kB - 1) / kB;  // bricks per axis (cells are kN - 1 per axis)

enum class Layout { Linear, Bricked, BrickedGhost };

/// One volume in all three layouts plus the offset tables, each padded for 32-bit gathers.
struct Volumes {
  std::vector<std::uint8_t> linear, bricked, ghost;
  std::vector<std::int32_t> bx, by, bz;  // bricked: voxel index -> offset
  std::vector<std::int32_t> gx, gy, gz;  // ghost: cell index -> offset of the cell's first corner
  static constexpr std::int32_t kGhostSy = kB + 1, kGhostSz = (kB + 1) * (kB + 1);

  Volumes() {
    const std::size_t n = std::size_t(kN) * kN * kN;
    auto value = [](int x, int y, int z) {
      return std::uint8_t((x * 7 + y * 13 + z * 29 + ((x ^ y ^ z) & 31)) & 0xff);
    };
    linear.resize(n + 64);
    for (int z = 0; z < kN; ++z)
      for (int y = 0; y < kN; ++y)
        for (int x = 0; x < kN; ++x) linear[(std::size_t(z) * kN + y) * kN + x] = value(x, y, z);
    // Bricks of kB^3 voxels (no apron): offsets separable per axis.
    const int nbv = (kN + kB - 1) / kB;
    const std::int32_t brick = kB * kB * kB;
    bx.resize(kN);
    by.resize(kN);
    bz.resize(kN);
    for (int i = 0; i < kN; ++i) {
      bx[i] = (i / kB) * brick + (i % kB);
      by[i] = (i / kB) * brick * nbv + (i % kB) * kB;
      bz[i] = (i / kB) * brick * nbv * nbv + (i % kB) * kB * kB;
    }
    bricked.resize(std::size_t(brick) * nbv * nbv * nbv + 64);
    for (int z = 0; z < kN; ++z)
      for (int y = 0; y < kN; ++y)
        for (int x = 0; x < kN; ++x) bricked[std::size_t(bx[x] + by[y] + bz[z])] = value(x, y, z);
    // Bricks of kB^3 cells stored with their far faces ((kB+1)^3 voxels).
    const std::int32_t gbrick = (kB + 1) * (kB + 1) * (kB + 1);
    gx.resize(kN - 1);
    gy.resize(kN - 1);
    gz.resize(kN - 1);
    for (int i = 0; i < kN - 1; ++i) {
      gx[i] = (i / kB) * gbrick + (i % kB);
      gy[i] = (i / kB) * gbrick * kNb + (i % kB) * kGhostSy;
      gz[i] = (i / kB) * gbrick * kNb * kNb + (i % kB) * kGhostSz;
    }
    ghost.assign(std::size_t(gbrick) * kNb * kNb * kNb + 64, 0);
    for (int cz = 0; cz < kNb; ++cz)
      for (int cy = 0; cy < kNb; ++cy)
        for (int cx = 0; cx < kNb; ++cx)
          for (int lz = 0; lz <= kB; ++lz)
            for (int ly = 0; ly <= kB; ++ly)
              for (int lx = 0; lx <= kB; ++lx) {
                const int x = std::min(cx * kB + lx, kN - 1), y = std::min(cy * kB + ly, kN - 1),
                          z = std::min(cz * kB + lz, kN - 1);
                const std::size_t at = std::size_t(((cz * kNb + cy) * kNb + cx)) * gbrick +
                                       std::size_t((lz * (kB + 1) + ly) * (kB + 1) + lx);
                ghost[at] = value(x, y, z);
              }
  }
};

/// Rays of one packet: origin and direction per ray, in voxel index space.
struct Packet {
  float o[3][64], d[3][64];
};

using FetchFn = float (*)(const Volumes&, Layout, const Packet&, int samples);

}  // namespace voxplore::layout
#endif

HWY_BEFORE_NAMESPACE();
namespace voxplore::layout {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

/// Marches every ray of the packet `samples` steps of half a voxel, trilinearly interpolating
/// each sample; returns the sum so nothing is optimised away.
float MarchPacket(const Volumes& v, Layout layout, const Packet& p, int samples) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  using VF = hn::Vec<decltype(df)>;
  using VI = hn::Vec<decltype(di)>;
  const std::size_t lanes = hn::Lanes(df);
  VF sum = hn::Zero(df);
  const VF maxCell = hn::Set(df, float(kN - 2));
  const auto* lin = reinterpret_cast<const std::int32_t*>(v.linear.data());
  const auto* gh = reinterpret_cast<const std::int32_t*>(v.ghost.data());
  const auto* br = reinterpret_cast<const std::int32_t*>(v.bricked.data());
  const VI mask = hn::Set(di, 0xff);
  for (std::size_t r0 = 0; r0 < 64; r0 += lanes) {
    VF o[3], d[3];
    for (int a = 0; a < 3; ++a) {
      o[a] = hn::LoadU(df, p.o[a] + r0);
      d[a] = hn::LoadU(df, p.d[a] + r0);
    }
    for (int k = 0; k < samples; ++k) {
      const VF t = hn::Set(df, 0.5f * float(k));
      VF f[3];
      VI c[3];
      for (int a = 0; a < 3; ++a) {
        const VF x = hn::MulAdd(d[a], t, o[a]);
        const VF cell = hn::Min(hn::Max(hn::Floor(x), hn::Zero(df)), maxCell);
        f[a] = hn::Sub(x, cell);
        c[a] = hn::ConvertTo(di, cell);
      }
      VF corner[8];
      if (layout == Layout::Bricked) {
        const VI one = hn::Set(di, 1);
        const VI ox[2] = {hn::GatherIndex(di, v.bx.data(), c[0]),
                          hn::GatherIndex(di, v.bx.data(), hn::Add(c[0], one))};
        const VI oy[2] = {hn::GatherIndex(di, v.by.data(), c[1]),
                          hn::GatherIndex(di, v.by.data(), hn::Add(c[1], one))};
        const VI oz[2] = {hn::GatherIndex(di, v.bz.data(), c[2]),
                          hn::GatherIndex(di, v.bz.data(), hn::Add(c[2], one))};
        for (int i = 0; i < 8; ++i) {
          const VI at = hn::Add(hn::Add(ox[i & 1], oy[(i >> 1) & 1]), oz[i >> 2]);
          corner[i] = hn::ConvertTo(df, hn::And(hn::GatherOffset(di, br, at), mask));
        }
      } else {
        VI base, sy, sz;
        const std::int32_t* data;
        if (layout == Layout::Linear) {
          base = hn::Add(hn::Add(c[0], hn::Mul(c[1], hn::Set(di, kN))),
                         hn::Mul(c[2], hn::Set(di, kN * kN)));
          sy = hn::Set(di, kN);
          sz = hn::Set(di, kN * kN);
          data = lin;
        } else {
          base = hn::Add(hn::Add(hn::GatherIndex(di, v.gx.data(), c[0]),
                                 hn::GatherIndex(di, v.gy.data(), c[1])),
                         hn::GatherIndex(di, v.gz.data(), c[2]));
          sy = hn::Set(di, Volumes::kGhostSy);
          sz = hn::Set(di, Volumes::kGhostSz);
          data = gh;
        }
        const VI rows[4] = {base, hn::Add(base, sy), hn::Add(base, sz),
                            hn::Add(hn::Add(base, sy), sz)};
        for (int r = 0; r < 4; ++r) {
          const VI pair = hn::GatherOffset(di, data, rows[r]);
          corner[2 * r] = hn::ConvertTo(df, hn::And(pair, mask));
          corner[2 * r + 1] = hn::ConvertTo(df, hn::And(hn::ShiftRight<8>(pair), mask));
        }
      }
      const VF c00 = hn::MulAdd(f[0], hn::Sub(corner[1], corner[0]), corner[0]);
      const VF c10 = hn::MulAdd(f[0], hn::Sub(corner[3], corner[2]), corner[2]);
      const VF c01 = hn::MulAdd(f[0], hn::Sub(corner[5], corner[4]), corner[4]);
      const VF c11 = hn::MulAdd(f[0], hn::Sub(corner[7], corner[6]), corner[6]);
      const VF c0 = hn::MulAdd(f[1], hn::Sub(c10, c00), c00);
      const VF c1 = hn::MulAdd(f[1], hn::Sub(c11, c01), c01);
      sum = hn::Add(sum, hn::MulAdd(f[2], hn::Sub(c1, c0), c0));
    }
  }
  return hn::GetLane(hn::SumOfLanes(df, sum));
}

}  // namespace HWY_NAMESPACE
}  // namespace voxplore::layout
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace voxplore::layout {
HWY_EXPORT(MarchPacket);

namespace {

constexpr int kSamples = 256;

const Volumes& volumes() {
  static const Volumes v;
  return v;
}

/// 64 packets spread over the volume, each 8x8 rays half a voxel apart, all along `dir`.
std::vector<Packet> packets(const float dir[3]) {
  std::vector<Packet> out(64);
  for (int i = 0; i < 64; ++i) {
    // A start inside the volume from which kSamples half-voxel steps stay inside.
    const float span = float(kN - 2) - 0.5f * kSamples - 8.0f;
    const float s[3] = {1.0f + span * float((i * 37) % 64) / 64.0f,
                        1.0f + span * float((i * 11) % 64) / 64.0f,
                        1.0f + span * float((i * 23) % 64) / 64.0f};
    for (int r = 0; r < 64; ++r) {
      for (int a = 0; a < 3; ++a) out[i].d[a][r] = dir[a];
      out[i].o[0][r] = s[0] + (dir[0] > 0.9f ? 0.0f : 0.5f * float(r % 8));
      out[i].o[1][r] = s[1] + 0.5f * float(dir[0] > 0.9f ? r % 8 : r / 8);
      out[i].o[2][r] = s[2] + (dir[2] > 0.9f ? 0.0f : 0.5f * float(r / 8));
    }
  }
  return out;
}

void run(benchmark::State& state, Layout layout, int direction, std::int64_t target) {
  static const float kDirs[3][3] = {{1, 0, 0}, {0, 0, 1}, {0.57735f, 0.57735f, 0.57735f}};
  const Volumes& v = volumes();
  const std::vector<Packet> ps = packets(kDirs[direction]);
  hwy::SetSupportedTargetsForTest(target);
  std::size_t i = 0;
  std::uint64_t samples = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        HWY_DYNAMIC_DISPATCH(MarchPacket)(v, layout, ps[i++ % ps.size()], kSamples));
    samples += 64 * kSamples;
  }
  hwy::SetSupportedTargetsForTest(0);
  state.counters["samples/s"] = benchmark::Counter(double(samples), benchmark::Counter::kIsRate);
}

}  // namespace

void registerLayoutBenchmarks() {
  const char* layouts[] = {"linear", "bricked", "bricked+ghost"};
  const char* dirs[] = {"along-x", "along-z", "diagonal"};
  for (std::int64_t t : hwy::SupportedAndGeneratedTargets()) {
    if (t == HWY_EMU128 || t == HWY_SCALAR) continue;
    for (int l = 0; l < 3; ++l)
      for (int d = 0; d < 3; ++d) {
        const std::string label =
            std::string("layout/") + hwy::TargetName(t) + "/uint8/" + layouts[l] + "/" + dirs[d];
        benchmark::RegisterBenchmark(label.c_str(),
                                     [=](benchmark::State& st) { run(st, Layout(l), d, t); });
      }
  }
}

}  // namespace voxplore::layout
#endif  // HWY_ONCE
