// The bench's scenes: generated fields, the MRI of a data folder, and the large volumes it
// generates once into a cache folder on disk (and deletes with --clean).
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>

#include "core/transfer_function.h"
#include "core/volume.h"

namespace voxplore::cli {

class Args;

/// A scene: its volume, the transfer function the bench shows it with, and its load time.
struct SceneDef {
  std::string name;
  std::unique_ptr<Volume> volume;
  TransferFunction tf;
  double loadMs = 0;
  double step = 0.5;  ///< the step the bench's frames sample (--step)
};

/// ch2better.nii.gz in `dataDir` or a shared/data folder above the working directory.
std::optional<std::string> findMri(const std::string& dataDir);

/// The scene `name` (throws Error for an unknown one or a missing MRI); cached scenes are
/// generated into the cache folder (--cache) on first use.
SceneDef makeScene(const std::string& name, const Args& args, std::ostream& err);

/// `voxplore bench --clean`: deletes the scenes the bench generated into its cache folder.
int cleanCache(const Args& args, std::ostream& out);

}  // namespace voxplore::cli
