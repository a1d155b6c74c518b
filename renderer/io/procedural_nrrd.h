// Procedural volumes streamed to NRRD files: the one place where procedural/ (which knows no
// file format) meets a file writer, so io/ depends on procedural/ and never the other way.
#pragma once

#include <cstdint>
#include <string>

#include "core/volume.h"
#include "procedural/procedural.h"

namespace voxplore {

/// Streams the volume to an attached little-endian raw NRRD file (spacing 1, origin 0) slab by
/// slab (generateSlabs: at most ~64 MB of voxels in memory at once, so several-GB volumes work).
/// Atomic, every write checked (core/atomic_file.h); progress after each slab. Cancel throws
/// Error("generation cancelled"); then, as on any other error, no file is left and an earlier
/// file of that name stays as it was.
void generateToNrrd(ProceduralKind kind, const Dims& dims, VoxelType type, const std::string& path,
                    std::uint64_t seed = 1, const Progress& progress = {});

}  // namespace voxplore
