#include "cli.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "bench/bench.h"
#include "cli_args.h"
#include "cli_commands.h"
#include "cli_dicom.h"
#include "cli_render.h"
#include "cli_time.h"
#include "core/error.h"
#include "core/image.h"
#include "core/orientation.h"
#include "core/parse.h"
#include "core/timing.h"
#include "io/file_util.h"
#include "io/image_io.h"
#include "io/procedural_nrrd.h"
#include "io/series_range.h"
#include "io/time_series.h"
#include "io/volume_io.h"
#include "kernels/dispatch.h"
#include "kernels/march.h"
#include "procedural/procedural.h"
#include "progress_bar.h"
#include "render/fast_renderer.h"
#include "render/quality.h"
#include "render/reference_renderer.h"
#include "session/session.h"
#include "turntable.h"

namespace voxplore::cli {

namespace {

const char* kUsage =
    "Usage: voxplore [COMMAND] [OPTIONS]\n"
    "\n"
    "Explore scientific volume data on the CPU.\n"
    "\n"
    "Commands:\n"
    "  info FILE        describe a volume (or list an HDF5 file's datasets, a NetCDF file's\n"
    "                   variables, a DICOM folder's series)\n"
    "  render FILE      render a volume, or a session with --session, to an image\n"
    "  compare A B      RMSE, PSNR and max abs difference of two images\n"
    "  generate KIND    write a procedural volume as NRRD\n"
    "  bench            benchmark the fast renderer against the reference\n"
    "\n"
    "With no command, opens the desktop application on the built-in sample volume; with a\n"
    "FILE (a volume or a .voxplore session), opens it; a headerless raw file opens with its\n"
    "layout, 'voxplore FILE.raw --raw DIMS:TYPE[:SPACING]', or asks for it in a dialog;\n"
    "'voxplore FILE.tif --channel N' opens a multi-channel TIFF stack's channel N.\n"
    "Run 'voxplore COMMAND --help' for a command's options. --version prints the version.\n"
    "--memory-budget SIZE (any command, e.g. 8G) refuses volumes that need more memory\n"
    "(default: 80% of physical memory).\n";

const char* kRenderHelp =
    "Usage: voxplore render (FILE [options] | --session S.voxplore [options]) -o "
    "OUT.{png,tif,exr}\n"
    "\n"
    "Renders a volume headless. Options given with --session override the session's values.\n"
    "  -o, --output OUT           image file: .png (8-bit), .tif (16-bit), .exr (float RGBA)\n"
    "  --session S.voxplore       render a saved session\n"
    "  --raw DIMS:TYPE[:SPACING]  headerless raw input, e.g. 256x256x108:int16le:0.957,0.957,1.5\n"
    "  --dataset /path            HDF5 dataset (VTK: the array's name; NetCDF: the variable)\n"
    "  --series UID|N             DICOM series: SeriesInstanceUID or index (voxplore info)\n"
    "  --time T                   time step T of a series (numbered files, a folder of them,\n"
    "                             a 4D file or a DICOM series with temporal positions;\n"
    "                             default: the file given, or step 0)\n"
    "  --channel N                a multi-channel (OME-)TIFF stack's channel (default 0)\n"
    "  --value-range step|all-steps   the values a series' presets, default transfer function\n"
    "                             and --slice windows span: the step's (default) or all steps'\n"
    "                             (every step read once more, one at a time; kept by sessions)\n"
    "  --tf TF.json | --preset NAME   transfer function (presets: ct-bone, ct-skin-bone,\n"
    "                             mri-brain, grayscale, cool-warm, viridis)\n"
    "  --size WxH                 image size (default 512x512)\n"
    "  --orbit AZ,EL[,DIST]       camera orbit in degrees about the volume's centre\n"
    "  --projection perspective|orthographic\n"
    "  --step S                   sample step in units of the reference length (default 0.5)\n"
    "  --lighting off|diffuse|phong   (default phong)\n"
    "  --renderer fast|reference  the packet-BVH SIMD renderer (default) or the double-precision\n"
    "                             ground truth\n"
    "  --leaf-size L              BVH leaf bricks of L^3 cells (default 16)\n"
    "  --kernel simd|scalar       the fast renderer's kernel (default simd)\n"
    "  --no-bvh                   march every ray through the whole volume (benchmarks)\n"
    "  --simd NAME                force one instruction set (AVX3, AVX2, SSE4, ...)\n"
    "  --early-termination E      stop a ray at opacity 1-E (default 1/512; 0 = off)\n"
    "  --pre-integration          pre-integrated classification\n"
    "  --quality NAME             a quality preset (step, termination, delta_p): interactive,\n"
    "                             balanced, default (within 1/255 of the converged\n"
    "                             reference) or high\n"
    "  --differential RDA,DTMIN,DTMAX   differential sampling: dt = RDA * t from the eye,\n"
    "                             clamped to [DTMIN, DTMAX] world units\n"
    "  --delta-p D                constant sub-volume tolerance, unlit frames (default 1/512;\n"
    "                             0 = off)\n"
    "  --mode dvr|mip|minip|average|iso   volume rendering (default), the maximum, minimum\n"
    "                             or mean along each ray through the transfer function, or\n"
    "                             the isosurface of --iso\n"
    "  --iso V                    the isosurface of value V (data units; implies --mode iso),\n"
    "                             lit, in the transfer function's colour at V\n"
    "  --iso-opacity A            the isosurface's opacity (default 1)\n"
    "  --crop X0,Y0,Z0,X1,Y1,Z1   keep only the part of the volume inside this box (world\n"
    "                             coordinates)\n"
    "  --clip-plane NX,NY,NZ,D    keep only the half-space NX x + NY y + NZ z <= D (world\n"
    "                             coordinates); repeat for up to 6 planes\n"
    "  --capped                   draw the cuts as opaque caps where the transfer function\n"
    "                             shows the value there\n"
    "  --slice AXIS,INDEX         an opaque slice across x, y or z at voxel index INDEX (e.g.\n"
    "                             z,40): each ray ends on it, showing the field there; repeat\n"
    "                             for up to 3 slices\n"
    "  --slice-color gray:W,L|tf  the slices' colours: grey through window W and level L (data\n"
    "                             units; default the value range) or the transfer function's\n"
    "                             colours\n"
    "  --threads N                worker threads for loading, the BVH and the frames\n"
    "                             (default: all cores)\n"
    "  --repeat N                 render the frame N times (timing)\n"
    "  --background R,G,B[,A]     background for 8/16-bit files (default 0,0,0,0)\n"
    "  --transparent              8/16-bit files keep straight alpha\n"
    "  --save-session S.voxplore  also save the scene as a session\n"
    "  --turntable N              N frames turning once about the camera's up axis, written\n"
    "                             as -o frame_%04d.png (a frame number in the name), and an\n"
    "                             MP4 beside them (frame.mp4) when ffmpeg is on the PATH\n"
    "  --stats                    print one JSON object with load_ms, prepare_ms, render_ms,\n"
    "                             rays, samples on stdout\n";

const char* kCompareHelp =
    "Usage: voxplore compare A B [--json] [--max-abs T]\n"
    "\n"
    "Compares two images in premultiplied linear RGBA (docs/rendering-model.md, section 7):\n"
    "RMSE over all channels and pixels, PSNR = 20 log10(1/RMSE), and the largest channel\n"
    "difference.\n"
    "  --json       print one JSON object\n"
    "  --max-abs T  exit with status 1 when the largest difference exceeds T\n";

const char* kGenerateHelp =
    "Usage: voxplore generate KIND --size N|NXxNYxNZ [--type uint8|uint16|float32] [--seed S] -o "
    "OUT.nrrd\n"
    "\n"
    "Writes a procedural volume as an attached NRRD, streamed slab by slab.\n"
    "Kinds: marschner-lobb, sphere, shells, potential, turbulence, mixing-layer.\n";

}  // namespace

bool wantsHelp(const std::vector<std::string>& a) {
  return std::find(a.begin(), a.end(), "--help") != a.end() ||
         std::find(a.begin(), a.end(), "-h") != a.end();
}

LoadOptions loadOptionsFrom(const Args& args) {
  LoadOptions o;
  if (args.has("--raw")) o.raw = parseRawDescriptor(args.get("--raw"));
  o.dataset = args.get("--dataset");
  o.time = timeOption(args);
  if (args.has("--channel"))
    o.channel = static_cast<std::size_t>(args.integer("--channel", 0, 0, 4095));
  o.series = args.get("--series");
  return o;
}

Args renderArgs(const std::vector<std::string>& argv) {
  return Args(argv, "render",
              {"-o",
               "--output",
               "--session",
               "--raw",
               "--dataset",
               "--series",
               "--tf",
               "--preset",
               "--size",
               "--orbit",
               "--projection",
               "--step",
               "--lighting",
               "--renderer",
               "--early-termination",
               "--threads",
               "--repeat",
               "--background",
               "--save-session",
               "--leaf-size",
               "--kernel",
               "--simd",
               "--delta-p",
               "--quality",
               "--differential",
               "--crop",
               "--clip-plane",
               "--mode",
               "--turntable",
               "--iso",
               "--iso-opacity",
               "--slice",
               "--slice-color",
               "--time",
               "--channel",
               "--value-range"},
              {"--stats", "--transparent", "--pre-integration", "--no-bvh", "--capped"});
}

RenderCommandOptions applyRenderOptions(const Args& args, const Volume& volume, bool fromSession,
                                        Session& session, std::optional<ValueSpan> span) {
  FrameParams& f = session.frame;
  const ValueSpan values = span.value_or(ValueSpan{volume.minValue(), volume.maxValue()});
  if (args.has("--size")) parseSize(args.get("--size"), "--size", &f.width, &f.height);
  if (args.has("--tf")) f.tf = loadTransferFunction(args.get("--tf"));
  if (args.has("--preset")) f.tf = preset(args.get("--preset"), values.lo, values.hi);
  if (!fromSession && !args.has("--tf") && !args.has("--preset"))
    f.tf = defaultTransferFunction(volume, values.lo, values.hi);
  if (args.has("--projection")) {
    const std::string p = args.get("--projection");
    if (p != "perspective" && p != "orthographic")
      fail("--projection = '", p, "', must be perspective or orthographic");
    f.camera.projection = p == "perspective" ? Projection::Perspective : Projection::Orthographic;
  }
  const double aspect = double(f.width) / double(f.height);
  if (!fromSession || args.has("--orbit")) {
    double az = 30, el = 20;
    std::optional<double> dist;
    if (args.has("--orbit")) {
      const auto o = parseNumbers(args.get("--orbit"), "--orbit", 2, 3);
      az = o[0];
      el = o[1];
      if (o.size() == 3) {
        if (!(o[2] > 0)) fail("--orbit distance = ", o[2], ", must be > 0");
        dist = o[2];
      }
      if (el < -90 || el > 90) fail("--orbit elevation = ", el, ", must be in [-90, 90]");
    }
    const Projection proj = f.camera.projection;
    Camera c = fitCamera(volume.boxMin(), volume.boxMax(), az, el, aspect, proj, f.camera.fovY);
    if (dist) {
      c = orbitCamera(0.5 * (volume.boxMin() + volume.boxMax()), az, el, *dist, f.camera.fovY);
      c.projection = proj;
      c.height =
          fitCamera(volume.boxMin(), volume.boxMax(), az, el, aspect, proj, f.camera.fovY).height;
    }
    // The orbit angles are about the world's axes (model section 1).
    f.camera = cameraInFrame(c, volume);
  }
  if (args.has("--step")) f.sampling.step = args.number("--step", f.sampling.step);
  if (args.has("--lighting"))
    f.lighting.mode = parseLightingMode(args.get("--lighting"), "--lighting");
  if (args.has("--renderer"))
    session.renderer = parseRendererKind(args.get("--renderer"), "--renderer");
  if (args.has("--early-termination"))
    f.sampling.earlyTermination = args.number("--early-termination", 0);
  if (args.has("--quality")) applyQuality(qualityPreset(args.get("--quality")), f);
  if (args.has("--pre-integration")) f.sampling.preIntegration = true;
  if (args.has("--delta-p")) f.sampling.deltaP = args.number("--delta-p", f.sampling.deltaP);
  if (args.has("--differential")) {
    const auto d = parseNumbers(args.get("--differential"), "--differential", 3, 3);
    f.sampling.rda = d[0];
    f.sampling.dtMin = d[1];
    f.sampling.dtMax = d[2];
  }
  if (args.has("--threads")) f.threads = args.integer("--threads", 0, 0, 1024);
  applyClipOptions(args, f.clip);
  if (args.has("--capped")) f.clip.capped = true;
  applySliceOptions(args, values.lo, values.hi, f.slices);
  if (args.has("--mode")) f.mode = parseRenderMode(args.get("--mode"), "--mode");
  if (args.has("--iso")) {
    f.iso.value = args.number("--iso", 0);
    if (!args.has("--mode")) f.mode = RenderMode::Iso;  // an isovalue asks for the surface
  }
  if (args.has("--iso-opacity")) f.iso.opacity = args.number("--iso-opacity", 1);
  if (args.has("--background")) {
    const auto b = parseNumbers(args.get("--background"), "--background", 3, 4);
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (b[i] < 0 || b[i] > 1) fail("--background components must be in [0, 1]");
      session.background[static_cast<int>(i)] = b[i];
    }
    if (b.size() == 3) session.background.a = 1.0;
  }
  RenderCommandOptions o;
  o.repeat = args.integer("--repeat", 1, 1, 100000);
  f.validate("voxplore render");
  o.leafSize = args.integer("--leaf-size", kDefaultLeafSize, 1, 64);
  const std::string kernelName = args.get("--kernel", "simd");
  if (kernelName != "simd" && kernelName != "scalar")
    fail("--kernel = '", kernelName, "', must be simd or scalar");
  o.kernel = kernelName == "simd" ? KernelKind::Simd : KernelKind::Scalar;
  if (args.has("--simd")) {
    const std::int64_t target = simdTargetByName(args.get("--simd"));
    if (target == 0) {
      std::string names;
      for (std::int64_t t : simdTargets())
        names += (names.empty() ? "" : ", ") + simdTargetNameOf(t);
      fail("--simd = '", args.get("--simd"), "' is not an instruction set of this build and CPU (",
           names, ")");
    }
    o.simdTarget = target;
  }
  return o;
}

