#include "bench.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_args.h"
#include "core/error.h"
#include "core/timing.h"
#include "io/file_util.h"
#include "io/volume_io.h"
#include "kernels/march.h"
#include "procedural/procedural.h"
#include "progress_bar.h"
#include "render/fast_renderer.h"
#include "render/quality.h"
#include "render/reference_renderer.h"

namespace voxplore::cli {

namespace {

const char* kBenchHelp =
    "Usage: voxplore bench [--scene NAMES] [--size 512,1024] [--views N] [--threads N]\n"
    "                      [--data DIR] [--no-paper] [--no-accuracy] [--json F] [--csv F]\n"
    "\n"
    "Benchmarks the fast renderer on standard scenes and prints markdown tables:\n"
    "  per scene   median and min ms per frame over N orbit views, M samples/s per core,\n"
    "              empty-space skip ratio, BVH build time and size, TF-table rebuild time;\n"
    "  paper       reference renderer, SIMD without BVH, SIMD with BVH, per instruction set;\n"
    "  accuracy    ms against RMSE / PSNR / max error versus the converged reference\n"
    "              (reference renderer at step 1/32) for steps 2 ... 0.125 and each preset.\n"
    "Scenes: mri (the Colin27 MRI of DIR or ../shared/data), marschner-lobb-256,\n"
    "potential-256, turbulence-256, turbulence-512, mixing-layer-1024 (default: mri when\n"
    "found, marschner-lobb-256, potential-256, turbulence-256).\n"
    "  --csv F   write the accuracy rows as CSV;  --json F   write every figure as JSON\n";

struct SceneDef {
  std::string name;
  std::unique_ptr<Volume> volume;
  TransferFunction tf;
  double loadMs = 0;
};

std::optional<std::string> findMri(const std::string& dataDir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (!dataDir.empty()) candidates.push_back(fs::path(dataDir) / "ch2better.nii.gz");
  for (fs::path p = fs::current_path(); !p.empty(); p = p.parent_path()) {
    candidates.push_back(p / "shared/data/ch2better.nii.gz");
    candidates.push_back(p / "../shared/data/ch2better.nii.gz");
    if (p == p.parent_path()) break;
  }
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c).string();
  }
  return std::nullopt;
}

SceneDef makeScene(const std::string& name, const std::string& dataDir) {
  SceneDef s;
  s.name = name;
  const auto t = Clock::now();
  auto procedural = [&](ProceduralKind kind, std::int64_t n) {
    s.volume = std::make_unique<Volume>(generateVolume(kind, {n, n, n}, VoxelType::UInt8));
  };
  if (name == "mri") {
    const auto path = findMri(dataDir);
    if (!path) fail("bench: scene mri needs ch2better.nii.gz (give --data DIR)");
    s.volume = std::make_unique<Volume>(loadVolume(*path));
    s.tf = preset("mri-brain", s.volume->minValue(), s.volume->maxValue());
  } else if (name == "marschner-lobb-256") {
    procedural(ProceduralKind::MarschnerLobb, 256);
    s.tf = preset("viridis", s.volume->minValue(), s.volume->maxValue());
  } else if (name == "potential-256") {
    procedural(ProceduralKind::Potential, 256);
    s.tf = potentialTransferFunction(s.volume->minValue(), s.volume->maxValue());
  } else if (name == "turbulence-256" || name == "turbulence-512") {
    procedural(ProceduralKind::Turbulence, name == "turbulence-256" ? 256 : 512);
    s.tf = preset("cool-warm", s.volume->minValue(), s.volume->maxValue());
  } else if (name == "mixing-layer-1024") {
    procedural(ProceduralKind::MixingLayer, 1024);
    s.tf = preset("cool-warm", s.volume->minValue(), s.volume->maxValue());
  } else {
    fail("bench: unknown scene '", name, "'");
  }
  s.loadMs = msSince(t);
  return s;
}

FrameParams frameFor(const SceneDef& s, int size, int view, int views, LightingMode lighting) {
  FrameParams f;
  f.width = f.height = size;
  f.tf = s.tf;
  const double az = 360.0 * view / std::max(views, 1);
  f.camera = fitCamera(s.volume->boxMin(), s.volume->boxMax(), az, 20, 1.0);
  f.lighting.mode = lighting;
  return f;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

std::string fmt(double v, int digits = 1) {
  return format(std::fixed, std::setprecision(digits), v);
}

}  // namespace

