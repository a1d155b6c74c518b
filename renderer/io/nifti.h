// NIfTI-1 volumes: `.nii`, `.nii.gz` and `.hdr`/`.img` pairs, either endian; datatypes uint8,
// int16, uint16, float32 stored as is; int8, int32, uint32, int64, uint64, float64 converted.
// pixdim gives the spacing, scl_slope/scl_inter the data units, vox_offset the data start.
// An axis-aligned sform (or qform) gives the origin; a negative axis is flipped into place.
#pragma once

#include <string>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// Reads a NIfTI-1 file; validates the header before allocating; throws Error with one sentence.
/// A 4D file (dim[0] = 4, dim[4] = T; higher dims count on as more steps) holds time steps:
/// `time` chooses one, and only its bytes are read (gzip: the steps before it inflated and
/// dropped).
Volume readNifti(const std::string& path, const Progress& progress = {}, std::size_t time = 0);
/// The header only (dims, type, spacing), with readNifti's header checks; the voxel data
/// (its size, a missing .img) is not checked.
VolumeHeader probeNifti(const std::string& path);

/// True when the file (gunzipped if needed) has a NIfTI-1 header.
bool isNiftiFile(const std::string& path);

}  // namespace voxplore
