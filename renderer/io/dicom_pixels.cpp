// A series' voxels: each file decoded by GDCM (raw, or any compressed transfer syntax its codecs
// read), its stored values masked to BitsStored and mapped by RescaleSlope/Intercept to data
// units, kept as integers where the mapping allows.
#include <gdcmDataSet.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/file_info.h"
#include "io/dicom_internal.h"

namespace voxplore::dicom {

namespace {

/// The stored values' nominal range (BitsStored, PixelRepresentation).
std::pair<double, double> storedRange(const FileHeader& f) {
  if (f.pixelRepresentation == 1)
    return {-std::ldexp(1.0, f.bitsStored - 1), std::ldexp(1.0, f.bitsStored - 1) - 1.0};
  return {0.0, std::ldexp(1.0, f.bitsStored) - 1.0};
}

bool isInteger(double v) {
  return v == std::floor(v);
}

/// The slope and intercept every slice shares, or nullopt when they differ.
std::optional<std::pair<double, double>> sharedRescale(const Geometry& g) {
  const Slice& s0 = g.slices.front();
  for (const Slice& s : g.slices)
    if (s.slope != s0.slope || s.intercept != s0.intercept) return std::nullopt;
  return std::pair{s0.slope, s0.intercept};
}

/// One file's frames decoded by GDCM, in the host's byte order.
std::vector<char> decodeFile(const FileHeader& f) {
  gdcm::ImageReader reader;
  reader.SetFileName(f.path.c_str());
  if (!reader.Read())
    fail(f.what,
         ": the file does not read as a DICOM image (PixelData (7FE0,0010) missing, "
         "truncated or unreadable)");
  const gdcm::Image& image = reader.GetImage();
  // Uncompressed pixel data shorter than the image (a truncated file) is not padded silently.
  const gdcm::Tag pixelTag(0x7fe0, 0x0010);
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  if (!ds.FindDataElement(pixelTag)) fail(f.what, ": PixelData (7FE0,0010) is missing");
  const std::uint64_t needed =
      std::uint64_t(f.columns * f.rows * f.frames) * std::uint64_t(f.bitsAllocated / 8);
  if (const gdcm::ByteValue* bv = ds.GetDataElement(pixelTag).GetByteValue();
      bv && bv->GetLength() < needed)
    fail(f.what, ": PixelData (7FE0,0010) holds ", bv->GetLength(), " bytes, ", needed,
         " expected (the file is truncated)");
  const unsigned int* d = image.GetDimensions();
  const std::int64_t frames = image.GetNumberOfDimensions() >= 3 ? d[2] : 1;
  if (std::int64_t(d[0]) != f.columns || std::int64_t(d[1]) != f.rows || frames != f.frames)
    fail(f.what, ": the decoded image is ", d[0], " x ", d[1], " x ", frames,
         " where Columns, Rows and NumberOfFrames say ", f.columns, " x ", f.rows, " x ", f.frames);
  const gdcm::PixelFormat& pf = image.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1 || int(pf.GetBitsAllocated()) != f.bitsAllocated)
    fail(f.what, ": the decoded pixels have ", pf.GetSamplesPerPixel(), " sample(s) of ",
         pf.GetBitsAllocated(), " bits where the header says 1 of ", f.bitsAllocated);
  const std::uint64_t expected =
      std::uint64_t(f.columns * f.rows * f.frames) * std::uint64_t(f.bitsAllocated / 8);
  if (image.GetBufferLength() != expected)
    fail(f.what, ": PixelData (7FE0,0010) decodes to ", image.GetBufferLength(), " bytes, ",
         expected, " expected");
  std::vector<char> buffer(expected);
  if (!image.GetBuffer(buffer.data()))
    fail(f.what, ": PixelData (7FE0,0010) is truncated or does not decode (",
         syntaxName(f.transferSyntax), ")");
  return buffer;
}

/// The stored value of pixel i of a frame, masked to BitsStored (sign-extended when signed).
struct StoredReader {
  int bytes = 2;
  bool isSigned = false;
  int bitsStored = 16;
  std::int64_t operator()(const char* frame, std::int64_t i) const {
    std::uint32_t raw;
    if (bytes == 1) {
      raw = static_cast<unsigned char>(frame[i]);
    } else {
      std::uint16_t v;
      std::memcpy(&v, frame + 2 * i, 2);
      raw = v;
    }
    const std::uint32_t mask = (1u << bitsStored) - 1u;
    raw &= mask;
    if (isSigned && (raw >> (bitsStored - 1)) & 1u) return std::int64_t(raw) - (1ll << bitsStored);
    return raw;
  }
};

template <typename T>
void convertFrame(const char* frame, std::int64_t n, const StoredReader& read, const Slice& s,
                  bool integer, T* dst) {
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t v = read(frame, i);
    if constexpr (std::is_same_v<T, float>) {
      dst[i] = toFloatVoxel(s.slope * double(v) + s.intercept);
    } else {
      // An integer mapping whose range fits T (valueMapping chose T for it).
      dst[i] = integer ? static_cast<T>(std::int64_t(s.slope) * v + std::int64_t(s.intercept))
                       : static_cast<T>(v);
    }
  }
}

}  // namespace