namespace {

/// What every image `render` writes carries: the background, straight alpha or not, and the
/// scene in its metadata.
ImageWriteOptions writeOptionsFor(const Args& args, const Session& session) {
  ImageWriteOptions wo;
  wo.background = glm::vec4(session.background);
  wo.transparent = args.has("--transparent");
  wo.metadata.emplace_back("description", toJson(session).dump());
  wo.metadata.emplace_back("renderer", rendererKindName(session.renderer));
  return wo;
}

/// render --turntable N: the frames turning once about the camera's up axis, and an MP4 when
/// ffmpeg is on the PATH.
int turntable(const Args& args, const Session& session, const Volume& volume, FastRenderer* fast,
              KernelKind kernel, const std::string& pattern, std::ostream& err) {
  const int frames = args.integer("--turntable", 36, 1, 100000);
  ProgressBar bar("turntable");
  const Progress step = bar.callback();
  const std::string ffmpeg = findOnPath("ffmpeg");
  const TurntableResult r = renderTurntable(
      session.frame, frames, pattern,
      [&](const FrameParams& f) {
        return fast ? fast->render(f, nullptr, {.bvh = !args.has("--no-bvh"), .kernel = kernel})
                    : renderReference(volume, f);
      },
      writeOptionsFor(args, session), ffmpeg,
      [&](int done, int total) { return !step || step(double(done) / total); });
  err << "wrote " << r.frames << " frames, " << frameFileName(pattern, 0) << " to "
      << frameFileName(pattern, r.frames - 1) << "\n";
  if (!r.video.empty())
    err << "wrote " << r.video << "\n";
  else
    err << "note: ffmpeg is not on the PATH, so no MP4 was made (the frames are written)\n";
  return 0;
}

int cmdRender(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (wantsHelp(argv)) {
    out << kRenderHelp;
    return 0;
  }
  const Args args = renderArgs(argv);
  const auto limit = threadLimit(args);
  const std::string output = args.has("-o") ? args.get("-o") : args.get("--output");
  if (output.empty())
    fail("voxplore render: give the output image with -o OUT.png (or .tif, .exr)");
  if (args.has("--tf") && args.has("--preset"))
    fail("voxplore render: give --tf or --preset, not both");
  if (args.has("--turntable")) checkFramePattern(output);  // before any loading
  {
    // Refuse an unwritable format before any loading or rendering.
    std::string ext = std::filesystem::path(output).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext != ".png" && ext != ".tif" && ext != ".tiff" && ext != ".exr")
      fail(baseName(output), ": unsupported image format, use .png, .tif or .exr");
  }

