// The DICOM image series a path holds: the files of a folder (a few levels deep), the files a
// DICOMDIR lists, or one file with the files of its series beside it; grouped by
// SeriesInstanceUID.
#include <gdcmDataSet.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/error.h"
#include "core/file_info.h"
#include "core/parse.h"
#include "io/dicom_internal.h"

namespace voxplore::dicom {

namespace fs = std::filesystem;

namespace {

/// How deep a folder is searched, and how many entries are looked at, before giving up.
constexpr int kMaxDepth = 4;
constexpr std::size_t kMaxEntries = 200000;

constexpr const char* kDicomdirClass = "1.2.840.10008.1.3.10";

bool isDicomdirName(const fs::path& p) {
  return asciiLower(p.filename().string()) == "dicomdir";
}

/// A file worth handing to GDCM: the DICM magic, or a .dcm name (files without the preamble).
bool looksLikeDicom(const fs::path& p) {
  const std::string name = p.filename().string();
  if (name.empty() || name[0] == '.') return false;
  if (hasDicomMagic(p.string())) return true;
  const std::string ext = asciiLower(p.extension().string());
  return ext == ".dcm" || ext == ".dicom";
}

/// The image files of a folder. `strict`: a file that looks like DICOM but does not parse is an
/// Error; otherwise it is passed over (when opening one file, a broken neighbour does not matter).
std::vector<FileHeader> scanFolder(const fs::path& folder, int depth, bool strict) {
  std::vector<fs::path> files;
  std::error_code ec;
  fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec);
  if (ec) fail(baseName(folder.string()), ": cannot list the folder (", ec.message(), ")");
  std::size_t seen = 0;
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    if (++seen > kMaxEntries)
      fail(baseName(folder.string()), ": more than ", kMaxEntries,
           " entries; open the series' own folder");
    const fs::directory_entry& e = *it;
    if (e.is_directory(ec)) {
      if (it.depth() + 1 >= depth || e.path().filename().string().starts_with("."))
        it.disable_recursion_pending();
      continue;
    }
    if (!e.is_regular_file(ec) || isDicomdirName(e.path())) continue;
    if (looksLikeDicom(e.path())) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  checkFiles(std::vector<std::string>(files.begin(), files.end()));
  std::vector<FileHeader> out;
  for (const auto& f : files) {
    try {
      FileHeader h = readFileHeader(f.string());
      if (h.hasPixelData) out.push_back(std::move(h));
    } catch (const Error&) {
      if (strict) throw;
    }
  }
  return out;
}

/// A path that a DICOMDIR's ReferencedFileID gives, checked to stay inside its folder.
fs::path referencedFile(const fs::path& root, const std::string& id, const std::string& what) {
  fs::path rel;
  std::size_t start = 0;
  while (start <= id.size()) {
    std::size_t end = id.find('\\', start);
    if (end == std::string::npos) end = id.size();
    const std::string part = trimSpace(id.substr(start, end - start));
    if (part.empty() || part == "." || part == ".." || part.find('/') != std::string::npos)
      fail(what, ": ReferencedFileID (0004,1500) = '", id.substr(0, 80),
           "' is not a relative path of file IDs");
    rel /= part;
    start = end + 1;
  }
  fs::path p = root / rel;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    fail(what, ": ReferencedFileID (0004,1500) = '", id.substr(0, 80),
         "' names a file that does not exist");
  return p;
}

/// The image files a DICOMDIR lists (its IMAGE records).
std::vector<FileHeader> scanDicomdir(const fs::path& dicomdir) {
  const std::string what = baseName(dicomdir.string());
  readFileHeader(dicomdir.string());  // parsed in a child first: a damaged one is one sentence
  gdcm::Reader reader;
  reader.SetFileName(dicomdir.string().c_str());
  if (!reader.Read()) fail(what, ": not a readable DICOMDIR (it does not parse)");
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const gdcm::Tag records(0x0004, 0x1220);
  if (!ds.FindDataElement(records)) fail(what, ": DirectoryRecordSequence (0004,1220) is missing");
  const gdcm::SmartPointer<gdcm::SequenceOfItems> sq = ds.GetDataElement(records).GetValueAsSQ();
  if (!sq) fail(what, ": DirectoryRecordSequence (0004,1220) is not a sequence");
  std::vector<std::string> listed;
  for (gdcm::SequenceOfItems::SizeType i = 1; i <= sq->GetNumberOfItems(); ++i) {
    const gdcm::DataSet& item = sq->GetItem(i).GetNestedDataSet();
    auto value = [&](std::uint16_t e) -> std::string {
      const gdcm::Tag t(0x0004, e);
      if (!item.FindDataElement(t)) return {};
      const gdcm::ByteValue* bv = item.GetDataElement(t).GetByteValue();
      return bv ? trimSpace(std::string(bv->GetPointer(), bv->GetLength()).c_str()) : "";
    };
    if (value(0x1430) != "IMAGE") continue;
    const std::string id = value(0x1500);
    if (id.empty()) continue;
    listed.push_back(referencedFile(dicomdir.parent_path(), id, what).string());
  }
  checkFiles(listed);
  std::vector<FileHeader> out;
  for (const std::string& file : listed) {
    FileHeader h = readFileHeader(file);
    if (h.hasPixelData) out.push_back(std::move(h));
  }
  return out;
}

/// Keeps one file of each SOPInstanceUID (the first: the file a user named comes first), as a
/// folder holding an image twice (exported twice, or once more in another transfer syntax) is
/// one image, and notes the copies left out.
void dropCopies(SeriesFiles& s) {
  std::map<std::string, std::string> seen;  // SOPInstanceUID -> the file kept
  std::size_t copies = 0;
  std::string example;
  std::erase_if(s.files, [&](const FileHeader& f) {
    if (f.sopInstanceUid.empty()) return false;
    const auto [at, inserted] = seen.emplace(f.sopInstanceUid, f.what);
    if (inserted) return false;
    if (copies++ == 0) example = format(f.what, " repeats ", at->second);
    return true;
  });
  if (copies > 0)
    s.notes.push_back(format(copies, copies == 1 ? " file holds" : " files hold",
                             " an image another file holds (the same SOPInstanceUID; ", example,
                             "); each image is read once"));
}

std::vector<SeriesFiles> group(std::vector<FileHeader> files) {
  std::map<std::string, SeriesFiles> byUid;
  for (auto& f : files) {
    SeriesFiles& s = byUid[f.seriesUid];
    s.uid = f.seriesUid;
    s.files.push_back(std::move(f));
  }
  std::vector<SeriesFiles> out;
  for (auto& [uid, s] : byUid) {
    dropCopies(s);
    out.push_back(std::move(s));
  }
  std::stable_sort(out.begin(), out.end(), [](const SeriesFiles& a, const SeriesFiles& b) {
    return a.files.front().seriesNumber < b.files.front().seriesNumber;
  });
  return out;
}

}  // namespace