ValueMapping valueMapping(const Geometry& g) {
  const FileHeader& f = *g.slices.front().file;
  ValueMapping m;
  m.fileType = format(f.pixelRepresentation ? "int" : "uint", f.bitsAllocated,
                      f.bitsStored != f.bitsAllocated ? format(" (", f.bitsStored, " bits)") : "");
  const auto rescale = sharedRescale(g);
  if (!rescale || !isInteger(rescale->first) || !isInteger(rescale->second)) {
    m.storedAs = VoxelType::Float32;
    return m;
  }
  const auto [lo0, hi0] = storedRange(f);
  const double a = rescale->first * lo0 + rescale->second;
  const double b = rescale->first * hi0 + rescale->second;
  const double lo = std::min(a, b), hi = std::max(a, b);
  if (lo >= 0 && hi <= 255)
    m.storedAs = VoxelType::UInt8;
  else if (lo >= 0 && hi <= 65535)
    m.storedAs = VoxelType::UInt16;
  else if (lo >= -32768 && hi <= 32767)
    m.storedAs = VoxelType::Int16;
  else
    m.storedAs = VoxelType::Float32;
  return m;
}

Volume decodeSeries(const Geometry& g, const std::string& what, const Progress& progress) {
  const ValueMapping m = valueMapping(g);
  const FileHeader& f0 = *g.slices.front().file;
  // The volume and the largest file's decoded frames are held at once.
  std::uint64_t largest = 0;
  for (const Slice& s : g.slices)
    largest = std::max(largest, std::uint64_t(s.file->columns * s.file->rows * s.file->frames) *
                                    std::uint64_t(s.file->bitsAllocated / 8));
  // Uncompressed pixel data cannot be larger than its file: checked before GDCM allocates.
  for (const Slice& s : g.slices) {
    const std::uint64_t bytes = std::uint64_t(s.file->columns * s.file->rows * s.file->frames) *
                                std::uint64_t(s.file->bitsAllocated / 8);
    if (!isCompressedSyntax(s.file->transferSyntax) && bytes > fileSize(s.file->path))
      fail(s.file->what, ": Rows x Columns x NumberOfFrames (", s.file->rows, " x ",
           s.file->columns, " x ", s.file->frames, ") needs ", bytes,
           " bytes of PixelData (7FE0,0010), more than the file holds (it is truncated or its "
           "header is wrong)");
  }
  const std::uint64_t volumeBytes = checkedVolumeBytes(g.dims, voxelSize(m.storedAs), what);
  checkMemoryBudget(volumeBytes + largest, what);
  Volume volume(g.dims, m.storedAs, g.spacing, g.origin);
  const StoredReader read{f0.bitsAllocated / 8, f0.pixelRepresentation == 1, f0.bitsStored};
  const std::int64_t n = g.dims[0] * g.dims[1];
  const auto shared = sharedRescale(g);
  const bool integer = m.storedAs != VoxelType::Float32 &&
                       !(shared && shared->first == 1.0 && shared->second == 0.0);
  const FileHeader* decoded = nullptr;
  std::vector<char> buffer;
  for (std::size_t k = 0; k < g.slices.size(); ++k) {
    const Slice& s = g.slices[k];
    if (s.file != decoded) {
      buffer = decodeFile(*s.file);
      decoded = s.file;
    }
    const char* frame = buffer.data() + s.frame * n * read.bytes;
    dispatchVoxelType(m.storedAs, [&](auto* tag) {
      using T = std::remove_pointer_t<decltype(tag)>;
      convertFrame(frame, n, read, s, integer, volume.as<T>() + std::int64_t(k) * n);
    });
    if (progress && !progress(double(k + 1) / double(g.slices.size()))) fail("loading cancelled");
  }
  if (f0.photometric == "MONOCHROME1")
    volume.notes().push_back(
        "PhotometricInterpretation is MONOCHROME1 (low values meant bright); values are kept");
  return volume;
}

}  // namespace voxplore::dicom