  Session session;
  bool fromSession = false;
  std::string volumePath;
  if (args.has("--session")) {
    if (!args.positional().empty()) fail("voxplore render: give a FILE or --session, not both");
    const std::string sp = args.get("--session");
    session = loadSession(sp);
    for (const auto& w : session.warnings)
      err << "note: " << baseName(sp) << ": unknown key '" << w << "' ignored\n";
    volumePath = session.resolvedVolumePath(sp);
    fromSession = true;
  } else {
    if (args.positional().size() != 1)
      fail("voxplore render: give exactly one FILE or --session (see voxplore render --help)");
    volumePath = args.positional()[0];
    session.volume.path = volumePath == kBuiltinSamplePath
                              ? volumePath
                              : std::filesystem::absolute(volumePath).string();
    if (args.has("--raw")) session.volume.raw = parseRawDescriptor(args.get("--raw"));
    session.volume.dataset = args.get("--dataset");
  }
  // A DICOM series given by its index is kept in the session by its UID.
  if (args.has("--series"))
    session.volume.series = dicomSeriesUid(volumePath, args.get("--series"));
  if (fromSession) {
    if (args.has("--raw")) session.volume.raw = parseRawDescriptor(args.get("--raw"));
    if (args.has("--dataset")) session.volume.dataset = args.get("--dataset");
  }
  if (args.has("--time")) session.volume.time = timeOption(args);
  if (args.has("--channel"))
    session.volume.channel = static_cast<std::size_t>(args.integer("--channel", 0, 0, 4095));
  if (args.has("--value-range")) {
    const std::string r = args.get("--value-range");
    if (r != "step" && r != "all-steps")
      fail("--value-range = '", r, "', must be step or all-steps");
    session.volume.valueRange = r == "step" ? ValueRange::Step : ValueRange::AllSteps;
  }

