// The unit of a volume's spacing, as its file declares it: NIfTI-1's xyzt_units, NRRD's
// `space units` (or an anatomical `space`, whose coordinates are millimetres by convention),
// a MetaImage's AnatomicalOrientation (millimetres, as ITK and 3D Slicer take it); DICOM's
// millimetres; an OME-TIFF's micrometres where it gives physical sizes.
// Volumes keep their spacing in the file's own units; this only names them, for scale bars.
#pragma once

#include <string>

namespace voxplore {

/// "mm", "µm" (UTF-8) or "m" when the file says (a NIfTI-1 file that does not is taken as
/// millimetres, the format's convention); empty when it says nothing, as raw files, TIFF
/// stacks without OME physical sizes, HDF5 files and the built-in sample. Never throws: an
/// unreadable file says nothing.
std::string spatialUnit(const std::string& path);

}  // namespace voxplore
