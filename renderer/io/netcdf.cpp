// The NetCDF reader's entry points: the lock every libnetcdf call holds, and for NetCDF-4 files
// (libhdf5 underneath) the metadata walked and the voxels read in forked children, as the HDF5
// reader does (io/isolate.h).
#include "io/netcdf.h"

#include <cstdlib>
#include <cstring>
#include <mutex>

#include "core/error.h"
#include "core/file_info.h"
#include "io/file_util.h"
#include "io/hdf5_reader.h"
#include "io/isolate.h"
#include "io/netcdf_internal.h"
#include "io/volume_ops.h"

namespace voxplore {

using namespace netcdfdetail;

namespace {

/// Whether NetCDF-4 files are read in forked children; fuzzing wants faults in-process (the same
/// switch as the HDF5 reader's).
bool isolateNetcdf4() {
  static const bool inProcess = std::getenv("VOXPLORE_HDF5_IN_PROCESS") != nullptr;
  return !inProcess;
}

IsolatedCall isolatedCall(const std::string& name, const char* what) {
  return libraryCall(name, "the NetCDF library", format("this file's ", what));
}

/// A NetCDF-4 file's metadata walked in a forked child first: libhdf5 1.10 can fault on damaged
/// metadata. The caller holds hdf5Mutex.
void checkMetadataInChild(const std::string& path, const std::string& name,
                          const std::function<void(double)>& report = {}) {
  if (!isolateNetcdf4() || isClassicNetcdfFile(path)) return;
  const auto walk = [&](const PostProgress& post) {
    try {
      NcFile f(path, name);
      post(0.0);
      const std::vector<VarRef> vars = allVariables(f);
      for (std::size_t i = 0; i < vars.size() && i < 64; ++i) {
        const VarShape s = varShape(f, vars[i]);
        if (isVolumeVariable(s)) {
          describeVariable(f, vars[i], s);
          makePlan(f, vars[i].name, std::nullopt);
        }
        post(0.0);
      }
    } catch (...) {
      // Errors are the process's own walk to report; only a fault matters here.
    }
  };
  checkFileInChild("netcdf", path, walk, report, isolatedCall(name, "metadata"));
}

std::vector<NetcdfVariableInfo> listOpen(const NcFile& f) {
  std::vector<NetcdfVariableInfo> out;
  for (const VarRef& v : allVariables(f)) {
    const VarShape s = varShape(f, v);
    if (isVolumeVariable(s)) out.push_back(describeVariable(f, v, s));
  }
  return out;
}

/// Allocates the plan's volume with its notes.
Volume planVolume(const ReadPlan& plan, Volume::Storage storage) {
  Volume volume(plan.dims, plan.target, plan.spacing, plan.origin, storage);
  volume.notes() = plan.notes;
  if (plan.hasTime)
    volume.notes().push_back(format("time step ", plan.time, " of ", plan.timeSteps, " read"));
  return volume;
}

/// Flips descending axes into place and finalizes (missing voxels replaced and counted).
void finish(Volume& volume, const ReadPlan& plan) {
  for (int a = 0; a < 3; ++a)
    if (plan.flip[static_cast<std::size_t>(a)]) flipAxis(volume, a);
  volume.finalize(missingValues(plan));
}

}  // namespace

bool isClassicNetcdfFile(const std::string& path) {
  try {
    const auto head = readHead(path, 4);
    return head.size() == 4 && std::memcmp(head.data(), "CDF", 3) == 0 &&
           (head[3] == 1 || head[3] == 2 || head[3] == 5);
  } catch (...) {
    return false;
  }
}

std::vector<NetcdfVariableInfo> listNetcdfVariables(const std::string& path) {
  const std::string name = baseName(path);
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  checkMetadataInChild(path, name);
  NcFile f(path, name);
  return listOpen(f);
}

VolumeHeader probeNetcdf(const std::string& path, const std::string& variable,
                         std::optional<std::size_t> time) {
  const std::string name = baseName(path);
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  checkMetadataInChild(path, name);
  NcFile f(path, name);
  return planHeader(makePlan(f, variable, time));
}

Volume readNetcdf(const std::string& path, const std::string& variable,
                  std::optional<std::size_t> time, const Progress& progress) {
  const std::string name = baseName(path);
  Volume volume;
  ReadPlan plan;
  {
    std::unique_lock<std::mutex> lock(hdf5Mutex());
    const auto report = progressOutsideLock(lock, progress);
    checkMetadataInChild(path, name, report);
    NcFile f(path, name);
    plan = makePlan(f, variable, time);
    const bool isolated = isolateNetcdf4() && !f.classic();
    volume = planVolume(plan, isolated ? Volume::Storage::Shared : Volume::Storage::Private);
    const auto read = [&](const std::function<void(double)>& post) {
      readVoxels(f, plan, volume, post);
    };
    IsolatedCall call = isolatedCall(name, "data");
    call.stallTimeout = std::max<std::chrono::milliseconds>(
        kDefaultStallTimeout, std::chrono::seconds((stagingBytes(plan) + (16u << 20)) >> 22));
    if (!isolated || !runIsolated([&](const PostProgress& post) { read(post); }, report, call))
      read(report);
  }
  finish(volume, plan);
  volume.source = path;
  return volume;
}

std::vector<NetcdfVariableInfo> listNetcdfVariablesInMemory(const std::string& name,
                                                            const void* data, std::size_t size) {
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  NcFile f(name, name, data, size);
  return listOpen(f);
}

Volume readNetcdfInMemory(const std::string& name, const void* data, std::size_t size,
                          const std::string& variable, std::optional<std::size_t> time) {
  Volume volume;
  ReadPlan plan;
  {
    std::lock_guard<std::mutex> lock(hdf5Mutex());
    NcFile f(name, name, data, size);
    plan = makePlan(f, variable, time);
    volume = planVolume(plan, Volume::Storage::Private);
    readVoxels(f, plan, volume, [](double) {});
  }
  finish(volume, plan);
  volume.source = name;
  return volume;
}

}  // namespace voxplore
