// MetaImage volumes, the format of ITK and 3D Slicer: a `.mhd` text header with its data in
// separate files (one, one per slice listed with LIST, or named by a printf pattern), or a
// `.mha` with the data after the header. Binary data only, raw or zlib-compressed, either byte
// order, every MET_ scalar type (int8, 32- and 64-bit integers and float64 converted with a
// note), 2D images as volumes of depth 1, 4D headers whose fourth size is 1. TransformMatrix
// places the grid: axes flipped and a rotation (docs/rendering-model.md, section 1).
#pragma once

#include <string>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// Reads a MetaImage file; validates every field before allocating; throws Error with one
/// sentence naming the file and the field.
Volume readMetaImage(const std::string& path, const Progress& progress = {});
/// The header only, with readMetaImage's checks (the data files must exist; their sizes are
/// checked by the load).
VolumeHeader probeMetaImage(const std::string& path);

/// True when the start of a file reads as a MetaImage header (an "ObjectType = Image" or
/// "NDims = " line first), for files whose extension does not tell.
bool looksLikeMetaImage(const std::string& head);

}  // namespace voxplore