  // Load.
  const auto tLoad = Clock::now();
  LoadOptions lo = session.volume.loadOptions();
  Volume volume;
  {
    ProgressBar bar("loading");
    lo.progress = bar.callback();
    volume = loadVolume(volumePath, lo);
  }
  const double loadMs = msSince(tLoad);
  for (const auto& n : volume.notes()) err << "note: " << n << "\n";

  // A series' range over all its steps, as the window's "Range over all steps" computes it.
  std::optional<ValueSpan> span;
  if (session.volume.valueRange == ValueRange::AllSteps) {
    LoadOptions all = session.volume.loadOptions();
    all.time.reset();
    const TimeSeriesInfo series = describeTimeSeries(volumePath, all);
    if (series.steps > 1) {
      ProgressBar bar("range over all steps");
      const SeriesRange r = seriesRange(volumePath, all, series.steps, bar.callback());
      span = ValueSpan{r.lo, r.hi};
    }
  }
  const RenderCommandOptions options = applyRenderOptions(args, volume, fromSession, session, span);
  const FrameParams& f = session.frame;
  const int repeat = options.repeat;
  const int leafSize = options.leafSize;
  const KernelKind kernel = options.kernel;
  if (options.simdTarget != 0) forceSimdTarget(options.simdTarget);
  const SampleSpacing spacing = sampleSpacing(f, volume);
  if (spacing.raised) err << "note: " << stepRaisedNote(f, spacing) << "\n";

