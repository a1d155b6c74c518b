#include "io/hdf5_reader.h"

#include <hdf5.h>

#include <cstdlib>
#include <functional>
#include <optional>

#include "core/error.h"
#include "io/hdf5_internal.h"
#include "io/isolate.h"

namespace voxplore {

std::mutex& hdf5Mutex() {
  static std::mutex mutex;
  return mutex;
}

namespace hdf5detail {

/// Whether libhdf5 runs in forked children (isolate.h). Fuzzing (tests/fuzz/run_fuzzers.sh)
/// wants its faults in-process, where libFuzzer sees them; a fork of an ASan process per input
/// also made fuzzing 50x slower.
bool isolateHdf5() {
  static const bool inProcess = std::getenv("VOXPLORE_HDF5_IN_PROCESS") != nullptr;
  return !inProcess;
}

}  // namespace hdf5detail

using namespace hdf5detail;  // the reader's own internals (io/hdf5_internal.h)

namespace {

/// Re-acquires a lock when leaving a scope, also when unwinding.
struct Relock {
  std::unique_lock<std::mutex>& lock;
  ~Relock() { lock.lock(); }
};

/// Debian 12's libhdf5 (1.10.8) can crash the process on damaged metadata (a NULL read inside
/// H5Lvisit, found by fuzz_hdf5). So before the process itself walks a file's metadata, a forked
/// child walks it the same way — every dataset, its type, shape, filters and spacing attributes —
/// and a child killed by a signal turns into one sentence (checkFileInChild). The caller holds
/// hdf5Mutex, so no other thread is inside HDF5 when the child is forked, and the child
/// (single-threaded) never locks it.
void checkMetadataInChild(const std::string& path, const std::string& name,
                          const std::function<void(double)>& report = {}) {
  if (!isolateHdf5()) return;
  // Each step posts (fraction 0: the voxels are still to come), so that only a step that
  // hangs inside libhdf5 counts as a stall.
  const auto walk = [&](const PostProgress& post) {
    try {
      silenceHdf5();
      Hid file = openFile(path, name);
      post(0.0);
      const auto datasets = collectDatasets(file.get(), name);
      post(0.0);
      for (std::size_t i = 0; i < datasets.size() && i < 64; ++i) {
        Hid ds = openDataset(file.get(), datasets[i].path, name);
        Hid type(H5Dget_type(ds.get()), H5Tclose);
        if (type.valid()) describeType(type.get());
        readSpacing(file.get(), ds.get(), datasets[i].path, name);
        post(0.0);
      }
    } catch (...) {
      // Errors are the process's own walk to report; only a fault matters here.
    }
  };
  checkFileInChild("hdf5", path, walk, report,
                   libraryCall(name, "the HDF5 library", "this file's metadata"));
}

}  // namespace

bool isHdf5File(const std::string& path) {
  try {
    return findSignature(path, nullptr) == Signature::Present;
  } catch (...) {
    return false;
  }
}

std::vector<Hdf5DatasetInfo> listHdf5Datasets(const std::string& path) {
  const std::string name = baseName(path);
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  checkMetadataInChild(path, name);
  silenceHdf5();
  Hid file = openFile(path, name);
  return collectDatasets(file.get(), name);
}

VolumeHeader probeHdf5(const std::string& path, const std::string& dataset) {
  const std::string name = baseName(path);
  std::lock_guard<std::mutex> lock(hdf5Mutex());
  checkMetadataInChild(path, name);
  silenceHdf5();
  Hid file = openFile(path, name);
  const std::string dsPath = chooseDataset(file.get(), dataset, name);
  Hid ds = openDataset(file.get(), dsPath, name);
  const std::optional<Hdf5DatasetInfo> info = describeDataset(ds.get(), dsPath);
  if (!info)
    fail(name, ": dataset ", dsPath, " is not a 3D numeric dataset (nor a 4D one: time, z, y, x)");
  if (info->timeSteps == 0)
    fail(name, ": dataset ", dsPath, " has no time steps (its first size is 0)");
  {
    Hid space(H5Dget_space(ds.get()), H5Sclose);
    Hid dcpl(H5Dget_create_plist(ds.get()), H5Pclose);
    if (!space.valid() || !dcpl.valid())
      fail(name, ": dataset ", dsPath, " has unreadable storage", hdf5Detail());
    checkShapeAndChunks(space.get(), dcpl.get(),
                        format(name, ": dataset ", dsPath));  // as readHdf5 does
  }
  Hid type(H5Dget_type(ds.get()), H5Tclose);
  if (!type.valid()) fail(name, ": dataset ", dsPath, " has an unreadable datatype", hdf5Detail());
  VolumeHeader h;
  h.format = "HDF5";
  h.dims = info->dims;
  h.fileType = info->type;
  h.storedAs = describeType(type.get()).target;
  h.spacing = readSpacing(file.get(), ds.get(), dsPath, name);
  h.compressed = !info->compression.empty();
  h.timeSteps = info->timeSteps;
  checkedVolumeBytes(h.dims, voxelSize(h.storedAs), name);  // refused as readHdf5 refuses it
  return h;
}

std::function<void(double)> progressOutsideLock(std::unique_lock<std::mutex>& lock,
                                                const Progress& progress) {
  return [&lock, progress](double fraction) {
    if (!progress) return;
    bool keepGoing = true;
    {
      lock.unlock();
      Relock relock{lock};
      keepGoing = progress(fraction);
    }
    if (!keepGoing) fail("loading cancelled");
  };
}

Volume readHdf5(const std::string& path, const std::string& dataset, const Progress& progress,
                std::size_t time) {
  Volume volume;
  {
    std::unique_lock<std::mutex> lock(hdf5Mutex());
    const auto report = progressOutsideLock(lock, progress);
    checkMetadataInChild(path, baseName(path), report);
    silenceHdf5();
    volume = readLocked(path, dataset, time, report);
  }
  volume.finalize();
  volume.source = path;
  return volume;
}

}  // namespace voxplore
