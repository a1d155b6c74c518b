// One DICOM file's header, read through GDCM up to the pixel data: the tags that group files into
// series, place their frames in the patient frame and describe their pixels. Every number is
// parsed and checked here, so that the parts after it see only sane values.
#include <gdcmDataSet.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTrace.h>
#include <gdcmTransferSyntax.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file_info.h"
#include "core/parse.h"
#include "io/dicom_internal.h"
#include "io/isolate.h"

namespace voxplore::dicom {

namespace {

/// Files larger than this are not DICOM slices Voxplore reads (the volume limit is the memory
/// budget; one file of more than 16 GiB is refused before GDCM reads it).
constexpr std::uint64_t kMaxFileBytes = 16ull << 30;
constexpr std::int64_t kMaxFrames = 100000;

std::string tagName(std::uint16_t group, std::uint16_t element) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "(%04X,%04X)", group, element);
  return buf;
}

/// The text with control characters and bytes that are not UTF-8 (a Latin-1 name, say) as '?',
/// so that it prints and goes into JSON as it is.
std::string printableUtf8(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t n = c < 0x80         ? 1
                          : (c >> 5) == 6  ? 2
                          : (c >> 4) == 14 ? 3
                          : (c >> 3) == 30 ? 4
                                           : 0;
    bool ok = n > 0 && i + n <= s.size() && !(n == 1 && (c < 0x20 || c == 0x7f));
    for (std::size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 2;
    out += ok ? s.substr(i, n) : "?";
    i += ok ? n : 1;
  }
  return out;
}

/// A string-valued element (UI, CS, LO, PN, DS, IS, SH), without its padding; empty when absent.
std::string text(const gdcm::DataSet& ds, std::uint16_t group, std::uint16_t element) {
  const gdcm::Tag tag(group, element);
  if (!ds.FindDataElement(tag)) return {};
  const gdcm::DataElement& de = ds.GetDataElement(tag);
  const gdcm::ByteValue* bv = de.GetByteValue();
  if (!bv || bv->GetLength() == 0) return {};
  std::string s(bv->GetPointer(), bv->GetLength());
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  std::size_t start = 0;
  while (start < s.size() && s[start] == ' ') ++start;
  return printableUtf8(s.substr(start));
}

/// An unsigned short (US) element of a little-endian data set; nullopt when absent.
std::optional<int> ushort(const gdcm::DataSet& ds, std::uint16_t group, std::uint16_t element,
                          const std::string& what, const char* name) {
  const gdcm::Tag tag(group, element);
  if (!ds.FindDataElement(tag)) return std::nullopt;
  const gdcm::ByteValue* bv = ds.GetDataElement(tag).GetByteValue();
  if (!bv || bv->GetLength() == 0) return std::nullopt;
  if (bv->GetLength() != 2)
    fail(what, ": ", name, " ", tagName(group, element), " holds ", bv->GetLength(),
         " bytes, must be one 16-bit value");
  const auto* p = reinterpret_cast<const unsigned char*>(bv->GetPointer());
  return int(p[0]) | (int(p[1]) << 8);
}

/// The backslash-separated decimal numbers of a DS or IS element; nullopt when absent or empty.
std::optional<std::vector<double>> numbers(const gdcm::DataSet& ds, std::uint16_t group,
                                           std::uint16_t element, std::size_t count,
                                           const std::string& what, const char* name) {
  const std::string s = text(ds, group, element);
  if (s.empty()) return std::nullopt;
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t end = s.find('\\', start);
    if (end == std::string::npos) end = s.size();
    const std::string item = trimSpace(s.substr(start, end - start));
    char* stop = nullptr;
    const double v = item.empty() ? NAN : std::strtod(item.c_str(), &stop);
    if (item.empty() || stop != item.c_str() + item.size() || !std::isfinite(v))
      fail(what, ": ", name, " ", tagName(group, element), " = '", s.substr(0, 80),
           "' is not a list of finite numbers");
    out.push_back(v);
    start = end + 1;
  }
  if (count && out.size() != count)
    fail(what, ": ", name, " ", tagName(group, element), " = '", s.substr(0, 80), "' gives ",
         out.size(), " values, must give ", count);
  return out;
}

