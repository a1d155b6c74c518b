#include "bench/bench.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "bench/accuracy.h"
#include "bench/quadrature.h"
#include "bench/scenes.h"
#include "bench/series_bench.h"
#include "cli_args.h"
#include "core/error.h"
#include "core/orientation.h"
#include "core/timing.h"
#include "io/file_util.h"
#include "io/procedural_nrrd.h"
#include "io/volume_io.h"
#include "kernels/dispatch.h"
#include "kernels/march.h"
#include "procedural/procedural.h"
#include "progress_bar.h"
#include "render/fast_renderer.h"
#include "render/quality.h"
#include "render/reference_renderer.h"
#include "render/slice.h"
#include "session/session.h"

namespace voxplore::cli {

namespace {

/// SIMD frames per renderer in the paper's table, and TF edits timed per scene.
constexpr int kPaperRounds = 7;
constexpr int kTableEdits = 7;

const char* kBenchHelp =
    "Usage: voxplore bench [--scene NAMES] [--size 512,1024] [--views N] [--threads N]\n"
    "                      [--step S]\n"
    "                      [--data DIR] [--cache DIR] [--leaf-sizes 2,4,8,16 | --no-leaf-sizes]\n"
    "                      [--no-paper] [--no-accuracy] [--json F] [--csv F]\n"
    "                      [--crop X0,Y0,Z0,X1,Y1,Z1] [--clip-plane NX,NY,NZ,D ...]\n"
    "       voxplore bench --accuracy [--scene NAMES] [--session S.voxplore] [--out DIR]\n"
    "                      [--reference-step S|auto] ...\n"
    "       voxplore bench --quadrature [--scene NAMES] [--session S.voxplore] [--size N]\n"
    "                      [--reference-step S]\n"
    "       voxplore bench --series PATH|generate [--dataset NAME] [--channel N] [--time T]\n"
    "                      [--steps N] [--size N] [--json F]\n"
    "       voxplore bench --clean [--cache DIR]\n"
    "\n"
    "Benchmarks the fast renderer on standard scenes and prints markdown tables:\n"
    "  per scene   the time from opening to the first coarse image (load, BVH, the first\n"
    "              coarse pass), median and min ms per frame over N orbit views (each view at\n"
    "              every size in turn, at step S, default 0.5), M samples/s per core,\n"
    "              empty-space skip ratio, BVH build time and size, TF-table rebuild time;\n"
    "  modes       the same views rendered as DVR (Phong), MIP, MinIP, average and an\n"
    "              isosurface (with the cut of --crop and --clip-plane when given);\n"
    "  slices      each axis's slice image as the slice views draw it (one pixel a voxel);\n"
    "  cutting     the same views whole, cropped to one octant, cut by a plane through the\n"
    "              centre, and cut by --crop and --clip-plane when given;\n"
    "  leaf sizes  the same scene (first size, Phong) with each BVH leaf size of --leaf-sizes\n"
    "              with its build time and size (the default leaf size is the one the MRI "
    "favours);\n"
    "  paper       reference renderer, SIMD without BVH, SIMD with BVH, per instruction set;\n"
    "  accuracy    ms against RMSE / PSNR / max error versus the converged reference\n"
    "              (reference renderer at step 1/32) for steps 2 ... 0.125 and each preset;\n"
    "  targets     the renderer's targets this run can check (TF tables <= 5 ms; on the MRI\n"
    "              512^2 <= 13 ms, 1024^2 <= 3.5x 512^2, the BVH >= 3x, a crop to one octant\n"
    "              <= 1/3 of the frame, MIP <= 12 ms, the brain's isosurface <= 8 ms, a\n"
    "              slice image <= 5 ms;\n"
    "              L = 8 <= 1/8 of the volume; a 512^3 build <= 1 s), each with what it\n"
    "              reached and met / not met.\n"
    "Scenes: mri (the Colin27 MRI of DIR or ../shared/data), marschner-lobb-256,\n"
    "potential-256, turbulence-256, turbulence-512, mixing-layer-1024, turbulence-1024-u16,\n"
    "mixing-layer-2048 (default: mri when found, marschner-lobb-256, potential-256,\n"
    "turbulence-256). turbulence-1024-u16 (1024^3 uint16, 2 GiB) and mixing-layer-2048\n"
    "(2048x2048x1920 uint8, 7.5 GB), only when named, are generated on first use\n"
    "into the cache folder (--cache DIR, default $XDG_CACHE_HOME/voxplore/bench or\n"
    "~/.cache/voxplore/bench) and read from there after; --clean deletes what the bench\n"
    "generated there.\n"
    "  --csv F   write the accuracy rows as CSV;  --json F   write every figure as JSON\n"
    "\n"
    "--accuracy: the time-against-error report alone. Per scene (and per --session file, its\n"
    "own view), over N views: steps with and without pre-integration, early termination,\n"
    "delta_p, differential sampling, the quality presets and the progressive passes, each as\n"
    "median ms against RMSE / PSNR / max abs versus the converged reference, with the Pareto\n"
    "front. Writes DIR/accuracy.md, DIR/accuracy.csv and a plot DIR/SCENE.png (default DIR\n"
    "voxplore-accuracy). The converged reference is the reference renderer at a step shown\n"
    "converged on the scene's first view: from 1/32, halved until the step and its half differ\n"
    "by at most 0.25/255 (or the half reaches 1/256), the report saying which and how far.\n"
    "--reference-step S renders it at step S instead (at most 1/32; auto is the default);\n"
    "the report also gives the reference renderer at 2S against it, the\n"
    "floor below which errors are not resolved.\n"
    "\n"
    "--quadrature: the quadrature study. Per scene (its first view) and per --session: the\n"
    "integral discretised five ways (the model's segment-start samples, trapezoid, midpoint,\n"
    "trapezoid weighted by cell-face crossings, split at every cell face) at steps 0.5, 0.25 and\n"
    "0.125 in double precision, each as RMSE, max abs and pixels off by more than 1/255 against\n"
    "the midpoint quadrature at --reference-step (default 1/128).\n"
    "\n"
    "--series: steps through a time series (numbered files, a folder of them or a 4D file; or\n"
    "'generate': N turbulence 256^3 steps written to a temporary folder) from step T (default\n"
    "0), N steps (default 8), as the window does (--dataset: the HDF5 dataset or NetCDF\n"
    "variable of a file holding several; --channel: a multi-channel (OME-)TIFF stack's\n"
    "channel), and prints per step the time from request\n"
    "to the first full frame at --size (default 512): load, histogram, BVH, frame; the target\n"
    "is 500 ms a step.\n";

FrameParams frameFor(const SceneDef& s, int size, int view, int views, LightingMode lighting,
                     const Clip& clip = {}, RenderMode mode = RenderMode::Dvr, double iso = 0) {
  FrameParams f;
  f.clip = clip;
  f.mode = mode;
  f.iso.value = iso;
  f.width = f.height = size;
  f.tf = s.tf;
  const double az = 360.0 * view / std::max(views, 1);
  f.camera =
      cameraInFrame(fitCamera(s.volume->boxMin(), s.volume->boxMax(), az, 20, 1.0), *s.volume);
  f.lighting.mode = lighting;
  f.sampling.step = s.step;
  return f;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

std::string fmt(double v, int digits = 1) {
  return format(std::fixed, std::setprecision(digits), v);
}

/// Frame times and summed counters of a scene's orbit views.
struct ViewRun {
  std::vector<double> ms;
  double samples = 0, skipped = 0, rays = 0;
  double minMs() const { return *std::min_element(ms.begin(), ms.end()); }
  double totalMs() const {
    double t = 0;
    for (double x : ms) t += x;
    return t;
  }
};

/// Renders view 0 once per size to warm the tables and caches, then each of the orbit views at
/// every size in turn, so that the sizes' times come from the same minutes (a cloud machine's
/// speed drifts between spells, docs/performance.md, and the 1024²/512² ratio is a target).
std::vector<ViewRun> runViews(FastRenderer& r, const SceneDef& s, const std::vector<int>& sizes,
                              LightingMode lm, int views, int threads, const Clip& clip = {},
                              RenderMode mode = RenderMode::Dvr, double iso = 0) {
  std::vector<ViewRun> runs(sizes.size());
  std::vector<Image> images(sizes.size());  // one framebuffer per size, as a viewer keeps
  for (int i = -1; i < views; ++i)
    for (std::size_t z = 0; z < sizes.size(); ++z) {
      FrameParams f = frameFor(s, sizes[z], std::max(i, 0), views, lm, clip, mode, iso);
      f.threads = threads;
      FastStats st;
      r.render(f, images[z], &st);
      if (i < 0) continue;
      ViewRun& run = runs[z];
      run.ms.push_back(st.renderMs);
      run.samples += double(st.samples);
      run.skipped += double(st.samplesSkipped);
      run.rays += double(st.rays);
    }
  return runs;
}

/// The BVH's bytes as fractions of the volume's: the tree (its nodes) and all of it (with the
/// leaf slabs and blocks).
struct BvhShare {
  double tree, all;
};
BvhShare bvhShare(const Bvh& b, const Volume& v) {
  const double total = double(v.bytes());
  return {double(b.nodeBytes()) / total, double(b.bytes()) / total};
}

/// "built in 47 ms, 1.95 MiB (5.8% of the volume: nodes 1.2%, leaf slabs and blocks 4.6%)".
std::string bvhSummary(const Bvh& b, const Volume& v) {
  const BvhShare share = bvhShare(b, v);
  return "built in " + fmt(b.buildMs()) + " ms, " + fmt(double(b.bytes()) / 1048576.0, 2) +
         " MiB (" + fmt(100.0 * share.all, 1) + "% of the volume: nodes " +
         fmt(100.0 * share.tree, 1) + "%, leaf slabs and blocks " +
         fmt(100.0 * (share.all - share.tree), 1) + "%)";
}

/// A target of the renderer a scene's run can check, with what the run reached.
struct TargetCheck {
  std::string target, reached, status;  ///< status: "met", "not met", or a qualified verdict
};

void writeTargets(const std::vector<TargetCheck>& checks, double referenceMs, int referenceSize,
                  std::ostream& out, nlohmann::json& js) {
  if (checks.empty()) return;
  out << "\nTargets (on this machine";
  if (referenceMs > 0)
    out << "; the reference renderer's " << referenceSize << "² frame of view 0 took "
        << fmt(referenceMs) << " ms in this run";
  out << "):\n\n| target | reached | status |\n| --- | --- | --- |\n";
  for (const auto& c : checks) {
    out << "| " << c.target << " | " << c.reached << " | " << c.status << " |\n";
    js["targets"].push_back({{"target", c.target}, {"reached", c.reached}, {"status", c.status}});
  }
}

std::string verdict(bool met) {
  return met ? "met" : "not met";
}

/// --reference-step: a converged reference's step, above 0 and at most 1/32
/// (docs/rendering-model.md, section 7).
double referenceStepArg(const Args& args, double fallback) {
  const double step = args.number("--reference-step", fallback);
  if (!(step > 0 && step <= kConvergedStep))
    fail("voxplore bench: --reference-step = ", step,
         ", must be above 0 and at most 1/32 (0.03125)");
  return step;
}

/// `voxplore bench --quadrature`: the quadrature study of each scene's first view and of each
/// session's view, against the midpoint quadrature at --reference-step (default 1/128).
int quadratureCommand(const Args& args, const std::vector<std::string>& scenes, int size,
                      std::ostream& out, std::ostream& err) {
  const double referenceStep = referenceStepArg(args, 1.0 / 128.0);
  out << "# Quadrature study\n\nThe rendering integral discretised five ways in double precision, "
         "no "
      << "early termination, against the midpoint quadrature at step " << referenceStep << ".\n";
  auto report = [&](const std::string& name, const Volume& v, const FrameParams& f) {
    out << "\n## " << name << " (" << f.width << "x" << f.height << ", "
        << lightingModeName(f.lighting.mode) << ")\n\n";
    writeQuadratureMarkdown(quadratureStudy(v, f, {0.5, 0.25, 0.125}, referenceStep, err), out);
  };
  for (const std::string& name : scenes) {
    err << "bench: preparing " << name << "\n";
    SceneDef s = makeScene(name, args, err);
    report(name, *s.volume, frameFor(s, size, 0, 1, LightingMode::Phong));
  }
  if (args.has("--session")) {
    const std::string sp = args.get("--session");
    const Session session = loadSession(sp);
    const Volume v = loadVolume(session.resolvedVolumePath(sp), session.volume.loadOptions());
    report(std::filesystem::path(sp).stem().string(), v, session.frame);
  }
  return 0;
}

/// `voxplore bench --accuracy`: the time-against-error report of every scene and session.
int accuracyCommand(const Args& args, const std::vector<std::string>& scenes, int size, int views,
                    int threads, std::ostringstream* csv, std::ostream& out, std::ostream& err) {
  namespace fs = std::filesystem;
  const fs::path dir = args.get("--out", "voxplore-accuracy");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(dir.string(), ": cannot create the report folder (", ec.message(), ")");
  std::ostringstream md;
  std::ostringstream allCsv;
  allCsv << "scene,family,setting,ms,rmse,psnr,max_abs,pareto,distance_from_front\n";
  // auto (the default): each scene's converged reference at the step shown converged on its
  // first view; a number: that step, unchecked.
  const bool autoStep = args.get("--reference-step", "auto") == "auto";
  const double givenStep = autoStep ? kConvergedStep : referenceStepArg(args, kConvergedStep);
  md << "# Time against error\n\n"
     << (threads > 0 ? threads : tbb::this_task_arena::max_concurrency()) << " threads, SIMD "
     << simdTargetName() << "; ms is the median over the views, errors pool "
     << "every view; the converged reference is the reference renderer without early "
        "termination, at the step each scene names.\n";
  auto report = [&](const std::string& name, const Volume& v, std::vector<FrameParams> frames) {
    for (auto& f : frames) f.threads = threads;
    const auto fast = std::make_shared<FastRenderer>(v, kDefaultLeafSize);
    double referenceStep = givenStep;
    std::string referenceSaid =
        format("step ", givenStep, ", as --reference-step gives it (not checked)");
    if (autoStep) {
      const ConvergedStep c = findConvergedStep(v, frames.front(), kConvergedStep, err);
      referenceStep = c.step;
      referenceSaid = describeConvergedStep(c) + " on view 1";
    }
    const auto converged = convergedReferences(v, frames, err, referenceStep);
    const AccuracyPoint self = referenceSelfCheck(v, frames, converged, referenceStep, err);
    AccuracySweep sweep;
    sweep.referenceStep = referenceStep;
    const auto points = sweepAccuracy(v, fast, frames, converged, sweep, err);
    md << "\n## " << name << " (" << v.dims()[0] << "x" << v.dims()[1] << "x" << v.dims()[2] << ", "
       << frames.front().width << "x" << frames.front().height << ", "
       << lightingModeName(frames.front().lighting.mode) << ", " << frames.size() << " view"
       << (frames.size() > 1 ? "s" : "")
       << ")\n\nThe converged reference: the reference renderer at " << referenceSaid << ".\n\n";
    writeAccuracyMarkdown(points, md);
    for (const auto& p : points) {
      const double d = distanceFromFront(p, points);
      allCsv << name << "," << p.family << "," << p.value << "," << p.ms << "," << p.rmse << ","
             << p.psnr << "," << p.maxAbs << "," << (p.pareto ? 1 : 0) << "," << d << "\n";
      if (csv)
        *csv << name << "," << p.family << "," << p.value << "," << p.ms << "," << p.rmse << ","
             << p.psnr << "," << p.maxAbs << "\n";
      if (p.family == "preset" && p.value == "default")
        md << "\nThe default preset: " << frontStatus(p, points) << "; max abs "
           << fmt(p.maxAbs * 255, 2)
           << "/255 (target 1/255: " << (p.maxAbs <= 1.0 / 255.0 ? "met" : "not met") << ").\n";
    }
    md << "\nThe reference renderer itself at step " << self.value.substr(5)
       << " against the converged "
       << "reference: RMSE " << std::setprecision(3) << self.rmse << ", max abs "
       << fmt(self.maxAbs * 255, 2) << "/255 (" << fmt(self.ms, 0)
       << " ms a view). Errors fall about as the step, so the converged "
       << "reference is about as far again from the exact integral: errors below that are not "
          "resolved.\n";
    allCsv << name << "," << self.family << "," << self.value << "," << self.ms << "," << self.rmse
           << "," << self.psnr << "," << self.maxAbs << ",0,n/a\n";
    const std::string plot = (dir / (name + ".png")).string();
    writeAccuracyPlot(points, "Time against error: " + name, plot, self.rmse);
    md << "\nPlot: " << fs::path(plot).filename().string() << "\n";
  };
  for (const std::string& name : scenes) {
    err << "bench: preparing " << name << "\n";
    SceneDef s = makeScene(name, args, err);
    std::vector<FrameParams> frames;
    for (int i = 0; i < views; ++i)
      frames.push_back(frameFor(s, size, i, views, LightingMode::Phong));
    report(name, *s.volume, frames);
  }
  if (args.has("--session")) {
    const std::string sp = args.get("--session");
    const Session session = loadSession(sp);
    const Volume v = loadVolume(session.resolvedVolumePath(sp), session.volume.loadOptions());
    report(fs::path(sp).stem().string(), v, {session.frame});
  }
  writeFileAtomic((dir / "accuracy.md").string(), md.str());
  writeFileAtomic((dir / "accuracy.csv").string(), allCsv.str());
  out << md.str();
  err << "bench: wrote " << (dir / "accuracy.md").string() << ", accuracy.csv and the plots\n";
  return 0;
}

/// What `voxplore bench` (without --accuracy or --quadrature) measures, from its arguments.
struct BenchPlan {
  std::vector<std::string> scenes;
  std::vector<int> sizes;
  std::vector<int> leafSizes;
  int views = 8;
  int threads = 0;    ///< 0: all cores
  int cores = 1;      ///< the threads a frame runs on
  double step = 0.5;  ///< --step: the frames' step
  Clip clip;          ///< --crop and --clip-plane: a cut of the cuts table
};

/// One scene's measurements: its sections append to `out` (markdown) and `js` (JSON), and the
/// targets they can check to `checks`.
class SceneBench {
 public:
  SceneBench(const BenchPlan& plan, const std::string& name, SceneDef scene, std::ostream& out,
             std::ostream& err, std::ostringstream* csv)
      : plan_(plan),
        name_(name),
        s_(std::move(scene)),
        v_(*s_.volume),
        fast_(std::make_shared<FastRenderer>(v_, kDefaultLeafSize)),
        out_(out),
        err_(err),
        csv_(csv) {}

  /// The TF-table rebuild as an edit sees it: the first frame builds the tables (and starts
  /// the worker threads), each of the next kTableEdits, with one opacity changed, rebuilds
  /// them. Then the frames of the orbit views at every size, Phong and unlit.
  void frames() {
    // The window's first image: its first coarse pass (an eighth of the first size, at a step
    // of at least 1), with the TF tables' first build.
    const auto firstStart = Clock::now();
    FrameParams first =
        frameFor(s_, std::max(16, plan_.sizes.front() / 8), 0, plan_.views, LightingMode::Phong);
    first.sampling.step = std::max(1.0, s_.step);
    first.threads = plan_.threads;
    fast_->render(first);
    const double firstMs = msSince(firstStart);
    std::vector<double> rebuildMs, opacityMs, moveMs;
    FrameParams f = frameFor(s_, 64, 0, plan_.views, LightingMode::Off);
    f.threads = plan_.threads;
    fast_->render(f);
    // Two kinds of edit, in turn: an opacity changed (no bin of the classification changes),
    // and the point where the opacity rises from 0 moved by half a percent of the range (the
    // bins about it change), as dragging a point up and down, then sideways, does.
    std::size_t rise = 0;
    for (std::size_t i = 0; i + 1 < f.tf.opacity.size(); ++i)
      if (f.tf.opacity[i].opacity == 0 && f.tf.opacity[i + 1].opacity > 0) {
        rise = i;
        break;
      }
    const double shift = 0.005 * (v_.maxValue() - v_.minValue());
    for (int e = 0; e < 2 * kTableEdits; ++e) {
      const bool move = e % 2 == 1;
      if (f.tf.opacity.empty()) {
        // (Nothing to edit: the tables are reused.)
      } else if (move) {
        OpacityPoint& p = f.tf.opacity[rise];
        const double lo = rise > 0 ? f.tf.opacity[rise - 1].value : -HUGE_VAL;
        const double hi = f.tf.opacity[rise + 1 < f.tf.opacity.size() ? rise + 1 : rise].value;
        p.value = std::clamp(p.value + ((e / 2) % 2 ? -shift : shift), lo, hi);
      } else {
        f.tf.opacity.back().opacity *= ((e / 2) % 2 ? 1.001 : 0.999);
      }
      FastStats st;
      fast_->render(f, &st);
      rebuildMs.push_back(st.tablesMs);
      (move ? moveMs : opacityMs).push_back(st.tablesMs);
    }
    const double rebuildMedian = median(rebuildMs);
    const double rebuildMin = *std::min_element(rebuildMs.begin(), rebuildMs.end());
    const Bvh& bvh = fast_->bvh();
    js_["dims"] = {v_.dims()[0], v_.dims()[1], v_.dims()[2]};
    js_["volume_bytes"] = v_.bytes();
    js_["load_ms"] = s_.loadMs;
    js_["first_coarse_pass_ms"] = firstMs;
    js_["open_to_first_image_ms"] = s_.loadMs + bvh.buildMs() + firstMs;
    js_["step"] = s_.step;
    js_["bvh_build_ms"] = bvh.buildMs();
    js_["bvh_bytes"] = bvh.bytes();
    js_["bvh_node_bytes"] = bvh.nodeBytes();
    js_["leaf_size"] = kDefaultLeafSize;
    js_["tf_tables_ms"] = rebuildMedian;
    js_["tf_tables_min_ms"] = rebuildMin;
    js_["tf_tables_opacity_edit_ms"] = median(opacityMs);
    js_["tf_tables_point_moved_ms"] = median(moveMs);
    checks_.push_back(
        {"TF tables rebuilt in ≤ 5 ms",
         fmt(rebuildMedian, 2) + " ms (median of " + std::to_string(rebuildMs.size()) + " edits)",
         verdict(rebuildMedian <= 5.0)});
    const double voxels = double(v_.dims()[0]) * double(v_.dims()[1]) * double(v_.dims()[2]);
    if (voxels >= 0.5 * 512.0 * 512.0 * 512.0 && voxels <= 2.0 * 512.0 * 512.0 * 512.0)
      checks_.push_back({"a 512³ volume's BVH builds in ≤ 1 s",
                         fmt(bvh.buildMs()) + " ms (L = " + std::to_string(kDefaultLeafSize) + ")",
                         verdict(bvh.buildMs() <= 1000.0)});
    out_ << "\n## " << name_ << " (" << v_.dims()[0] << "x" << v_.dims()[1] << "x" << v_.dims()[2]
         << " " << voxelTypeName(v_.type()) << ", step " << s_.step << ")\n\n"
         << "Opened to the first coarse image in " << fmt(s_.loadMs + bvh.buildMs() + firstMs, 0)
         << " ms: load " << fmt(s_.loadMs, 0) << " ms, BVH " << fmt(bvh.buildMs(), 0)
         << " ms, first coarse pass (" << first.width << "², step " << first.sampling.step
         << ", with the TF tables' first build) " << fmt(firstMs, 0) << " ms.\n\n"
         << "BVH (L=" << kDefaultLeafSize << "): " << bvhSummary(bvh, v_)
         << "; TF tables rebuilt in " << fmt(rebuildMedian, 2) << " ms (median of "
         << rebuildMs.size() << " edits, min " << fmt(rebuildMin, 2) << "; an opacity changed "
         << fmt(median(opacityMs), 2) << " ms, a point moved " << fmt(median(moveMs), 2)
         << " ms)\n\n"
         << "| size | lighting | median ms | min ms | M samples/s/core | samples/ray | skipped |\n"
         << "| --- | --- | --- | --- | --- | --- | --- |\n";
    const auto& sizes = plan_.sizes;
    const std::vector<ViewRun> phong =
        runViews(*fast_, s_, sizes, LightingMode::Phong, plan_.views, plan_.threads);
    const std::vector<ViewRun> unlit =
        runViews(*fast_, s_, sizes, LightingMode::Off, plan_.views, plan_.threads);
    for (std::size_t z = 0; z < sizes.size(); ++z) {
      for (LightingMode lm : {LightingMode::Phong, LightingMode::Off}) {
        const ViewRun& run = lm == LightingMode::Phong ? phong[z] : unlit[z];
        const double med = median(run.ms), mn = run.minMs();
        const double samples = run.samples, skipped = run.skipped, rays = run.rays;
        const double mps = samples / (run.totalMs() / 1000.0) / plan_.cores / 1e6;
        out_ << "| " << sizes[z] << "² | " << lightingModeName(lm) << " | " << fmt(med) << " | "
             << fmt(mn) << " | " << fmt(mps, 0) << " | " << fmt(samples / std::max(rays, 1.0), 1)
             << " | " << fmt(100.0 * skipped / std::max(samples + skipped, 1.0), 0) << "% |\n";
        js_["frames"].push_back({{"size", sizes[z]},
                                 {"lighting", lightingModeName(lm)},
                                 {"median_ms", med},
                                 {"min_ms", mn},
                                 {"msamples_per_s_per_core", mps},
                                 {"samples", samples},
                                 {"skipped", skipped}});
      }
    }
    // The MRI's frame targets at the sizes of this run, if they ran.
    auto phongMedian = [&](int size) -> std::optional<double> {
      const auto at = std::find(sizes.begin(), sizes.end(), size);
      if (at == sizes.end()) return std::nullopt;
      return median(phong[std::size_t(at - sizes.begin())].ms);
    };
    const std::optional<double> p512 = phongMedian(512), p1024 = phongMedian(1024);
    if (mri() && p512)
      checks_.push_back({"MRI 512², Phong, step 0.5: ≤ 13 ms a frame",
                         fmt(*p512) + " ms (median of " + std::to_string(plan_.views) + " views)",
                         verdict(*p512 <= 13.0)});
    if (mri() && p512 && p1024)
      checks_.push_back({"MRI 1024² ≤ 3.5× the 512² frame", fmt(*p1024 / *p512, 2) + "×",
                         verdict(*p1024 / *p512 <= 3.5)});
  }

  /// Cutting (docs/rendering-model.md, section 9) at the first size, Phong, on the same views:
  /// the whole volume, a crop box keeping its lowest octant, a plane through its centre, and
  /// the cut of --crop and --clip-plane when given; each frame's time against the whole one's.
  void cuts() {
    const int size = plan_.sizes.front();
    const glm::dvec3 lo = v_.boxMin(), centre = 0.5 * (v_.boxMin() + v_.boxMax());
    std::vector<std::pair<std::string, Clip>> cuts(3);
    cuts[0].first = "none";
    cuts[1].first = "crop box: one octant";
    cuts[1].second.box = CropBox{lo, centre};
    cuts[2].first = "clip plane x <= centre";
    cuts[2].second.planes = {{1, 0, 0, centre.x}};
    if (plan_.clip.active()) cuts.emplace_back("--crop / --clip-plane", plan_.clip);
    out_ << "\nCutting (" << size << "², Phong, " << plan_.views << " views):\n\n"
         << "| cut | median ms | min ms | samples/ray | of the whole frame |\n"
         << "| --- | --- | --- | --- | --- |\n";
    double wholeMs = 0;
    for (const auto& [name, clip] : cuts) {
      const ViewRun run =
          runViews(*fast_, s_, {size}, LightingMode::Phong, plan_.views, plan_.threads, clip)
              .front();
      const double med = median(run.ms);
      if (!clip.active()) wholeMs = med;
      out_ << "| " << name << " | " << fmt(med) << " | " << fmt(run.minMs()) << " | "
           << fmt(run.samples / std::max(run.rays, 1.0), 1) << " | "
           << fmt(100.0 * med / wholeMs, 0) << "% |\n";
      js_["cuts"].push_back({{"cut", name},
                             {"median_ms", med},
                             {"min_ms", run.minMs()},
                             {"samples", run.samples},
                             {"of_whole", med / wholeMs}});
      if (mri() && name == cuts[1].first)
        checks_.push_back({"MRI: a crop to one octant costs ≤ 1/3 of the whole frame",
                           fmt(100.0 * med / wholeMs, 0) + "% (" + fmt(med) + " of " +
                               fmt(wholeMs) + " ms, " + std::to_string(size) + "²)",
                           verdict(med <= wholeMs / 3.0)});
    }
  }

  /// The render modes (docs/rendering-model.md, section 10) at the first size on the same
  /// views: DVR (Phong) beside MIP, MinIP and the average.
  void modes() {
    const int size = plan_.sizes.front();
    out_ << "\nRender modes (" << size << "², " << plan_.views << " views):\n\n"
         << "| mode | median ms | min ms | samples/ray |\n| --- | --- | --- | --- |\n";
    for (RenderMode mode : {RenderMode::Dvr, RenderMode::Mip, RenderMode::MinIp,
                            RenderMode::Average, RenderMode::Iso}) {
      const ViewRun run = runViews(*fast_, s_, {size}, LightingMode::Phong, plan_.views,
                                   plan_.threads, plan_.clip, mode, isovalue())
                              .front();
      const double med = median(run.ms);
      const std::string label = mode == RenderMode::Dvr   ? "dvr (Phong)"
                                : mode == RenderMode::Iso ? "iso " + fmt(isovalue(), 0) + " (Phong)"
                                                          : renderModeName(mode);
      out_ << "| " << label << " | " << fmt(med) << " | " << fmt(run.minMs()) << " | "
           << fmt(run.samples / std::max(run.rays, 1.0), 1) << " |\n";
      js_["modes"].push_back({{"mode", renderModeName(mode)},
                              {"median_ms", med},
                              {"min_ms", run.minMs()},
                              {"samples", run.samples}});
      if (mri() && mode == RenderMode::Mip && size == 512 && !plan_.clip.active())
        checks_.push_back({"MRI 512²: MIP ≤ 12 ms a frame",
                           fmt(med) + " ms (median of " + std::to_string(plan_.views) + " views)",
                           verdict(med <= 12.0)});
      if (mri() && mode == RenderMode::Iso && size == 512 && !plan_.clip.active())
        checks_.push_back({"MRI 512²: the brain's isosurface ≤ 8 ms a frame",
                           fmt(med) + " ms (median of " + std::to_string(plan_.views) + " views)",
                           verdict(med <= 8.0)});
    }
  }

  /// The slice views' images (render/slice.h): each axis's middle slice and its neighbours in
  /// turn (slice steps), as the window draws them after a step; median and min of 30.
  void slices() {
    out_ << "\nSlice images (one pixel per voxel, window/level over the value range):\n\n"
         << "| axis | size | median ms | min ms |\n| --- | --- | --- | --- |\n";
    double worst = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const SliceShape shape = sliceShape(v_, axis);
      std::vector<std::uint8_t> pixels(std::size_t(shape.width * shape.height));
      const std::int64_t middle = v_.dims()[std::size_t(axis)] / 2;
      std::vector<double> ms;
      for (int i = 0; i < 30; ++i) {
        const auto t = Clock::now();
        sliceGray(v_, axis, middle + i % 3 - 1, v_.maxValue() - v_.minValue(),
                  0.5 * (v_.minValue() + v_.maxValue()), pixels.data(), shape.width);
        ms.push_back(msSince(t));
      }
      const double med = median(ms);
      worst = std::max(worst, med);
      out_ << "| "
           << "xyz"[axis] << " | " << shape.width << " x " << shape.height << " | " << fmt(med, 2)
           << " | " << fmt(*std::min_element(ms.begin(), ms.end()), 2) << " |\n";
      js_["slices"].push_back(
          {{"axis", axis}, {"width", shape.width}, {"height", shape.height}, {"median_ms", med}});
    }
    if (mri())
      checks_.push_back({"MRI: a slice image after a slice step ≤ 5 ms",
                         fmt(worst, 2) + " ms (the slowest axis, median of 30)",
                         verdict(worst <= 5.0)});
  }

  /// The isovalue the modes table renders: the MRI's brain surface (60 of its 0–130: the
  /// boundary of the brain and the dark space around it), else the middle of the range.
  double isovalue() const { return mri() ? 60.0 : 0.5 * (v_.minValue() + v_.maxValue()); }

  /// Each leaf size on the same views: what the default is chosen by.
  void leafSizes() {
    if (plan_.leafSizes.empty()) return;
    const int size = plan_.sizes.front();
    out_ << "\nLeaf sizes (" << size << "², Phong, " << plan_.views << " views):\n\n"
         << "| L | median ms | min ms | samples/ray | BVH |\n| --- | --- | --- | --- | --- |\n";
    for (int L : plan_.leafSizes) {
      FastRenderer r(v_, L);
      const ViewRun run =
          runViews(r, s_, {size}, LightingMode::Phong, plan_.views, plan_.threads).front();
      const double med = median(run.ms), mn = run.minMs(), samples = run.samples;
      out_ << "| " << L << (L == kDefaultLeafSize ? " (default)" : "") << " | " << fmt(med) << " | "
           << fmt(mn) << " | " << fmt(samples / std::max(run.rays, 1.0), 1) << " | "
           << bvhSummary(r.bvh(), v_) << " |\n";
      const auto [tree, all] = bvhShare(r.bvh(), v_);
      const std::string share = "tree " + fmt(100.0 * tree, 1) +
                                "%, with the leaf slabs and blocks " + fmt(100.0 * all, 1) +
                                "% of the volume";
      if (L == 8)
        checks_.push_back(
            {"the BVH with L = 8 takes ≤ 1/8 of the volume's bytes", share,
             tree <= 0.125
                 ? (all <= 0.125
                        ? "met"
                        : "met for the tree (the paper's figure), not with the slabs and blocks")
                 : "not met"});
      if (L == 4)
        checks_.push_back({"the BVH with L = 4 takes about as much as the volume (0.5–2×)", share,
                           tree >= 0.5 && tree <= 2.0 ? "met for the tree" : "not met"});
      js_["leaf_sizes"].push_back({{"leaf_size", L},
                                   {"median_ms", med},
                                   {"min_ms", mn},
                                   {"samples", samples},
                                   {"bvh_build_ms", r.bvh().buildMs()},
                                   {"bvh_bytes", r.bvh().bytes()},
                                   {"bvh_node_bytes", r.bvh().nodeBytes()}});
    }
  }

  /// The paper's table at the first size, Phong, view 0: the reference renderer, and per
  /// instruction set SIMD without and with the BVH.
  void paperTable() {
    const int size = plan_.sizes.front();
    FrameParams f = frameFor(s_, size, 0, plan_.views, LightingMode::Phong);
    f.threads = plan_.threads;
    RenderStats rs;
    renderReference(v_, f, &rs);
    out_ << "\nThe paper's table (" << size << "², Phong, view 0; SIMD frames: median of "
         << kPaperRounds << " rounds, with and without the BVH alternating):\n\n"
         << "| renderer | ISA | ms | speed-up | BVH's speed-up |\n"
         << "| --- | --- | --- | --- | --- |\n"
         << "| reference (double, scalar) | - | " << fmt(rs.ms) << " | 1.0x | |\n";
    js_["paper"]["reference_ms"] = rs.ms;
    referenceMs_ = rs.ms;
    bool widest = true;
    for (std::int64_t t : simdTargets()) {
      const std::string isa = simdTargetNameOf(t);
      if (isa == "SCALAR" || isa == "EMU128" || isa == "SSSE3") continue;
      forceSimdTarget(t);
      // Alternating the two, after a warm-up frame of each, so that the machine's drift falls
      // on both alike.
      std::vector<double> ms[2];
      Image image;
      for (int r = -1; r < kPaperRounds; ++r)
        for (int bvh = 0; bvh < 2; ++bvh) {
          FastStats st;
          fast_->render(f, image, &st, {.bvh = bvh == 1});
          if (r >= 0) ms[bvh].push_back(st.renderMs);
        }
      const double simd = median(ms[0]), withBvh = median(ms[1]);
      out_ << "| SIMD without BVH | " << isa << " | " << fmt(simd) << " | " << fmt(rs.ms / simd, 1)
           << "x | |\n| SIMD with BVH | " << isa << " | " << fmt(withBvh) << " | "
           << fmt(rs.ms / withBvh, 1) << "x | " << fmt(simd / withBvh, 2) << "x |\n";
      js_["paper"][isa]["simd_ms"] = simd;
      js_["paper"][isa]["bvh_ms"] = withBvh;
      js_["paper"][isa]["bvh_speedup"] = simd / withBvh;
      if (mri() && widest)
        checks_.push_back(
            {"MRI: the BVH ≥ 3× faster than SIMD without it",
             fmt(simd / withBvh, 2) + "× (" + isa + ", " + std::to_string(size) + "², view 0)",
             verdict(simd / withBvh >= 3.0)});
      widest = false;
    }
    forceSimdTarget(0);
  }

  /// Time against error at the first size, view 0, against the converged reference.
  void accuracy() {
    const int size = plan_.sizes.front();
    FrameParams f = frameFor(s_, size, 0, plan_.views, LightingMode::Phong);
    f.threads = plan_.threads;
    const std::vector<FrameParams> one{f};
    const auto converged = convergedReferences(v_, one, err_);
    AccuracySweep sweep;
    sweep.allFamilies = false;
    sweep.repeats = 3;
    const auto points = sweepAccuracy(v_, fast_, one, converged, sweep, err_);
    out_ << "\nTime against error (" << size
         << "², Phong, view 0; converged reference: reference renderer, step 1/32; the full "
            "sweep: voxplore bench --accuracy):\n\n";
    writeAccuracyMarkdown(points, out_);
    for (const auto& p : points) {
      if (csv_)
        *csv_ << name_ << "," << p.family << "," << p.value << "," << p.ms << "," << p.rmse << ","
              << p.psnr << "," << p.maxAbs << "\n";
      js_["accuracy"].push_back({{"setting", p.family},
                                 {"value", p.value},
                                 {"ms", p.ms},
                                 {"rmse", p.rmse},
                                 {"psnr", p.psnr},
                                 {"max_abs", p.maxAbs}});
    }
  }

  /// The targets the sections could check, as a table; returns the scene's JSON.
  nlohmann::json finish() {
    writeTargets(checks_, referenceMs_, plan_.sizes.front(), out_, js_);
    return js_;
  }

 private:
  bool mri() const { return name_ == "mri"; }

  const BenchPlan& plan_;
  std::string name_;
  SceneDef s_;
  const Volume& v_;
  std::shared_ptr<FastRenderer> fast_;
  std::ostream& out_;
  std::ostream& err_;
  std::ostringstream* csv_;  ///< the --csv rows, or null
  nlohmann::json js_;
  std::vector<TargetCheck> checks_;
  double referenceMs_ = 0;
};

/// The scenes, sizes, views, leaf sizes and threads of a run.
BenchPlan planOf(const Args& args) {
  BenchPlan plan;
  if (args.has("--session") && !args.has("--scene")) {
    // A session alone: only its scene.
  } else if (args.has("--scene")) {
    std::stringstream ss(args.get("--scene"));
    for (std::string n; std::getline(ss, n, ',');) plan.scenes.push_back(n);
  } else {
    if (findMri(args.get("--data"))) plan.scenes.push_back("mri");
    for (const char* n : {"marschner-lobb-256", "potential-256", "turbulence-256"})
      plan.scenes.emplace_back(n);
  }
  for (double s : parseNumbers(args.get("--size", "512"), "--size", 1, 4)) {
    if (s < 16 || s > 8192 || s != std::floor(s))
      fail("--size entries must be whole numbers from 16 to 8192");
    plan.sizes.push_back(int(s));
  }
  plan.views = args.integer("--views", 8, 1, 360);
  if (!args.has("--no-leaf-sizes"))
    for (double L : parseNumbers(args.get("--leaf-sizes", "2,4,8,16"), "--leaf-sizes", 1, 8)) {
      if (L < 1 || L > 64 || L != std::floor(L))
        fail("--leaf-sizes entries must be whole numbers from 1 to 64");
      plan.leafSizes.push_back(int(L));
    }
  plan.threads = args.integer("--threads", 0, 0, 1024);
  plan.step = args.number("--step", 0.5);
  if (!(plan.step >= 1.0 / 64.0 && plan.step <= 8.0))
    fail("voxplore bench: --step = ", plan.step, ", must be from 1/64 to 8");
  applyClipOptions(args, plan.clip);
  plan.cores = plan.threads > 0 ? plan.threads : tbb::this_task_arena::max_concurrency();
  return plan;
}

}  // namespace

int cmdBench(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (std::find(argv.begin(), argv.end(), "--help") != argv.end()) {
    out << kBenchHelp;
    return 0;
  }
  Args args(
      argv, "bench", {"--scene",          "--size",       "--views",   "--threads",    "--data",
                      "--cache",          "--json",       "--csv",     "--out",        "--session",
                      "--reference-step", "--leaf-sizes", "--crop",    "--clip-plane", "--series",
                      "--steps",          "--time",       "--dataset", "--channel",    "--step"},
      {"--no-paper", "--no-accuracy", "--no-leaf-sizes", "--accuracy", "--quadrature", "--clean"});
  if (!args.positional().empty())
    fail("voxplore bench: takes no positional arguments (see voxplore bench --help)");
  if (args.has("--clean")) {
    for (const char* other : {"--scene", "--series", "--session", "--accuracy", "--quadrature"})
      if (args.has(other))
        fail("voxplore bench: --clean deletes the cached scenes only; drop ", other);
    return cleanCache(args, out);
  }
  if (args.has("--series")) {
    const auto limit = threadLimit(args);
    return seriesBench(args, out, err);
  }
  if (args.has("--time") || args.has("--steps"))
    fail("voxplore bench: --time and --steps need --series");
  if (args.has("--dataset") || args.has("--channel"))
    fail("voxplore bench: --dataset and --channel need --series");
  const bool accuracyReport = args.has("--accuracy");
  const bool quadratureStudyWanted = args.has("--quadrature");
  if (accuracyReport && quadratureStudyWanted)
    fail("voxplore bench: --accuracy and --quadrature are separate reports");
  if (args.has("--session") && !accuracyReport && !quadratureStudyWanted)
    fail("voxplore bench: --session needs --accuracy or --quadrature");
  if (args.has("--out") && !accuracyReport) fail("voxplore bench: --out needs --accuracy");
  if (args.has("--reference-step") && !accuracyReport && !quadratureStudyWanted)
    fail("voxplore bench: --reference-step needs --accuracy or --quadrature");
  const BenchPlan plan = planOf(args);
  const auto limit = threadLimit(args);
  nlohmann::json report;
  report["threads"] = plan.cores;
  report["simd"] = simdTargetName();
  // The --csv rows, written through the atomic writer once the run is done.
  std::ostringstream csvRows;
  std::ostringstream* csv = args.has("--csv") ? &csvRows : nullptr;
  if (csv) *csv << "scene,setting,value,ms,rmse,psnr,max_abs\n";
  auto writeCsv = [&] {
    if (csv) writeFileAtomic(args.get("--csv"), csvRows.str());
  };
  if (accuracyReport) {
    const int rc = accuracyCommand(args, plan.scenes, plan.sizes.front(), plan.views, plan.threads,
                                   csv, out, err);
    writeCsv();
    return rc;
  }
  if (quadratureStudyWanted)
    return quadratureCommand(args, plan.scenes, plan.sizes.front(), out, err);

  out << "# voxplore bench\n\n" << plan.cores << " threads, SIMD " << simdTargetName() << "\n";
  for (const std::string& name : plan.scenes) {
    err << "bench: preparing " << name << "\n";
    SceneDef def = makeScene(name, args, err);
    def.step = plan.step;
    SceneBench scene(plan, name, std::move(def), out, err, csv);
    scene.frames();
    scene.cuts();
    scene.modes();
    scene.slices();
    scene.leafSizes();
    if (!args.has("--no-paper")) scene.paperTable();
    if (!args.has("--no-accuracy")) scene.accuracy();
    report["scenes"][name] = scene.finish();
  }
  writeCsv();
  if (args.has("--json")) writeFileAtomic(args.get("--json"), report.dump(2) + "\n");
  return 0;
}

}  // namespace voxplore::cli