int cmdBench(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (std::find(argv.begin(), argv.end(), "--help") != argv.end()) {
    out << kBenchHelp;
    return 0;
  }
  Args args(argv, "bench",
            {"--scene", "--size", "--views", "--threads", "--data", "--json", "--csv"},
            {"--no-paper", "--no-accuracy"});
  if (!args.positional().empty())
    fail("voxplore bench: takes no positional arguments (see voxplore bench --help)");
  std::vector<std::string> scenes;
  if (args.has("--scene")) {
    std::stringstream ss(args.get("--scene"));
    for (std::string n; std::getline(ss, n, ',');) scenes.push_back(n);
  } else {
    if (findMri(args.get("--data"))) scenes.push_back("mri");
    for (const char* n : {"marschner-lobb-256", "potential-256", "turbulence-256"})
      scenes.emplace_back(n);
  }
  std::vector<int> sizes;
  for (double s : parseNumbers(args.get("--size", "512"), "--size", 1, 4)) {
    if (s < 16 || s > 8192 || s != std::floor(s))
      fail("--size entries must be whole numbers from 16 to 8192");
    sizes.push_back(int(s));
  }
  const int views = args.integer("--views", 8, 1, 360);
  const int threads = args.integer("--threads", 0, 0, 1024);
  const int cores = threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
  nlohmann::json report;
  report["threads"] = cores;
  report["simd"] = simdTargetName();
  std::ofstream csv;
  if (args.has("--csv")) {
    csv.open(args.get("--csv"));
    if (!csv) fail(baseName(args.get("--csv")), ": cannot write");
    csv << "scene,setting,value,ms,rmse,psnr,max_abs\n";
  }

  out << "# voxplore bench\n\n" << cores << " threads, SIMD " << simdTargetName() << "\n";
  for (const std::string& name : scenes) {
    err << "bench: preparing " << name << "\n";
    SceneDef s = makeScene(name, args.get("--data"));
    const Volume& v = *s.volume;
    FastRenderer fast(v, 8);
    // The first frame builds the TF tables; their time is the renderer's own figure.
    FastStats first;
    {
      FrameParams f = frameFor(s, 64, 0, views, LightingMode::Off);
      f.threads = threads;
      fast.render(f, &first);
    }
    nlohmann::json js;
    js["dims"] = {v.dims()[0], v.dims()[1], v.dims()[2]};
    js["volume_bytes"] = v.bytes();
    js["load_ms"] = s.loadMs;
    js["bvh_build_ms"] = fast.bvh().buildMs();
    js["bvh_bytes"] = fast.bvh().bytes();
    js["tf_tables_ms"] = first.tablesMs;
    out << "\n## " << name << " (" << v.dims()[0] << "x" << v.dims()[1] << "x" << v.dims()[2] << " "
        << voxelTypeName(v.type()) << ")\n\n"
        << "BVH (L=8): built in " << fmt(fast.bvh().buildMs()) << " ms, "
        << fmt(fast.bvh().bytes() / 1048576.0, 2) << " MiB ("
        << fmt(100.0 * double(fast.bvh().bytes()) / double(v.bytes()), 1) << "% of the volume); "
        << "TF tables built in " << fmt(first.tablesMs, 2) << " ms\n\n"
        << "| size | lighting | median ms | min ms | M samples/s/core | samples/ray | skipped |\n"
        << "| --- | --- | --- | --- | --- | --- | --- |\n";
    for (int size : sizes) {
      for (LightingMode lm : {LightingMode::Phong, LightingMode::Off}) {
        std::vector<double> ms;
        double samples = 0, skipped = 0, rays = 0;
        FrameParams warm = frameFor(s, size, 0, views, lm);
        warm.threads = threads;
        fast.render(warm);  // tables and caches warm
        for (int i = 0; i < views; ++i) {
          FrameParams f = frameFor(s, size, i, views, lm);
          f.threads = threads;
          FastStats st;
          fast.render(f, &st);
          ms.push_back(st.renderMs);
          samples += double(st.samples);
          skipped += double(st.samplesSkipped);
          rays += double(st.rays);
        }
        const double med = median(ms), mn = *std::min_element(ms.begin(), ms.end());
        double total = 0;
        for (double x : ms) total += x;
        const double mps = samples / (total / 1000.0) / cores / 1e6;
        out << "| " << size << "² | " << lightingModeName(lm) << " | " << fmt(med) << " | "
            << fmt(mn) << " | " << fmt(mps, 0) << " | " << fmt(samples / std::max(rays, 1.0), 1)
            << " | " << fmt(100.0 * skipped / std::max(samples + skipped, 1.0), 0) << "% |\n";
        js["frames"].push_back({{"size", size},
                                {"lighting", lightingModeName(lm)},
                                {"median_ms", med},
                                {"min_ms", mn},
                                {"msamples_per_s_per_core", mps},
                                {"samples", samples},
                                {"skipped", skipped}});
      }
    }

    if (!args.has("--no-paper")) {
      // The paper's table at the first size, Phong, view 0.
      const int size = sizes.front();
      FrameParams f = frameFor(s, size, 0, views, LightingMode::Phong);
      f.threads = threads;
      RenderStats rs;
      renderReference(v, f, &rs);
      out << "\nThe paper's table (" << size
          << "², Phong, view 0):\n\n| renderer | ISA | ms | speed-up |\n| --- | --- | --- | --- |\n"
          << "| reference (double, scalar) | - | " << fmt(rs.ms) << " | 1.0x |\n";
      js["paper"]["reference_ms"] = rs.ms;
      for (std::int64_t t : simdTargets()) {
        const std::string isa = simdTargetNameOf(t);
        if (isa == "SCALAR" || isa == "EMU128" || isa == "SSSE3") continue;
        forceSimdTarget(t);
        for (bool bvh : {false, true}) {
          std::vector<double> ms;
          for (int r = 0; r < 3; ++r) {
            FastStats st;
            fast.render(f, &st, bvh);
            ms.push_back(st.renderMs);
          }
          const double m = median(ms);
          out << "| SIMD " << (bvh ? "with" : "without") << " BVH | " << isa << " | " << fmt(m)
              << " | " << fmt(rs.ms / m, 1) << "x |\n";
          js["paper"][isa][bvh ? "bvh_ms" : "simd_ms"] = m;
        }
      }
      forceSimdTarget(0);
    }

    if (!args.has("--no-accuracy")) {
      const int size = sizes.front();
      FrameParams f = frameFor(s, size, 0, views, LightingMode::Phong);
      f.threads = threads;
      FrameParams conv = f;
      conv.sampling.step = 1.0 / 32.0;
      err << "bench: converged reference for " << name << " (step 1/32)\n";
      RenderStats crs;
      const Image converged = renderReference(v, conv, &crs);
      out << "\nTime against error (" << size
          << "², Phong, view 0; converged reference: step 1/32, " << fmt(crs.ms / 1000.0, 1)
          << " s):\n\n| setting | ms | RMSE | PSNR dB | max abs | max abs x255 |\n| --- | --- | "
             "--- | --- | --- | --- |\n";
      auto row = [&](const std::string& setting, const std::string& value, FrameParams g) {
        std::vector<double> ms;
        Image img;
        for (int r = 0; r < 3; ++r) {
          FastStats st;
          img = fast.render(g, &st);
          ms.push_back(st.renderMs);
        }
        const ImageError e = compareImages(img, converged);
        const double m = median(ms);
        out << "| " << setting << " " << value << " | " << fmt(m) << " | "
            << format(std::setprecision(3), e.rmse) << " | " << fmt(e.psnr, 1) << " | "
            << format(std::setprecision(3), e.maxAbs) << " | " << fmt(e.maxAbs * 255, 2) << " |\n";
        if (csv)
          csv << name << "," << setting << "," << value << "," << m << "," << e.rmse << ","
              << e.psnr << "," << e.maxAbs << "\n";
        js["accuracy"].push_back({{"setting", setting},
                                  {"value", value},
                                  {"ms", m},
                                  {"rmse", e.rmse},
                                  {"psnr", e.psnr},
                                  {"max_abs", e.maxAbs}});
      };
      for (bool pre : {false, true}) {
        for (double step : {2.0, 1.0, 0.5, 0.25, 0.125}) {
          FrameParams g = f;
          g.sampling.step = step;
          g.sampling.preIntegration = pre;
          row(pre ? "step (pre-integrated)" : "step", fmt(step, 3), g);
        }
      }
      for (const auto& q : qualityPresetNames()) {
        FrameParams g = f;
        applyQuality(qualityPreset(q), g);
        row("preset", q, g);
      }
    }
    report["scenes"][name] = js;
  }
  if (args.has("--json")) {
    std::ofstream j(args.get("--json"));
    if (!j) fail(baseName(args.get("--json")), ": cannot write");
    j << report.dump(2) << "\n";
  }
  return 0;
}

}  // namespace voxplore::cli