std::optional<double> number(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e,
                             const std::string& what, const char* name) {
  const auto v = numbers(ds, g, e, 1, what, name);
  if (!v) return std::nullopt;
  return (*v)[0];
}

int integer(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e, const std::string& what,
            const char* name, int fallback) {
  const auto v = number(ds, g, e, what, name);
  if (!v) return fallback;
  if (!(std::abs(*v) < 2e9) || *v != std::floor(*v))
    fail(what, ": ", name, " ", tagName(g, e), " = ", *v, " is not an integer");
  return static_cast<int>(*v);
}

/// A sequence element of `ds` (null when absent or not a sequence). GDCM may parse it on demand
/// (a sequence read as bytes), so the pointer holds it while its items are used.
gdcm::SmartPointer<gdcm::SequenceOfItems> sequence(const gdcm::DataSet& ds, std::uint16_t g,
                                                   std::uint16_t e) {
  const gdcm::Tag tag(g, e);
  if (!ds.FindDataElement(tag)) return nullptr;
  return ds.GetDataElement(tag).GetValueAsSQ();
}

/// Reads the first item of a sequence of `ds` with readPlane, when there is one.
void readFirstItem(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e, FramePlane& p,
                   const std::string& what);

/// Fills what the data set (the top level, or a functional group's item) says about a frame;
/// fields it does not give are left as they are.
void readPlane(const gdcm::DataSet& ds, FramePlane& p, const std::string& what) {
  if (auto v = numbers(ds, 0x0020, 0x0032, 3, what, "ImagePositionPatient"))
    p.position = glm::dvec3((*v)[0], (*v)[1], (*v)[2]);
  if (auto v = numbers(ds, 0x0020, 0x0037, 6, what, "ImageOrientationPatient")) {
    std::array<double, 6> o{};
    std::copy(v->begin(), v->end(), o.begin());
    p.orientation = o;
  }
  if (auto v = numbers(ds, 0x0028, 0x0030, 2, what, "PixelSpacing"))
    p.pixelSpacing = std::array<double, 2>{(*v)[0], (*v)[1]};
  if (auto v = numbers(ds, 0x0018, 0x1164, 2, what, "ImagerPixelSpacing"))
    p.imagerPixelSpacing = std::array<double, 2>{(*v)[0], (*v)[1]};
  if (auto v = number(ds, 0x0028, 0x1053, what, "RescaleSlope")) p.slope = *v;
  if (auto v = number(ds, 0x0028, 0x1052, what, "RescaleIntercept")) p.intercept = *v;
}

/// The functional groups of an enhanced multi-frame object that place a frame or map its values:
/// PlanePosition, PlaneOrientation, PixelMeasures, PixelValueTransformation.
void readFunctionalGroups(const gdcm::DataSet& group, FramePlane& p, const std::string& what) {
  readFirstItem(group, 0x0020, 0x9113, p, what);
  readFirstItem(group, 0x0020, 0x9116, p, what);
  readFirstItem(group, 0x0028, 0x9110, p, what);
  readFirstItem(group, 0x0028, 0x9145, p, what);
}

void readFirstItem(const gdcm::DataSet& ds, std::uint16_t g, std::uint16_t e, FramePlane& p,
                   const std::string& what) {
  const auto sq = sequence(ds, g, e);
  if (sq && sq->GetNumberOfItems() >= 1) readPlane(sq->GetItem(1).GetNestedDataSet(), p, what);
}

