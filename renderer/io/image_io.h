// Image files through OpenImageIO: rendered images out (PNG 8-bit, TIFF 16-bit, EXR float) and
// any OIIO-readable image in, with the export conversion of docs/rendering-model.md, section 3.
#pragma once

#include <cstdint>
#include <glm/vec4.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/image.h"

namespace voxplore {

struct ImageWriteOptions {
  /// Premultiplied background colour that opaque 8/16-bit files are composited over.
  glm::vec4 background{0, 0, 0, 0};
  /// 8/16-bit: write RGBA with straight alpha (rgb = C/A, alpha = A) instead of compositing
  /// over the background into RGB.
  bool transparent = false;
  /// Scene parameters. Each pair is stored as the string attribute "voxplore:<key>" (PNG text
  /// chunks, EXR header). When a key "description" is given, "ImageDescription" holds its value
  /// followed by one line "voxplore:<key>=<value>" per other pair (newlines and backslashes in
  /// values escaped as \n and \\). TIFF keeps no custom attributes, so a TIFF always gets that
  /// ImageDescription when there is any metadata; readImageAttribute reads it back.
  std::vector<std::pair<std::string, std::string>> metadata;
};

/// Writes by extension (case-insensitive): .png (8-bit), .tif/.tiff (16-bit), .exr (float
/// premultiplied RGBA, values kept as they are). 8/16-bit values are linear, no sRGB encoding:
/// opaque: RGB = clamp(round(max * (C + (1 - A) * background.rgb))); transparent: RGBA with
/// straight colour C/A (0 where A = 0) and alpha A. NaN quantises to 0.
/// Atomic (core/atomic_file.h): every byte the encoder writes is checked and the file replaces
/// the target only whole. Throws Error with one sentence on failure ("out.bmp: unsupported image
/// format, use .png, .tif or .exr"; "out.png: cannot write (No space left on device); the
/// earlier file is unchanged").
void writeImage(const Image& image, const std::string& path, const ImageWriteOptions& options = {});

/// Quantises a value in [0, 1] to [0, maxv], rounding to nearest; NaN -> 0. The 8/16-bit
/// export (and the application's display) of channel c: quantise(C + (1 - A) * background, max).
std::uint32_t quantise(float x, float maxv);

/// Reads any image OIIO can read (first subimage) into premultiplied linear float RGBA.
/// 8/16-bit (and other integer) files are scaled to [0, 1] without sRGB decoding; float files
/// keep their values. RGB files get alpha 1; straight (unassociated) alpha is premultiplied;
/// grayscale is replicated to RGB. Throws Error with one sentence on failure.
Image readImage(const std::string& path);

/// The metadata attribute `name` of an image file as a string (e.g. "voxplore:camera",
/// "ImageDescription"), or "" when absent. "voxplore:<key>" attributes missing from the file's
/// own attributes (TIFF) are looked up in the ImageDescription written by writeImage.
/// Throws Error when the file cannot be opened.
std::string readImageAttribute(const std::string& path, const std::string& name);

}  // namespace voxplore
