// Opening headerless raw files without typing a descriptor: what a raw file's name says about
// its layout ("cranium_256x256x108_int16.raw", "vol_512x512x300_uint16_be.raw"), a layout
// checked against the file's size, and whether a file needs a layout at all (no header format).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "io/raw.h"

namespace voxplore {

/// What a raw file's name says; each part is empty when the name does not say it.
struct RawNameHints {
  std::optional<Dims> dims;
  std::optional<FileType> type;
  std::optional<bool> bigEndian;
};

/// Reads a file name (folders are ignored, case too): three whole numbers joined by x are the
/// dims ("256x256x108"), a word uint8, int8, int16, uint16, int32, uint32, float, float32,
/// float64 or double is the type (optionally with le or be attached, "int16be"), a word le or
/// be the byte order. Words are separated by anything but letters and digits.
RawNameHints rawHintsFromName(const std::string& fileName);

/// A layout held against the size of its file.
struct RawSizeCheck {
  std::uint64_t dataBytes = 0;    ///< dims x type size (0 when that overflows)
  std::uint64_t neededBytes = 0;  ///< header + data
  std::uint64_t fileBytes = 0;
  bool fits = false;    ///< the file holds the header and the data
  std::string message;  ///< one sentence when the sizes differ (why it cannot open, or what
                        ///< the extra bytes are); empty when they are equal
};

/// Checks headerBytes + dims x type size against `fileBytes`.
RawSizeCheck checkRawSize(const RawDescriptor& descriptor, std::uint64_t fileBytes);

/// The header a file of `fileBytes` most likely has in front of voxels of these dims and type:
/// the bytes beyond the data when they are fewer than one z slice of it (a header, not a
/// wrong dimension); nothing when the data does not fit or fills the file.
std::optional<std::uint64_t> guessRawHeaderBytes(const Dims& dims, FileType type,
                                                 std::uint64_t fileBytes);

/// The dims of a cube of voxels of this type that fills the file exactly, if there is one.
std::optional<Dims> guessCubeDims(FileType type, std::uint64_t fileBytes);

/// The layout to offer for a raw file of `fileBytes`: what its name says; where it gives no
/// dims, a cube that fills the file; where it gives no type, the one whose size makes the dims
/// fill the file (uint8, uint16, float32, float64); a header when the file is a little larger
/// (guessRawHeaderBytes); uint8, little endian and spacing 1 where nothing is known.
RawDescriptor suggestRawLayout(const std::string& fileName, std::uint64_t fileBytes);

/// The --raw form of a descriptor: "256x256x108:int16le:0.957,0.957,1.5" (without the header).
std::string rawDescriptorText(const RawDescriptor& descriptor);

/// The smallest file that can hold a volume: 2 x 2 x 2 voxels of one byte.
inline constexpr std::uint64_t kMinRawVolumeBytes = 8;

/// True when the file has no header format Voxplore recognises (by its extension or its magic
/// bytes) and could be voxels (kMinRawVolumeBytes or more, and not text), so it opens only as
/// raw with a layout given. Throws Error naming a missing file.
bool needsRawLayout(const std::string& path);

}  // namespace voxplore
