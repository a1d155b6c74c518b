// NRRD volumes: `.nrrd` (attached) and `.nhdr` (detached) headers, raw and gzip encodings,
// either endian, all scalar types (int8/int32/float64 etc. converted with a note).
#pragma once

#include <cstddef>
#include <functional>
#include <glm/mat3x3.hpp>
#include <string>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// Reads a NRRD file; validates every field before allocating; throws Error with one sentence.
/// A 4D file (`dimension: 4`, time the fourth axis) holds time steps: `time` chooses one, and
/// only its bytes are read (raw: a seek; gzip: the steps before it inflated and dropped).
Volume readNrrd(const std::string& path, const Progress& progress = {}, std::size_t time = 0);
/// The header only (dims, type, spacing, time steps), with readNrrd's header checks; the voxel
/// data is not read or size-checked.
VolumeHeader probeNrrd(const std::string& path);

/// The header of an attached little-endian NRRD (ending with its blank line), `encoding` "raw"
/// or "gzip"; space directions are the direction matrix's columns times the spacing, in the
/// patient space when `axes` names one.
std::string nrrdHeader(const Dims& dims, VoxelType type, glm::dvec3 spacing, glm::dvec3 origin,
                       const std::string& encoding = "raw",
                       const glm::dmat3& direction = glm::dmat3(1.0),
                       PatientAxes axes = PatientAxes::None);

/// Writes a whole volume as an attached NRRD, raw or gzip encoding; atomic, every write checked
/// (core/atomic_file.h). Throws Error with one sentence on failure.
void writeNrrd(const Volume& volume, const std::string& path, bool gzip = false);

/// Takes the next run of voxel bytes (x fastest, little-endian) of a streamed volume.
using VoxelSink = std::function<void(const void* bytes, std::size_t n)>;

/// Writes an attached raw little-endian NRRD whose voxels `produce` hands to the sink it is
/// given, in order and in runs of any size, so a volume of several GB needs little memory.
/// Atomic, every write checked (core/atomic_file.h): the file appears only whole. Throws Error
/// when the runs do not add up to the volume, on any write failure, or whatever `produce`
/// throws (cancelled generation); no file is left then, and an earlier one stays as it was.
void writeNrrdStreamed(const std::string& path, const Dims& dims, VoxelType type,
                       glm::dvec3 spacing, glm::dvec3 origin,
                       const std::function<void(const VoxelSink&)>& produce);

}  // namespace voxplore