  // Prepare (BVH and tables) and render.
  const auto tPrepare = Clock::now();
  std::unique_ptr<FastRenderer> fast;
  if (session.renderer == RendererKind::Fast) {
    ProgressBar bar("building the BVH");
    fast = std::make_unique<FastRenderer>(volume, leafSize, bar.callback());
  }
  double prepareMs = msSince(tPrepare);
  if (args.has("--turntable"))
    return turntable(args, session, volume, fast.get(), kernel, output, err);
  std::vector<double> times;
  Image image;
  RenderStats stats;
  FastStats fastStats;
  for (int r = 0; r < repeat; ++r) {
    ProgressBar bar(repeat > 1 ? format("rendering ", r + 1, "/", repeat)
                               : std::string("rendering"));
    if (fast) {
      const auto t = Clock::now();
      fast->render(f, image, &fastStats, {.bvh = !args.has("--no-bvh"), .kernel = kernel});
      times.push_back(msSince(t) - fastStats.tablesMs);
      prepareMs += fastStats.tablesMs;
      stats.rays = fastStats.rays;
      stats.samples = fastStats.samples;
    } else {
      image = renderReference(volume, f, &stats, bar.callback());
      times.push_back(stats.ms);
    }
  }
  std::sort(times.begin(), times.end());
  const double renderMs = times[times.size() / 2];
  const char* rendererName = rendererKindName(session.renderer);

