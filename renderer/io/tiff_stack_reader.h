// Image stacks through OpenImageIO: a multi-page TIFF (one page per z slice) or a folder of
// numbered 2D slices (.tif/.tiff/.png).
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "core/volume.h"
#include "io/volume_header.h"

namespace voxplore {

/// Reads a multi-page TIFF (page k = slice z = k) or a folder of numbered 2D slices (TIFF or
/// PNG, natural order of the file names so slice2 < slice10; hidden files are skipped).
/// Grayscale only: uint8, uint16, int16, float32 kept as they are; int8 -> int16, and
/// half/float64/uint32/int32 -> float32 with a note. Spacing is 1 (TIFF resolution is not
/// trusted), origin 0. Every page's size and type is checked before the volume is allocated;
/// a mismatch names the offending slice, an RGB slice is refused ("a.tif: 3 channels, must be
/// 1 (grayscale)"), a truncated or corrupt file is an Error. Progress after each slice;
/// returning false throws Error("loading cancelled").
///
/// OME-TIFF: a multi-page TIFF whose first page's ImageDescription is OME-XML (io/ome_xml.h)
/// gives its spacing in micrometres from PhysicalSizeX/Y/Z; with SizeC > 1 its pages are taken
/// for one channel (`channel`, default 0) of time point 0 by DimensionOrder, or, when a page
/// interleaves the channels (samples per pixel > 1), that sample of every page. A TIFF of
/// interleaved samples without OME-XML needs `channel`.
Volume readTiffStack(const std::string& pathOrFolder, const Progress& progress = {},
                     std::optional<std::size_t> channel = std::nullopt);
/// The stack's size and type, with readTiffStack's consistency checks, without reading pixels.
VolumeHeader probeTiffStack(const std::string& pathOrFolder,
                            std::optional<std::size_t> channel = std::nullopt);

/// True for a folder that holds at least one .tif/.tiff/.png file (case-insensitive).
bool isImageStackFolder(const std::string& path);

}  // namespace voxplore