std::vector<SeriesFiles> scanSeries(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  std::vector<FileHeader> files;
  if (fs::is_directory(p, ec)) {
    const fs::path dicomdir = p / "DICOMDIR";
    files =
        fs::is_regular_file(dicomdir, ec) ? scanDicomdir(dicomdir) : scanFolder(p, kMaxDepth, true);
    if (files.empty())
      fail(baseName(path),
           ": the folder holds no DICOM image (no file with the DICM magic or a "
           ".dcm name that has Rows and Columns)");
    return group(std::move(files));
  }
  fileSize(path);  // a clear sentence when the file does not exist
  FileHeader one = readFileHeader(path);
  if (isDicomdirName(p) || one.sopClass == kDicomdirClass) {
    files = scanDicomdir(p);
    if (files.empty()) fail(baseName(path), ": the DICOMDIR lists no image");
    return group(std::move(files));
  }
  if (!one.hasPixelData)
    fail(one.what, ": a DICOM file without an image (no Rows and Columns, SOP class ",
         one.sopClass.empty() ? "not given" : one.sopClass, ")");
  if (one.frames > 1) return group({std::move(one)});
  // One slice of a series: the series is the files beside it with its SeriesInstanceUID.
  std::vector<FileHeader> beside =
      scanFolder(p.parent_path().empty() ? "." : p.parent_path(), 1, false);
  std::erase_if(beside, [&](const FileHeader& f) { return f.seriesUid != one.seriesUid; });
  // The file named goes first, so that it is the one kept of copies of its image.
  std::erase_if(beside, [&](const FileHeader& f) { return fs::equivalent(f.path, path, ec); });
  beside.insert(beside.begin(), std::move(one));
  return group(std::move(beside));
}

}  // namespace voxplore::dicom
