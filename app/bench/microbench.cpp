// Google Benchmark micro-benchmarks of the sample-marching kernels: cycles and nanoseconds per
// sample for the scalar twin and each SIMD target, per voxel type, unlit and Phong, coherent
// jobs (64 parallel rays of 48 samples); and the voxel-layout comparison of layout_bench.cpp.
// Run: build/release/voxplore-microbench [--benchmark_filter=layout]
#include <benchmark/benchmark.h>
#include <x86intrin.h>

#include <glm/geometric.hpp>

#include "kernels/dispatch.h"
#include "kernels/march.h"
#include "procedural/procedural.h"
#include "render/fast_renderer.h"
#include "render/tf_tables.h"

namespace voxplore {
namespace layout {
void registerLayoutBenchmarks();  // layout_bench.cpp
}
namespace {

struct Setup {
  Volume volume;
  TfTables tables;
  std::vector<MarchStep> step;
  MarchParams params;
  MarchRays rays{};
  MarchJob jobs[kPacketRays];

  Setup(VoxelType type, int lighting)
      : volume(generateVolume(ProceduralKind::MarschnerLobb, {128, 128, 128}, type)),
        tables(buildTfTables(preset("viridis", volume.minValue(), volume.maxValue()), 1.0,
                             volume.minValue(), volume.maxValue())),
        step(stepTable(tables, 0.5)) {
    MarchParams& p = params;
    p.vol = marchVolumeOf(volume);
    bindTables(p, tables, step, volume);
    p.dt = 0.5f;
    p.termination = 2.0f;  // no early termination: every sample is marched
    p.lighting = static_cast<LightingMode>(lighting);
    // An 8x8 bundle of nearly parallel rays crossing the volume, like one packet.
    for (int r = 0; r < kPacketRays; ++r) {
      const glm::vec3 d =
          glm::normalize(glm::vec3(1.0f, 0.2f + 0.002f * (r % 8), 0.1f + 0.002f * (r / 8)));
      for (int a = 0; a < 3; ++a) {
        rays.dir[a][r] = d[a];
        rays.w[a][r] = d[a];
      }
      rays.o[0][r] = 2;
      rays.o[1][r] = 30 + 0.5f * (r % 8);
      rays.o[2][r] = 40 + 0.5f * (r / 8);
      rays.len[r] = 100;
      jobs[r] = {r, 0, 48};
    }
  }
};

void run(benchmark::State& state, VoxelType type, int lighting, std::int64_t target) {
  Setup s(type, lighting);
  MarchFn fn = &marchScalar;
  if (target != 0) {
    forceSimdTarget(target);
    fn = marchSimd();
  }
  std::uint64_t samples = 0;
  std::uint64_t cycles = 0;
  for (auto _ : state) {
    MarchRays rays = s.rays;
    const std::uint64_t c0 = __rdtsc();
    fn(s.params, rays, s.jobs, kPacketRays, &samples);
    cycles += __rdtsc() - c0;
    benchmark::DoNotOptimize(rays.rgba[0][0]);
  }
  forceSimdTarget(0);
  state.counters["samples/s"] = benchmark::Counter(double(samples), benchmark::Counter::kIsRate);
  state.counters["TSC cycles/sample"] = double(cycles) / double(samples);
}

void registerAll() {
  std::vector<std::pair<std::string, std::int64_t>> targets{{"scalar", 0}};
  for (std::int64_t t : simdTargets()) targets.emplace_back(simdTargetNameOf(t), t);
  for (const auto& [name, t] : targets) {
    for (VoxelType type : {VoxelType::UInt8, VoxelType::UInt16, VoxelType::Float32}) {
      for (int lighting : {0, 2}) {
        const std::string label =
            "march/" + name + "/" + voxelTypeName(type) + (lighting ? "/phong" : "/unlit");
        const std::int64_t target = t;
        benchmark::RegisterBenchmark(
            label.c_str(), [=](benchmark::State& st) { run(st, type, lighting, target); });
      }
    }
  }
}

}  // namespace
}  // namespace voxplore

int main(int argc, char** argv) {
  voxplore::registerAll();
  voxplore::layout::registerLayoutBenchmarks();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
