// `voxplore info` for DICOM: the series a folder, DICOMDIR or file holds, as text or JSON. The
// patient's name and ID are shown here (and in the dataset browser) only.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "io/dicom.h"

namespace voxplore::cli {

/// One series as JSON (patient, study, description, modality, UID, dims, slices, spacing,
/// origin, direction, orientation, transfer syntax, type, and why it cannot be read, if so).
nlohmann::json dicomSeriesJson(const DicomSeries& s);
/// One series as indented text lines.
void printDicomSeries(const DicomSeries& s, std::ostream& out);
/// The list of several series, for `info DIR` without --series.
void printDicomListing(const std::string& path, const std::vector<DicomSeries>& list, bool json,
                       std::ostream& out);
/// The series `--series` names (UID or 1-based index; empty: the only one), or null.
const DicomSeries* findDicomSeries(const std::vector<DicomSeries>& list, const std::string& series);

}  // namespace voxplore::cli