/// One plane per frame: the top level, then the shared functional groups, then each frame's own.
void readPlanes(const gdcm::DataSet& ds, FileHeader& h) {
  FramePlane base;
  readPlane(ds, base, h.what);
  if (const auto shared = sequence(ds, 0x5200, 0x9229); shared && shared->GetNumberOfItems() >= 1)
    readFunctionalGroups(shared->GetItem(1).GetNestedDataSet(), base, h.what);
  h.planes.assign(static_cast<std::size_t>(h.frames), base);
  const auto sq = sequence(ds, 0x5200, 0x9230);
  if (!sq) return;
  if (std::int64_t(sq->GetNumberOfItems()) != h.frames)
    fail(h.what, ": PerFrameFunctionalGroupsSequence (5200,9230) has ", sq->GetNumberOfItems(),
         " items for NumberOfFrames = ", h.frames);
  for (std::int64_t f = 0; f < h.frames; ++f)
    readFunctionalGroups(
        sq->GetItem(static_cast<gdcm::SequenceOfItems::SizeType>(f + 1)).GetNestedDataSet(),
        h.planes[static_cast<std::size_t>(f)], h.what);
}

/// Checks the pixel module: one sample of 8 or 16 bits, sane sizes.
void checkPixelModule(const gdcm::DataSet& ds, FileHeader& h) {
  const std::string& w = h.what;
  const auto rows = ushort(ds, 0x0028, 0x0010, w, "Rows");
  const auto cols = ushort(ds, 0x0028, 0x0011, w, "Columns");
  if (!rows && !cols) return;  // not an image
  if (!rows) fail(w, ": Rows (0028,0010) is missing");
  if (!cols) fail(w, ": Columns (0028,0011) is missing");
  h.rows = *rows;
  h.columns = *cols;
  if (h.rows < 1 || h.columns < 1)
    fail(w, ": Rows x Columns = ", h.rows, " x ", h.columns, ", both must be at least 1");
  const int frames = integer(ds, 0x0028, 0x0008, w, "NumberOfFrames", 1);
  if (frames < 1 || frames > kMaxFrames)
    fail(w, ": NumberOfFrames (0028,0008) = ", frames, ", must be in [1, ", kMaxFrames, "]");
  h.frames = frames;
  h.samplesPerPixel = ushort(ds, 0x0028, 0x0002, w, "SamplesPerPixel").value_or(1);
  if (h.samplesPerPixel != 1)
    fail(w, ": SamplesPerPixel (0028,0002) = ", h.samplesPerPixel,
         "; only grayscale images (one sample) make a volume");
  h.photometric = text(ds, 0x0028, 0x0004);
  if (!h.photometric.empty() && h.photometric != "MONOCHROME2" && h.photometric != "MONOCHROME1")
    fail(w, ": PhotometricInterpretation (0028,0004) = '", h.photometric.substr(0, 32),
         "'; only MONOCHROME1 and MONOCHROME2 make a volume");
  const auto bits = ushort(ds, 0x0028, 0x0100, w, "BitsAllocated");
  if (!bits) fail(w, ": BitsAllocated (0028,0100) is missing");
  h.bitsAllocated = *bits;
  if (h.bitsAllocated != 8 && h.bitsAllocated != 16)
    fail(w, ": BitsAllocated (0028,0100) = ", h.bitsAllocated, ", must be 8 or 16");
  h.bitsStored = ushort(ds, 0x0028, 0x0101, w, "BitsStored").value_or(h.bitsAllocated);
  if (h.bitsStored < 1 || h.bitsStored > h.bitsAllocated)
    fail(w, ": BitsStored (0028,0101) = ", h.bitsStored, ", must be in [1, ", h.bitsAllocated, "]");
  h.highBit = ushort(ds, 0x0028, 0x0102, w, "HighBit").value_or(h.bitsStored - 1);
  if (h.highBit != h.bitsStored - 1)
    fail(w, ": HighBit (0028,0102) = ", h.highBit, ", must be BitsStored - 1 = ", h.bitsStored - 1);
  h.pixelRepresentation = ushort(ds, 0x0028, 0x0103, w, "PixelRepresentation").value_or(0);
  if (h.pixelRepresentation != 0 && h.pixelRepresentation != 1)
    fail(w, ": PixelRepresentation (0028,0103) = ", h.pixelRepresentation, ", must be 0 or 1");
}