  // A mapped file cut short or rewritten while rendering: the image is not the file's.
  if (const std::string problem = volume.fileProblem(); !problem.empty()) fail(problem);
  ImageWriteOptions wo = writeOptionsFor(args, session);
  const bool scalarFallback = fast && kernel == KernelKind::Simd && !fast->simdKernels();
  if (scalarFallback) err << "note: " << scalarFallbackNote(volume) << "\n";
  const std::string kernelName =
      kernel == KernelKind::Simd && !scalarFallback ? simdTargetName() : std::string("scalar");
  if (fast) wo.metadata.emplace_back("simd", kernelName);
  writeImage(image, output, wo);
  if (args.has("--save-session")) {
    Session toSave = session;
    const std::string sp = args.get("--save-session");
    toSave.volume.path = volumePath == kBuiltinSamplePath
                             ? volumePath
                             : std::filesystem::absolute(volumePath).lexically_normal().string();
    saveSession(toSave, sp);
  }

  if (args.has("--stats")) {
    nlohmann::json j;
    j["renderer"] = rendererName;
    j["width"] = f.width;
    j["height"] = f.height;
    j["step"] = f.sampling.step;
    // The step raised to the floor of docs/rendering-model.md, section 8, or the step itself.
    j["step_used"] = spacing.step;
    j["step_raised"] = spacing.raised;
    j["mode"] = renderModeName(f.mode);
    j["clipped"] = f.clip.active();
    j["load_ms"] = loadMs;
    j["prepare_ms"] = prepareMs;
    j["render_ms"] = renderMs;
    j["render_ms_min"] = times.front();
    j["repeat"] = repeat;
    j["rays"] = stats.rays;
    j["samples"] = stats.samples;
    j["threads"] = f.threads;
    j["output"] = output;
    if (fast) {
      j["simd"] = kernelName;  // what marched the samples
      j["scalar_fallback"] = scalarFallback;
      j["leaf_size"] = leafSize;
      j["bvh_build_ms"] = fast->bvh().buildMs();
      j["bvh_bytes"] = fast->bvh().bytes();  // the tree, the leaf slabs and blocks
      j["bvh_node_bytes"] = fast->bvh().nodeBytes();
      j["tables_ms"] = fastStats.tablesMs;
      j["samples_skipped"] = fastStats.samplesSkipped;
      j["nodes_visited"] = fastStats.nodesVisited;
      j["nodes_empty"] = fastStats.nodesEmpty;
      j["leaves_marched"] = fastStats.leavesMarched;
      j["segments_constant"] = fastStats.segmentsConstant;
      j["rays_terminated"] = fastStats.raysTerminated;
    }
    out << j.dump() << "\n";
  } else {
    err << "wrote " << output << " (" << f.width << "x" << f.height << ", " << std::fixed
        << std::setprecision(1) << renderMs << " ms)\n";
  }
  return 0;
}

