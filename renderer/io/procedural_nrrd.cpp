#include "io/procedural_nrrd.h"

#include "io/nrrd.h"

namespace voxplore {

void generateToNrrd(ProceduralKind kind, const Dims& dims, VoxelType type, const std::string& path,
                    std::uint64_t seed, const Progress& progress) {
  checkedVolumeBytes(dims, voxelSize(type), "generated volume");
  writeNrrdStreamed(path, dims, type, {1, 1, 1}, {0, 0, 0}, [&](const VoxelSink& sink) {
    generateSlabs(kind, dims, type, seed, sink, progress);
  });
}

}  // namespace voxplore