/// Uncompressed pixel data must all be in the file: GDCM pads a value the file ends inside (a
/// truncated file) and would make a silently wrong volume of it. `fileBytes` is the file's size.
void checkPixelDataLength(const gdcm::DataSet& ds, const FileHeader& h, std::uint64_t fileBytes) {
  const gdcm::Tag pixelTag(0x7fe0, 0x0010);
  if (!ds.FindDataElement(pixelTag)) return;  // refused when the pixels are decoded
  const gdcm::VL length = ds.GetDataElement(pixelTag).GetVL();
  if (length.IsUndefined())
    fail(h.what,
         ": PixelData (7FE0,0010) has an undefined length, which only a compressed transfer "
         "syntax allows");
  // Where the value starts: GDCM stops right after the element's tag, VR and length when it is
  // told to skip the element.
  gdcm::Reader at;
  at.SetFileName(h.path.c_str());
  if (!at.ReadUpToTag(pixelTag, {pixelTag}))
    fail(h.what, ": not a readable DICOM file (its header does not parse)");
  const std::uint64_t start = at.GetStreamCurrentPosition();
  const std::uint64_t holds =
      fileBytes > start ? std::min<std::uint64_t>(fileBytes - start, std::uint32_t(length)) : 0;
  const std::uint64_t needs =
      std::uint64_t(h.rows * h.columns * h.frames) * std::uint64_t(h.bitsAllocated / 8);
  if (holds < needs)
    fail(h.what, ": the pixel data holds ", holds,
         " bytes, the header's rows x columns x frames x bits (", h.rows, " x ", h.columns, " x ",
         h.frames, " x ", h.bitsAllocated, ") need ", needs, " bytes");
}

}  // namespace

bool hasDicomMagic(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char buf[132];
  if (!in.read(buf, sizeof buf)) return false;
  return std::memcmp(buf + 128, "DICM", 4) == 0;
}

bool isCompressedSyntax(const std::string& uid) {
  const gdcm::TransferSyntax ts(gdcm::TransferSyntax::GetTSType(uid.c_str()));
  return ts.IsValid() &&
         (ts.IsEncapsulated() || ts == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian);
}

std::string syntaxName(const std::string& uid) {
  const gdcm::TransferSyntax::TSType t = gdcm::TransferSyntax::GetTSType(uid.c_str());
  switch (t) {
    case gdcm::TransferSyntax::ImplicitVRLittleEndian:
      return "implicit VR little endian";
    case gdcm::TransferSyntax::ExplicitVRLittleEndian:
      return "explicit VR little endian";
    case gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian:
      return "deflated explicit VR little endian";
    case gdcm::TransferSyntax::JPEGLosslessProcess14:
    case gdcm::TransferSyntax::JPEGLosslessProcess14_1:
      return "JPEG lossless";
    case gdcm::TransferSyntax::JPEGBaselineProcess1:
    case gdcm::TransferSyntax::JPEGExtendedProcess2_4:
      return "JPEG (lossy)";
    case gdcm::TransferSyntax::JPEGLSLossless:
      return "JPEG-LS lossless";
    case gdcm::TransferSyntax::JPEGLSNearLossless:
      return "JPEG-LS near-lossless";
    case gdcm::TransferSyntax::JPEG2000Lossless:
      return "JPEG 2000 lossless";
    case gdcm::TransferSyntax::JPEG2000:
      return "JPEG 2000";
    case gdcm::TransferSyntax::RLELossless:
      return "RLE lossless";
    default:
      return uid.empty() ? "unknown" : uid;
  }
}

namespace {

void quietGdcm() {
  static const bool quiet = [] {
    // GDCM writes its warnings to stderr by default; Voxplore reports problems itself.
    gdcm::Trace::SetDebug(false);
    gdcm::Trace::SetWarning(false);
    gdcm::Trace::SetError(false);
    return true;
  }();
  (void)quiet;
}

/// What the isolated check of a file does: the header as readFileHeader reads it, then the
/// whole file as the pixel decoding reads it.
void walkFile(const std::string& path) {
  gdcm::Reader header;
  header.SetFileName(path.c_str());
  if (!header.ReadUpToTag(gdcm::Tag(0x7fe0, 0x0010)))
    fail(baseName(path), ": not a readable DICOM file (its header does not parse)");
  gdcm::Reader whole;
  whole.SetFileName(path.c_str());
  whole.Read();
}

}  // namespace