int cmdCompare(const std::vector<std::string>& argv, std::ostream& out) {
  if (wantsHelp(argv)) {
    out << kCompareHelp;
    return 0;
  }
  Args args(argv, "compare", {"--max-abs"}, {"--json"});
  if (args.positional().size() != 2)
    fail("voxplore compare: give two images A B (see voxplore compare --help)");
  const Image a = readImage(args.positional()[0]);
  const Image b = readImage(args.positional()[1]);
  const ImageError e = compareImages(a, b);
  if (args.has("--json")) {
    nlohmann::json j;
    j["rmse"] = e.rmse;
    j["psnr"] = std::isfinite(e.psnr) ? nlohmann::json(e.psnr) : nlohmann::json("inf");
    j["max_abs"] = e.maxAbs;
    j["width"] = a.width;
    j["height"] = a.height;
    out << j.dump() << "\n";
  } else {
    out << std::setprecision(6) << "RMSE " << e.rmse << "  PSNR "
        << (std::isfinite(e.psnr) ? format(std::fixed, std::setprecision(2), e.psnr)
                                  : std::string("inf"))
        << " dB  max abs " << e.maxAbs << "\n";
  }
  if (args.has("--max-abs") && e.maxAbs > args.number("--max-abs", 0)) return 1;
  return 0;
}

int cmdGenerate(const std::vector<std::string>& argv, std::ostream& out, std::ostream& err) {
  if (wantsHelp(argv)) {
    out << kGenerateHelp;
    return 0;
  }
  Args args(argv, "generate", {"--size", "--type", "-o", "--output", "--seed"}, {});
  if (args.positional().size() != 1)
    fail("voxplore generate: give one KIND (see voxplore generate --help)");
  const ProceduralKind kind = parseProceduralKind(args.positional()[0]);
  const std::string output = args.has("-o") ? args.get("-o") : args.get("--output");
  if (output.empty()) fail("voxplore generate: give the output file with -o OUT.nrrd");
  if (!args.has("--size")) fail("voxplore generate: give --size N or NXxNYxNZ");
  const std::string s = args.get("--size");
  Dims dims;
  if (s.find('x') == std::string::npos) {
    const int n = args.integer("--size", 0, 1, 1 << 20);
    dims = {n, n, n};
  } else {
    RawDescriptor d = parseRawDescriptor(s + ":uint8");
    dims = d.dims;
  }
  const VoxelType type = parseVoxelType(args.get("--type", "uint8"), "--type");
  if (type == VoxelType::Int16) fail("--type = 'int16', must be uint8, uint16 or float32");
  const double seed = args.number("--seed", 1);
  if (seed < 0 || seed != std::floor(seed)) fail("--seed must be a whole number >= 0");
  const auto t = Clock::now();
  {
    ProgressBar bar("generating");
    generateToNrrd(kind, dims, type, output, static_cast<std::uint64_t>(seed), bar.callback());
  }
  err << "wrote " << output << " (" << dims[0] << "x" << dims[1] << "x" << dims[2] << " "
      << voxelTypeName(type) << ", " << std::fixed << std::setprecision(0) << msSince(t)
      << " ms)\n";
  return 0;
}

}  // namespace

