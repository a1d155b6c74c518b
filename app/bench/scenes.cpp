#include "bench/scenes.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <ostream>
#include <vector>

#include "cli_args.h"
#include "core/error.h"
#include "core/timing.h"
#include "io/procedural_nrrd.h"
#include "io/volume_io.h"
#include "procedural/procedural.h"
#include "progress_bar.h"

namespace voxplore::cli {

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

namespace {

/// Where the bench keeps the scenes it generates on disk: --cache, else the user's cache folder.
std::filesystem::path cacheDir(const Args& args) {
  namespace fs = std::filesystem;
  if (args.has("--cache")) return fs::path(args.get("--cache"));
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return fs::path(xdg) / "voxplore" / "bench";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".cache" / "voxplore" / "bench";
  return fs::temp_directory_path() / "voxplore-bench";
}

/// The scenes the bench generates once into its cache folder (what --clean deletes), each
/// shown with the cool-warm preset:
/// - turbulence-1024-u16, 2 GiB of voxels: the kernels' addressing past 2^31 bytes;
/// - mixing-layer-2048, the paper's Richtmyer-Meshkov size (7.5 GB): the load, BVH and
///   TF-table costs of a volume of many gigabytes.
struct CachedScene {
  const char* name;
  ProceduralKind kind;
  Dims dims;
  VoxelType type;
  std::string file() const { return std::string(name) + ".nrrd"; }
};
const CachedScene kCachedScenes[] = {
    {"turbulence-1024-u16", ProceduralKind::Turbulence, {1024, 1024, 1024}, VoxelType::UInt16},
    {"mixing-layer-2048", ProceduralKind::MixingLayer, {2048, 2048, 1920}, VoxelType::UInt8}};

/// The cached scene's file, generated (as voxplore generate does) when it is not there.
std::string cachedScene(const std::filesystem::path& dir, const CachedScene& scene,
                        std::ostream& err) {
  namespace fs = std::filesystem;
  const fs::path path = dir / scene.file();
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return path.string();
  fs::create_directories(dir, ec);
  if (ec) fail("bench: cannot create the cache folder ", dir.string(), ": ", ec.message());
  err << "bench: generating " << path.string() << " (once; voxplore bench --clean deletes it)\n";
  ProgressBar bar("generating");
  generateToNrrd(scene.kind, scene.dims, scene.type, path.string(), 1, bar.callback());
  return path.string();
}

}  // namespace

int cleanCache(const Args& args, std::ostream& out) {
  namespace fs = std::filesystem;
  const fs::path dir = cacheDir(args);
  int removed = 0;
  for (const CachedScene& scene : kCachedScenes) {
    const std::string file = scene.file();
    std::error_code ec;
    if (fs::remove(dir / file, ec)) {
      out << "removed " << (dir / file).string() << "\n";
      ++removed;
    } else if (ec) {
      fail("bench: cannot remove ", (dir / file).string(), ": ", ec.message());
    }
  }
  std::error_code ec;
  if (fs::is_directory(dir, ec) && fs::is_empty(dir, ec)) fs::remove(dir, ec);
  if (removed == 0) out << "nothing to remove in " << dir.string() << "\n";
  return 0;
}

SceneDef makeScene(const std::string& name, const Args& args, std::ostream& err) {
  const std::string dataDir = args.get("--data");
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
  } else if (const auto* c = std::find_if(std::begin(kCachedScenes), std::end(kCachedScenes),
                                          [&](const CachedScene& c) { return c.name == name; });
             c != std::end(kCachedScenes)) {
    s.volume = std::make_unique<Volume>(loadVolume(cachedScene(cacheDir(args), *c, err)));
    s.tf = preset("cool-warm", s.volume->minValue(), s.volume->maxValue());
  } else {
    fail("bench: unknown scene '", name, "'");
  }
  s.loadMs = msSince(t);
  return s;
}

}  // namespace voxplore::cli