void checkFiles(const std::vector<std::string>& paths) {
  quietGdcm();
  std::vector<std::string> small;
  for (const std::string& p : paths) {
    std::error_code ec;  // (a file that cannot be read is said as readFileHeader reads it)
    const std::uintmax_t size = std::filesystem::file_size(p, ec);
    if (!ec && size <= kMaxFileBytes) small.push_back(p);
  }
  checkFilesInChild("dicom", small, walkFile, libraryCall("a DICOM file", "GDCM", "the files"));
}

FileHeader readFileHeader(const std::string& path) {
  quietGdcm();
  FileHeader h;
  h.path = path;
  h.what = baseName(path);
  const std::uint64_t size = fileSize(path);
  if (size > kMaxFileBytes)
    fail(h.what, ": ", formatBytes(double(size)), " is more than a DICOM file Voxplore reads (",
         formatBytes(double(kMaxFileBytes)), ")");
  // Debian's GDCM aborts on an assertion when a file ends inside an element (a truncated file):
  // the whole file is parsed once in a forked child first, so that this is one sentence.
  checkFileInChild(
      "dicom", path, [&](const PostProgress&) { walkFile(path); }, [](double) {},
      libraryCall(h.what, "GDCM", "the file"));
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  if (!reader.ReadUpToTag(gdcm::Tag(0x7fe0, 0x0010)))
    fail(h.what, ": not a readable DICOM file (its header does not parse)");
  const gdcm::File& file = reader.GetFile();
  const gdcm::DataSet& ds = file.GetDataSet();
  h.transferSyntax = text(file.GetHeader(), 0x0002, 0x0010);
  if (h.transferSyntax.empty())
    h.transferSyntax = file.GetHeader().GetDataSetTransferSyntax().GetString()
                           ? file.GetHeader().GetDataSetTransferSyntax().GetString()
                           : "";
  if (gdcm::TransferSyntax::GetTSType(h.transferSyntax.c_str()) ==
      gdcm::TransferSyntax::ExplicitVRBigEndian)
    fail(h.what,
         ": TransferSyntaxUID (0002,0010) is explicit VR big endian (retired), which "
         "Voxplore does not read");
  h.sopClass = text(ds, 0x0008, 0x0016);
  if (h.sopClass.empty()) h.sopClass = text(file.GetHeader(), 0x0002, 0x0002);
  h.seriesUid = text(ds, 0x0020, 0x000e);
  h.sopInstanceUid = text(ds, 0x0008, 0x0018);
  h.studyUid = text(ds, 0x0020, 0x000d);
  h.patientName = text(ds, 0x0010, 0x0010);
  h.patientId = text(ds, 0x0010, 0x0020);
  h.studyDescription = text(ds, 0x0008, 0x1030);
  h.seriesDescription = text(ds, 0x0008, 0x103e);
  h.modality = text(ds, 0x0008, 0x0060);
  h.seriesNumber = integer(ds, 0x0020, 0x0011, h.what, "SeriesNumber", 0);
  h.instanceNumber = integer(ds, 0x0020, 0x0013, h.what, "InstanceNumber", 0);
  if (number(ds, 0x0020, 0x0100, h.what, "TemporalPositionIdentifier"))
    h.temporalPosition = integer(ds, 0x0020, 0x0100, h.what, "TemporalPositionIdentifier", 0);
  checkPixelModule(ds, h);
  if (h.rows == 0) return h;
  h.hasPixelData = true;
  if (!isCompressedSyntax(h.transferSyntax)) checkPixelDataLength(ds, h, size);
  readPlanes(ds, h);
  return h;
}

}  // namespace voxplore::dicom