/// Takes a global `--memory-budget SIZE` (e.g. 8G, 512M) out of the arguments.
std::vector<std::string> takeMemoryBudget(std::vector<std::string> args) {
  setMemoryBudget(0);  // each run starts from the default
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string value;
    if (args[i] == "--memory-budget" && i + 1 < args.size()) {
      value = args[i + 1];
      args.erase(args.begin() + static_cast<std::ptrdiff_t>(i),
                 args.begin() + static_cast<std::ptrdiff_t>(i) + 2);
    } else if (args[i].rfind("--memory-budget=", 0) == 0) {
      value = args[i].substr(16);
      args.erase(args.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      continue;
    }
    double scale = 1;
    std::string number = value;
    if (!number.empty()) {
      const char unit = static_cast<char>(std::toupper(static_cast<unsigned char>(number.back())));
      const double units[] = {1024.0, 1048576.0, 1073741824.0, 1099511627776.0};
      const char* names = "KMGT";
      if (const char* at = std::strchr(names, unit); at && unit) {
        scale = units[at - names];
        number.pop_back();
      }
    }
    const auto v = parseDouble(number);
    if (!v || !(*v > 0) || !std::isfinite(*v))
      fail("--memory-budget = '", value, "' must be a size such as 8G, 512M or 1000000000");
    if (!(*v * scale < 0x1p63))  // found by fuzz_cli: larger values overflowed the conversion
      fail("--memory-budget = '", value, "' is larger than 8 EiB");
    setMemoryBudget(static_cast<std::uint64_t>(*v * scale));
    --i;
  }
  return args;
}

bool isCommand(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--memory-budget") {
      ++i;
      continue;
    }
    if (a.rfind("--memory-budget=", 0) == 0) continue;
    for (const char* c :
         {"info", "render", "compare", "generate", "bench", "help", "--help", "-h", "--version"})
      if (a == c) return true;
    return false;
  }
  return false;
}

int run(const std::vector<std::string>& argsIn, std::ostream& out, std::ostream& err) {
  try {
    const std::vector<std::string> args = takeMemoryBudget(argsIn);
    if (args.empty()) {
      out << kUsage;
      return 0;
    }
    const std::string& cmd = args[0];
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      out << kUsage;
      return 0;
    }
    if (cmd == "--version") {
      out << "voxplore " << VOXPLORE_VERSION << "\n";
      return 0;
    }
    if (cmd == "info") return cmdInfo(rest, out);
    if (cmd == "render") return cmdRender(rest, out, err);
    if (cmd == "compare") return cmdCompare(rest, out);
    if (cmd == "generate") return cmdGenerate(rest, out, err);
    if (cmd == "bench") return cmdBench(rest, out, err);
    fail("unknown command '", cmd, "' (see voxplore --help)");
  } catch (const Error& e) {
    err << "voxplore: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    err << "voxplore: out of memory\n";
    return 2;
  } catch (const std::exception& e) {
    err << "voxplore: internal error: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace voxplore::cli
