// OME-TIFF's metadata: the OME-XML a microscopy TIFF carries in its first page's
// ImageDescription, parsed with expat. Only the first Image's Pixels element is read: its sizes,
// DimensionOrder, physical sizes with their units, and its channels.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace voxplore {

struct OmeChannel {
  std::string name;         ///< the Channel's Name, or ""
  int samplesPerPixel = 1;  ///< interleaved samples of this channel in each page
};

struct OmePixels {
  std::size_t sizeX = 0, sizeY = 0, sizeZ = 1, sizeC = 1, sizeT = 1;
  std::string dimensionOrder = "XYZCT";  ///< XY then Z, C and T in the order pages follow them
  /// PhysicalSizeX/Y/Z in micrometres (converted from their units), when given.
  std::array<std::optional<double>, 3> physicalSize;
  std::vector<OmeChannel> channels;  ///< as listed; may be fewer than sizeC
  /// The page holding plane (z, c, t), by DimensionOrder (pages in the file's plain order).
  std::size_t page(std::size_t z, std::size_t c, std::size_t t) const;
};

/// True when an ImageDescription is OME-XML (an <OME> root element).
bool looksLikeOmeXml(const std::string& description);

/// Parses OME-XML; throws Error "`what`: ..." naming the element or attribute that is malformed
/// (not XML, no Pixels, a size that is not a positive integer, an unknown DimensionOrder or unit,
/// a physical size that is not finite and > 0).
OmePixels parseOmeXml(const std::string& xml, const std::string& what);

}  // namespace voxplore
