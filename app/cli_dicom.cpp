#include "cli_dicom.h"

#include <iomanip>

#include "core/error.h"
#include "core/file_info.h"

namespace voxplore::cli {

nlohmann::json dicomSeriesJson(const DicomSeries& s) {
  nlohmann::json j = {{"index", s.index},
                      {"uid", s.uid},
                      {"patient", s.patientName},
                      {"patient_id", s.patientId},
                      {"study", s.study},
                      {"description", s.description},
                      {"modality", s.modality},
                      {"number", s.number},
                      {"files", s.files},
                      {"slices", s.slices},
                      {"time_steps", s.timeSteps},
                      {"dims", {s.dims[0], s.dims[1], s.dims[2]}},
                      {"transfer_syntax", s.transferSyntax}};
  if (s.problem.empty()) {
    j["spacing"] = {s.spacing.x, s.spacing.y, s.spacing.z};
    j["origin"] = {s.origin.x, s.origin.y, s.origin.z};
    j["direction"] = s.direction;
    j["orientation"] = s.orientation;
    j["type"] = s.fileType;
    j["stored_as"] = voxelTypeName(s.storedAs);
  } else {
    j["problem"] = s.problem;
  }
  return j;
}

void printDicomSeries(const DicomSeries& s, std::ostream& out) {
  out << std::setprecision(6) << "  series    " << s.index << ": " << s.uid << "\n"
      << "  patient   " << (s.patientName.empty() ? "(none)" : s.patientName)
      << (s.patientId.empty() ? "" : "  ID " + s.patientId) << "\n"
      << "  study     " << (s.study.empty() ? "(none)" : s.study) << "\n"
      << "  described " << (s.description.empty() ? "(none)" : s.description) << "  (number "
      << s.number << ", " << (s.modality.empty() ? "no modality" : s.modality) << ")\n"
      << "  slices    " << s.slices << " in " << s.files << (s.files == 1 ? " file" : " files")
      << ", " << s.dims[0] << " x " << s.dims[1] << ", " << s.transferSyntax << "\n";
  if (s.timeSteps > 1)
    out << "  time      " << s.timeSteps << " temporal positions of " << s.dims[2] << " slices\n";
  if (!s.problem.empty()) {
    out << "  problem   " << s.problem << "\n";
    return;
  }
  const auto& d = s.direction;
  out << "  orientation " << s.orientation << ", direction (LPS) " << d[0] << " " << d[1] << " "
      << d[2] << ", " << d[3] << " " << d[4] << " " << d[5] << ", " << d[6] << " " << d[7] << " "
      << d[8] << "\n"
      << "  position  " << s.origin.x << ", " << s.origin.y << ", " << s.origin.z
      << " (first slice), spacing " << s.spacing.x << ", " << s.spacing.y << ", " << s.spacing.z
      << "\n";
}

void printDicomListing(const std::string& path, const std::vector<DicomSeries>& list, bool json,
                       std::ostream& out) {
  if (json) {
    nlohmann::json j;
    j["file"] = path;
    j["format"] = "DICOM";
    j["series"] = nlohmann::json::array();
    for (const auto& s : list) j["series"].push_back(dicomSeriesJson(s));
    out << j.dump(2) << "\n";
    return;
  }
  out << baseName(path) << ": DICOM with " << list.size()
      << " series (choose one with --series UID or its index)\n";
  for (const auto& s : list) {
    printDicomSeries(s, out);
    out << "\n";
  }
}

const DicomSeries* findDicomSeries(const std::vector<DicomSeries>& list,
                                   const std::string& series) {
  if (series.empty()) return list.size() == 1 ? &list.front() : nullptr;
  for (const auto& s : list)
    if (s.uid == series || std::to_string(s.index) == series) return &s;
  return nullptr;
}

}  // namespace voxplore::cli
