#include "series_bench.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <random>

#include "cli_time.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/timing.h"
#include "io/procedural_nrrd.h"
#include "io/time_series.h"
#include "io/volume_io.h"
#include "render/fast_renderer.h"

namespace voxplore::cli {

namespace fs = std::filesystem;

namespace {

/// The window's target: a step of a 256^3 series on screen within half a second.
constexpr double kStepTargetMs = 500;

/// A folder of generated numbered files, removed when it goes.
struct GeneratedSeries {
  fs::path folder;
  GeneratedSeries(std::size_t steps, std::int64_t n, std::ostream& err) {
    std::random_device rd;
    folder = fs::temp_directory_path() / ("voxplore-series-" + std::to_string(rd()));
    fs::create_directories(folder);
    for (std::size_t t = 0; t < steps; ++t) {
      err << "bench: generating step " << t + 1 << "/" << steps << "\n";
      char name[32];
      std::snprintf(name, sizeof name, "step_%04zu.nrrd", t);
      generateToNrrd(ProceduralKind::Turbulence, {n, n, n}, VoxelType::UInt8,
                     (folder / name).string(), t + 1);
    }
  }
  ~GeneratedSeries() {
    std::error_code ec;
    fs::remove_all(folder, ec);
  }
  GeneratedSeries(const GeneratedSeries&) = delete;
  GeneratedSeries& operator=(const GeneratedSeries&) = delete;
};

struct StepTimes {
  std::size_t step = 0;
  double loadMs = 0, histogramMs = 0, bvhMs = 0, frameMs = 0;
  double totalMs() const { return loadMs + histogramMs + bvhMs + frameMs; }
};

std::string fixed(double v) {
  return format(std::fixed, std::setprecision(1), v);
}

}  // namespace

int seriesBench(const Args& args, std::ostream& out, std::ostream& err) {
  std::unique_ptr<GeneratedSeries> generated;
  std::string path = args.get("--series");
  const std::size_t steps = std::size_t(args.integer("--steps", 8, 1, 100000));
  if (path == "generate") {
    generated = std::make_unique<GeneratedSeries>(steps, 256, err);
    path = generated->folder.string();
  }
  // The variable or dataset of a file that holds several (HDF5, NetCDF) and the channel of a
  // multi-channel TIFF stack, as info and render take them.
  LoadOptions base;
  base.dataset = args.get("--dataset");
  if (args.has("--channel"))
    base.channel = static_cast<std::size_t>(args.integer("--channel", 0, 0, 4095));
  const TimeSeriesInfo info = describeTimeSeries(path, base);
  const std::size_t first = timeOption(args).value_or(0);
  if (first >= info.steps)
    fail(baseName(path), ": --time ", first, " is past the last step ", info.steps - 1);
  const std::size_t count = std::min(steps, info.steps - first);
  int size = 512;
  if (args.has("--size")) size = args.integer("--size", 512, 16, 8192);

  // The transfer function and camera of the first step stay, as the window keeps them.
  FrameParams f;
  f.width = f.height = size;
  std::vector<StepTimes> rows;
  for (std::size_t i = 0; i < count; ++i) {
    StepTimes r;
    r.step = first + i;
    LoadOptions o = base;
    o.time = r.step;
    auto t = Clock::now();
    const Volume v = loadVolume(path, o);
    r.loadMs = msSince(t);
    t = Clock::now();
    const Histogram h = v.histogram(256);
    r.histogramMs = msSince(t);
    t = Clock::now();
    FastRenderer renderer(v, kDefaultLeafSize);
    r.bvhMs = msSince(t);
    if (i == 0) {
      f.tf = defaultTransferFunction(v);
      f.camera = fitCamera(v.boxMin(), v.boxMax(), 30, 20, 1.0);
    }
    t = Clock::now();
    Image image;
    renderer.render(f, image);
    r.frameMs = msSince(t);
    rows.push_back(r);
    (void)h;
  }

  const VolumeHeader header = probeVolume(path, base);
  out << "# voxplore bench --series\n\n"
      << baseName(path) << ": " << info.steps << " steps of " << header.dims[0] << " x "
      << header.dims[1] << " x " << header.dims[2] << " " << voxelTypeName(header.storedAs)
      << ", frames " << size << "x" << size << "\n\n"
      << "| step | load ms | histogram ms | BVH ms | first full frame ms | request to frame ms |\n"
      << "| ---: | ---: | ---: | ---: | ---: | ---: |\n";
  std::vector<double> totals;
  for (const StepTimes& r : rows) {
    out << "| " << r.step << " | " << fixed(r.loadMs) << " | " << fixed(r.histogramMs) << " | "
        << fixed(r.bvhMs) << " | " << fixed(r.frameMs) << " | " << fixed(r.totalMs()) << " |\n";
    totals.push_back(r.totalMs());
  }
  std::sort(totals.begin(), totals.end());
  const double medianMs = totals[totals.size() / 2], worstMs = totals.back();
  out << "\nmedian " << fixed(medianMs) << " ms, worst " << fixed(worstMs)
      << " ms from request to first full frame; target <= " << kStepTargetMs
      << " ms a step: " << (worstMs <= kStepTargetMs ? "met" : "not met") << "\n";
  if (args.has("--json")) {
    nlohmann::json j;
    j["series"] = baseName(path);
    j["steps"] = info.steps;
    j["size"] = size;
    for (const StepTimes& r : rows)
      j["rows"].push_back({{"step", r.step},
                           {"load_ms", r.loadMs},
                           {"histogram_ms", r.histogramMs},
                           {"bvh_ms", r.bvhMs},
                           {"frame_ms", r.frameMs},
                           {"total_ms", r.totalMs()}});
    j["median_ms"] = medianMs;
    j["worst_ms"] = worstMs;
    writeFileAtomic(args.get("--json"), j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace voxplore::cli
