// Volumes over time: a series of numbered volume files in one folder (`step_0000.nrrd`,
// `t001.nii.gz`, ...) or one file with several time steps (4D NRRD, NIfTI, HDF5, NetCDF). Either
// way a series is "a path with N steps" (VolumeHeader::timeSteps) whose step t loadVolume reads
// with LoadOptions::time = t, one step in memory at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/volume.h"
#include "io/volume_io.h"

namespace voxplore {

/// Numbered volume files of one folder, as ParaView groups them: the same name before the
/// number and the same extension after it, the number ending the name (`step_7.nrrd`).
struct NumberedSeries {
  std::vector<std::string> files;      ///< the paths, in step order (numeric: 2 before 10)
  std::vector<std::uint64_t> numbers;  ///< each file's number
  std::string pattern;                 ///< e.g. "step_####.nrrd" ("step_*.nrrd": mixed widths)
  /// The numbers' regular stride is broken ("the numbers jump from 3 to 5 ..."), or empty.
  std::string gapNote;
};

/// The numbered series `path` belongs to: a volume file whose name ends in a number before its
/// extension, with at least one other such file of the same name and extension beside it; or a
/// folder holding numbered volume files (one series; a folder of .tif or .png slices is a TIFF
/// stack and no series). None for anything else. TIFF, PNG and raw files are never grouped (a
/// folder of them is one volume of slices), nor are DICOM files. Throws Error naming the file for a
/// folder with several series or two files of the same number.
std::optional<NumberedSeries> findNumberedSeries(const std::string& path);

/// The step of a numbered series that `path` is (its index in `files`), or 0 for a folder.
std::size_t stepOfFile(const NumberedSeries& s, const std::string& path);

/// A path's time steps, described for `info` and the window.
struct TimeSeriesInfo {
  std::size_t steps = 1;
  /// "numbered files", "4D file", "DICOM temporal positions", or "" for a single volume
  std::string kind;
  std::string pattern;              ///< numbered files: e.g. "step_####.nrrd"
  std::string firstFile, lastFile;  ///< numbered files: the first and last step's names
  std::size_t initialStep = 0;      ///< the step the path itself is (a numbered file), else 0
  std::vector<std::string> notes;   ///< a gap in the numbering
};

/// What `path` holds over time (a header probe, no voxels read).
TimeSeriesInfo describeTimeSeries(const std::string& path, const LoadOptions& options = {});

/// Probes every step's header and refuses, with one sentence naming the file, a step whose
/// dims, type or spacing differ from step 0's. Only numbered files can differ (a 4D file has
/// one header); a 4D file passes at once.
void checkTimeSeriesSteps(const std::string& path, const LoadOptions& options = {});

/// Refuses `step` (one sentence naming `file`) when its header differs from `first`'s in dims,
/// type or spacing.
void checkSameLayout(const VolumeHeader& first, const std::string& firstFile,
                     const VolumeHeader& step, const std::string& file);

}  // namespace voxplore
