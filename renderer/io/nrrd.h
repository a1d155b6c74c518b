// NRRD volumes: `.nrrd` (attached) and `.nhdr` (detached) headers, raw and gzip encodings,
// either endian, all scalar types (int8/int32/float64 etc. converted with a note).
#pragma once

#include <iosfwd>
#include <string>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// Reads a NRRD file; validates every field before allocating; throws Error with one sentence.
Volume readNrrd(const std::string& path, const Progress& progress = {});
/// The header only (dims, type, spacing), with readNrrd's header checks; the voxel data is
/// not read or size-checked.
VolumeHeader probeNrrd(const std::string& path);

/// Writes the header of an attached little-endian NRRD (ends with the blank line); the caller
/// streams nx*ny*nz voxels of `type` after it (raw) or a gzip stream (encoding "gzip").
void writeNrrdHeader(std::ostream& out, const Dims& dims, VoxelType type, glm::dvec3 spacing,
                     glm::dvec3 origin, const std::string& encoding = "raw");

/// Writes a whole volume as an attached NRRD, raw or gzip encoding; atomic (temp + rename).
void writeNrrd(const Volume& volume, const std::string& path, bool gzip = false);

}  // namespace voxplore
