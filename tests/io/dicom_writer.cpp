#include "dicom_writer.h"

#include <gdcmDICOMDIRGenerator.h>
#include <gdcmDataSet.h>
#include <gdcmFileMetaInformation.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmUIDGenerator.h>
#include <gdcmWriter.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/error.h"

namespace voxplore::test {

namespace {

void putText(gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e, gdcm::VR vr, std::string v) {
  if (v.size() % 2) v += vr == gdcm::VR::UI ? '\0' : ' ';
  gdcm::DataElement de(gdcm::Tag(g, e));
  de.SetVR(vr);
  de.SetByteValue(v.data(), static_cast<std::uint32_t>(v.size()));
  ds.Replace(de);
}

void putUS(gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e, int v) {
  const char bytes[2] = {static_cast<char>(v & 0xff), static_cast<char>((v >> 8) & 0xff)};
  gdcm::DataElement de(gdcm::Tag(g, e));
  de.SetVR(gdcm::VR::US);
  de.SetByteValue(bytes, 2);
  ds.Replace(de);
}

std::string numbers(std::initializer_list<double> values) {
  std::ostringstream out;
  out.precision(12);
  bool first = true;
  for (double v : values) {
    out << (first ? "" : "\\") << v;
    first = false;
  }
  return out.str();
}

std::string positionText(glm::dvec3 p) {
  return numbers({p.x, p.y, p.z});
}
std::string orientationText(const std::array<double, 6>& o) {
  return numbers({o[0], o[1], o[2], o[3], o[4], o[5]});
}

/// A sequence of the given items' data sets, as element (g, e).
void putSequence(gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e,
                 const std::vector<gdcm::DataSet>& items) {
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = new gdcm::SequenceOfItems;
  sq->SetLengthToUndefined();
  for (const auto& nested : items) {
    gdcm::Item item;
    item.SetVLToUndefined();
    item.SetNestedDataSet(nested);
    sq->AddItem(item);
  }
  gdcm::DataElement de(gdcm::Tag(g, e));
  de.SetVR(gdcm::VR::SQ);
  de.SetValue(*sq);
  de.SetVLToUndefined();
  ds.Replace(de);
}

/// The plane tags of one frame, at the top level or in functional groups.
void putPlane(gdcm::DataSet& ds, const DicomSpec& s) {
  if (s.position) putText(ds, 0x0020, 0x0032, gdcm::VR::DS, positionText(*s.position));
  if (s.orientation) putText(ds, 0x0020, 0x0037, gdcm::VR::DS, orientationText(*s.orientation));
  if (s.pixelSpacing) putText(ds, 0x0028, 0x0030, gdcm::VR::DS, *s.pixelSpacing);
  if (s.imagerPixelSpacing) putText(ds, 0x0018, 0x1164, gdcm::VR::DS, *s.imagerPixelSpacing);
  if (s.slope) putText(ds, 0x0028, 0x1053, gdcm::VR::DS, numbers({*s.slope}));
  if (s.intercept) putText(ds, 0x0028, 0x1052, gdcm::VR::DS, numbers({*s.intercept}));
}

/// Enhanced multi-frame: shared PixelMeasures, PlaneOrientation and PixelValueTransformation;
/// a PlanePosition per frame.
void putFunctionalGroups(gdcm::DataSet& ds, const DicomSpec& s) {
  gdcm::DataSet shared;
  if (s.pixelSpacing) {
    gdcm::DataSet m;
    putText(m, 0x0028, 0x0030, gdcm::VR::DS, *s.pixelSpacing);
    putText(m, 0x0018, 0x0050, gdcm::VR::DS, s.sliceThickness);
    putSequence(shared, 0x0028, 0x9110, {m});
  }
  if (s.orientation) {
    gdcm::DataSet o;
    putText(o, 0x0020, 0x0037, gdcm::VR::DS, orientationText(*s.orientation));
    putSequence(shared, 0x0020, 0x9116, {o});
  }
  if (s.slope || s.intercept) {
    gdcm::DataSet t;
    putText(t, 0x0028, 0x1053, gdcm::VR::DS, numbers({s.slope.value_or(1.0)}));
    putText(t, 0x0028, 0x1052, gdcm::VR::DS, numbers({s.intercept.value_or(0.0)}));
    putText(t, 0x0028, 0x1054, gdcm::VR::LO, "HU");
    putSequence(shared, 0x0028, 0x9145, {t});
  }
  putSequence(ds, 0x5200, 0x9229, {shared});
  std::vector<gdcm::DataSet> frames;
  for (const glm::dvec3& p : s.framePositions) {
    gdcm::DataSet position, frame;
    putText(position, 0x0020, 0x0032, gdcm::VR::DS, positionText(p));
    putSequence(frame, 0x0020, 0x9113, {position});
    frames.push_back(frame);
  }
  putSequence(ds, 0x5200, 0x9230, frames);
}

std::string pixelBytes(const DicomSpec& s) {
  const std::size_t n = std::size_t(s.columns) * std::size_t(s.rows) * std::size_t(s.frames);
  if (s.values.size() != n) throw std::runtime_error("DicomSpec: values do not fill the image");
  std::string out;
  for (const std::int32_t v : s.values) {
    out += static_cast<char>(v & 0xff);
    if (s.bitsAllocated == 16) out += static_cast<char>((v >> 8) & 0xff);
  }
  out.resize(out.size() - std::min(out.size(), s.truncateBy));
  if (out.size() % 2) out += '\0';
  return out;
}

}  // namespace

void writeDicom(const std::string& path, const DicomSpec& s) {
  gdcm::Writer writer;
  gdcm::File& file = writer.GetFile();
  gdcm::DataSet& ds = file.GetDataSet();
  const bool multi = s.frames > 1;
  gdcm::UIDGenerator uid;
  putText(ds, 0x0008, 0x0016, gdcm::VR::UI,
          multi ? "1.2.840.10008.5.1.4.1.1.2.1" : "1.2.840.10008.5.1.4.1.1.2");
  putText(ds, 0x0008, 0x0018, gdcm::VR::UI, uid.Generate());
  putText(ds, 0x0008, 0x0060, gdcm::VR::CS, s.modality);
  putText(ds, 0x0008, 0x1030, gdcm::VR::LO, "test study");
  putText(ds, 0x0008, 0x103e, gdcm::VR::LO, s.seriesDescription);
  putText(ds, 0x0010, 0x0010, gdcm::VR::PN, s.patientName);
  putText(ds, 0x0010, 0x0020, gdcm::VR::LO, s.patientId);
  putText(ds, 0x0018, 0x0050, gdcm::VR::DS, s.sliceThickness);
  putText(ds, 0x0020, 0x000d, gdcm::VR::UI, s.studyUid);
  putText(ds, 0x0020, 0x000e, gdcm::VR::UI, s.seriesUid);
  putText(ds, 0x0020, 0x0011, gdcm::VR::IS, std::to_string(s.seriesNumber));
  putText(ds, 0x0020, 0x0013, gdcm::VR::IS, std::to_string(s.instanceNumber));
  if (s.temporalPosition)
    putText(ds, 0x0020, 0x0100, gdcm::VR::IS, std::to_string(*s.temporalPosition));
  if (s.temporalPositions)
    putText(ds, 0x0020, 0x0105, gdcm::VR::IS, std::to_string(*s.temporalPositions));
  putUS(ds, 0x0028, 0x0002, 1);
  putText(ds, 0x0028, 0x0004, gdcm::VR::CS, s.photometric);
  if (multi || !s.framesText.empty())
    putText(ds, 0x0028, 0x0008, gdcm::VR::IS,
            s.framesText.empty() ? std::to_string(s.frames) : s.framesText);
  if (s.rowsText.empty())
    putUS(ds, 0x0028, 0x0010, s.rows);
  else
    putUS(ds, 0x0028, 0x0010, std::stoi(s.rowsText));
  putUS(ds, 0x0028, 0x0011, s.columnsText.empty() ? s.columns : std::stoi(s.columnsText));
  const int stored = s.bitsStored ? s.bitsStored : s.bitsAllocated;
  putUS(ds, 0x0028, 0x0100, s.bitsAllocatedWritten ? s.bitsAllocatedWritten : s.bitsAllocated);
  putUS(ds, 0x0028, 0x0101, stored);
  putUS(ds, 0x0028, 0x0102, stored - 1);
  putUS(ds, 0x0028, 0x0103, s.isSigned ? 1 : 0);
  if (multi)
    putFunctionalGroups(ds, s);
  else
    putPlane(ds, s);
  const std::string pixels = pixelBytes(s);
  gdcm::DataElement pd(gdcm::Tag(0x7fe0, 0x0010));
  pd.SetVR(s.bitsAllocated == 8 ? gdcm::VR::OB : gdcm::VR::OW);
  pd.SetByteValue(pixels.data(), static_cast<std::uint32_t>(pixels.size()));
  ds.Replace(pd);
  file.GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  writer.SetFileName(path.c_str());
  if (!writer.Write()) throw std::runtime_error("gdcm::Writer failed on " + path);
}

void recompressDicom(const std::string& path, const std::string& uid) {
  gdcm::ImageReader reader;
  reader.SetFileName(path.c_str());
  if (!reader.Read()) throw std::runtime_error("gdcm::ImageReader failed on " + path);
  gdcm::ImageChangeTransferSyntax change;
  change.SetTransferSyntax(gdcm::TransferSyntax(gdcm::TransferSyntax::GetTSType(uid.c_str())));
  change.SetInput(reader.GetImage());
  if (!change.Change()) throw std::runtime_error("no GDCM codec writes " + uid);
  gdcm::ImageWriter writer;
  writer.SetFileName(path.c_str());
  writer.SetFile(reader.GetFile());
  writer.SetImage(change.GetOutput());
  if (!writer.Write()) throw std::runtime_error("gdcm::ImageWriter failed on " + path);
}

void writeDicomdir(const std::string& root, const std::vector<std::string>& relativeFiles) {
  gdcm::DICOMDIRGenerator gen;
  gdcm::Directory::FilenamesType files;
  for (const auto& f : relativeFiles) files.push_back((std::filesystem::path(root) / f).string());
  gen.SetFilenames(files);
  gen.SetRootDirectory(root);
  gen.SetDescriptor("VOXPLORE");
  if (!gen.Generate()) throw std::runtime_error("gdcm::DICOMDIRGenerator failed");
  gdcm::Writer writer;
  writer.SetFile(gen.GetFile());
  const std::string out = (std::filesystem::path(root) / "DICOMDIR").string();
  writer.SetFileName(out.c_str());
  if (!writer.Write()) throw std::runtime_error("writing the DICOMDIR failed");
}

std::vector<std::string> writeDicomSeries(const std::string& dir, DicomSpec spec, int slices,
                                          double dz, glm::dvec3 origin, int base,
                                          const std::string& prefix) {
  const auto& o = spec.orientation.value_or(std::array<double, 6>{1, 0, 0, 0, 1, 0});
  const glm::dvec3 r(o[0], o[1], o[2]), c(o[3], o[4], o[5]);
  const glm::dvec3 n(r.y * c.z - r.z * c.y, r.z * c.x - r.x * c.z, r.x * c.y - r.y * c.x);
  // File names in a shuffled order: the name never tells the position.
  std::vector<int> names(static_cast<std::size_t>(slices));
  for (int k = 0; k < slices; ++k) names[static_cast<std::size_t>(k)] = k;
  std::shuffle(names.begin(), names.end(), std::mt19937(42));
  std::vector<std::string> paths;
  for (int k = 0; k < slices; ++k) {
    spec.position = origin + double(k) * dz * n;
    // InstanceNumbers that disagree with the positions (reversed, then rotated).
    spec.instanceNumber = (slices - k + 2) % slices + 1;
    spec.values.clear();
    for (int j = 0; j < spec.rows; ++j)
      for (int i = 0; i < spec.columns; ++i) spec.values.push_back(seriesValue(base, i, j, k));
    const std::string path =
        (std::filesystem::path(dir) / (prefix + std::to_string(names[std::size_t(k)]))).string();
    writeDicom(path, spec);
    paths.push_back(path);
  }
  return paths;
}

}  // namespace voxplore::test
