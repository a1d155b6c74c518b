#include "io/file_util.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "core/error.h"
#include "core/parse.h"

namespace voxplore {

File::File(const std::string& path, const char* mode) : path_(path) {
  f_ = std::fopen(path.c_str(), mode);
  if (!f_) fail(baseName(path), ": cannot open (", std::strerror(errno), ")");
}

File::~File() {
  if (f_) std::fclose(f_);
}

void File::readExactly(void* dst, std::size_t n, const std::string& what) {
  if (n > 0 && std::fread(dst, 1, n, f_) != n) fail(what, ": file ends early");
}

void File::seek(std::uint64_t offset) {
  if (fseeko(f_, static_cast<off_t>(offset), SEEK_SET) != 0)
    fail(baseName(path_), ": cannot seek to byte ", offset);
}

std::uint64_t maxInflatedBytes(std::uint64_t compressedBytes) {
  constexpr std::uint64_t kRatio = 1032;
  if (compressedBytes > std::numeric_limits<std::uint64_t>::max() / kRatio)
    return std::numeric_limits<std::uint64_t>::max();
  return compressedBytes * kRatio;
}

void inflateExactly(const std::string& path, std::uint64_t offset, std::uint64_t skip,
                    std::uint8_t* dst, std::uint64_t bytes, const std::string& what,
                    const Progress& progress) {
  File file(path, "rb");
  file.seek(offset);
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) fail(what, ": cannot start gzip decompression");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&zs};

  std::vector<std::uint8_t> in(1 << 20);
  std::vector<std::uint8_t> discard(skip > 0 ? std::min<std::uint64_t>(skip, 1 << 16) : 0);
  std::uint64_t skipped = 0;
  std::uint64_t produced = 0;
  std::uint64_t sinceProgress = 0;
  bool streamEnd = false;
  bool memberEnded = false;  // the last inflate call finished a gzip member (its CRC checked)
  while (produced < bytes) {
    if (zs.avail_in == 0) {
      if (streamEnd) break;
      const std::size_t n = std::fread(in.data(), 1, in.size(), file.get());
      if (n == 0) break;
      zs.next_in = in.data();
      zs.avail_in = static_cast<uInt>(n);
    }
    if (skipped < skip) {
      zs.next_out = discard.data();
      zs.avail_out = static_cast<uInt>(std::min<std::uint64_t>(discard.size(), skip - skipped));
    } else {
      zs.next_out = dst + produced;
      zs.avail_out = static_cast<uInt>(std::min<std::uint64_t>(bytes - produced, 1u << 30));
    }
    const uInt before = zs.avail_out;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    const std::uint64_t got = before - zs.avail_out;
    if (skipped < skip)
      skipped += got;
    else
      produced += got;
    memberEnded = rc == Z_STREAM_END;
    if (rc == Z_STREAM_END) {
      // A concatenated gzip member may follow: continue with it.
      if (zs.avail_in > 0 || !std::feof(file.get())) {
        if (inflateReset(&zs) != Z_OK) fail(what, ": gzip stream is corrupt");
      } else {
        streamEnd = true;
      }
    } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
      fail(what, ": gzip stream is corrupt (", zs.msg ? zs.msg : "inflate failed", ")");
    } else if (rc == Z_BUF_ERROR && zs.avail_in > 0 && got == 0) {
      fail(what, ": gzip stream is corrupt");
    }
    sinceProgress += got;
    if (progress && sinceProgress > (8u << 20)) {
      sinceProgress = 0;
      if (!progress(bytes ? double(produced) / double(bytes) : 1.0)) fail("loading cancelled");
    }
  }
  if (skipped < skip || produced < bytes)
    fail(what, ": gzip data ends after ", produced, " of ", bytes, " declared bytes");
  // All declared bytes are in: the member must still end (zlib then checks its CRC and length)
  // or go on with trailing data, which is ignored as trailing bytes of a raw file are; a stream
  // cut before its end, or whose check fails, is refused.
  std::uint8_t extra[256];
  while (!memberEnded) {
    if (zs.avail_in == 0) {
      const std::size_t n = std::fread(in.data(), 1, in.size(), file.get());
      if (n == 0) fail(what, ": gzip data is truncated (the stream has no end)");
      zs.next_in = in.data();
      zs.avail_in = static_cast<uInt>(n);
    }
    zs.next_out = extra;
    zs.avail_out = sizeof extra;
    const int rc = inflate(&zs, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_BUF_ERROR && rc != Z_STREAM_END)
      fail(what, ": gzip stream is corrupt (", zs.msg ? zs.msg : "inflate failed", ")");
    if (rc == Z_STREAM_END) break;
    if (zs.avail_out < sizeof extra) break;  // trailing data inside the stream
  }
}

bool isGzipFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[2] = {0, 0};
  in.read(reinterpret_cast<char*>(magic), 2);
  return in.gcount() == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
}

std::vector<std::uint8_t> readHead(const std::string& path, std::size_t maxBytes) {
  std::vector<std::uint8_t> head;
  if (isGzipFile(path)) {
    gzFile gz = gzopen(path.c_str(), "rb");
    if (!gz) fail(baseName(path), ": cannot open");
    head.resize(maxBytes);
    const int n = gzread(gz, head.data(), static_cast<unsigned>(maxBytes));
    gzclose(gz);
    head.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  } else {
    File f(path, "rb");
    head.resize(maxBytes);
    head.resize(std::fread(head.data(), 1, maxBytes, f.get()));
  }
  return head;
}

std::string timeStepRange(std::size_t steps, std::size_t time, const std::string& holder) {
  if (steps == 1)
    return format("time step ", time, " is out of range: ", holder, " holds one step (0)");
  return format("time step ", time, " is out of range: ", holder, " holds ", steps, " steps (0 to ",
                steps - 1, ")");
}

void swapBytes(std::uint8_t* data, std::uint64_t n, std::size_t size) {
  if (size <= 1) return;
  tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n, 1 << 16),
                    [&](const tbb::blocked_range<std::uint64_t>& r) {
                      for (std::uint64_t i = r.begin(); i < r.end(); ++i) {
                        std::uint8_t* p = data + i * size;
                        for (std::size_t a = 0, b = size - 1; a < b; ++a, --b)
                          std::swap(p[a], p[b]);
                      }
                    });
}

std::size_t fileTypeSize(FileType t) {
  switch (t) {
    case FileType::Int8:
    case FileType::UInt8:
      return 1;
    case FileType::Int16:
    case FileType::UInt16:
      return 2;
    case FileType::Int32:
    case FileType::UInt32:
    case FileType::Float32:
      return 4;
    case FileType::Int64:
    case FileType::UInt64:
    case FileType::Float64:
      return 8;
  }
  return 1;
}

const char* fileTypeName(FileType t) {
  switch (t) {
    case FileType::Int8:
      return "int8";
    case FileType::UInt8:
      return "uint8";
    case FileType::Int16:
      return "int16";
    case FileType::UInt16:
      return "uint16";
    case FileType::Int32:
      return "int32";
    case FileType::UInt32:
      return "uint32";
    case FileType::Int64:
      return "int64";
    case FileType::UInt64:
      return "uint64";
    case FileType::Float32:
      return "float32";
    case FileType::Float64:
      return "float64";
  }
  return "?";
}

VoxelType storageTypeFor(FileType t) {
  switch (t) {
    case FileType::UInt8:
      return VoxelType::UInt8;
    case FileType::Int8:
    case FileType::Int16:
      return VoxelType::Int16;
    case FileType::UInt16:
      return VoxelType::UInt16;
    default:
      return VoxelType::Float32;
  }
}

namespace {

template <typename Src>
void convertTyped(const std::uint8_t* src, std::uint8_t* dst, VoxelType dstType, std::uint64_t n) {
  tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, n, 1 << 16),
                    [&](const tbb::blocked_range<std::uint64_t>& r) {
                      for (std::uint64_t i = r.begin(); i < r.end(); ++i) {
                        Src v;
                        std::memcpy(&v, src + i * sizeof(Src), sizeof(Src));
                        if (dstType == VoxelType::Int16)
                          reinterpret_cast<std::int16_t*>(dst)[i] = static_cast<std::int16_t>(v);
                        else
                          reinterpret_cast<float*>(dst)[i] = toFloatVoxel(static_cast<double>(v));
                      }
                    });
}

void convert(const std::uint8_t* src, FileType t, std::uint8_t* dst, VoxelType dstType,
             std::uint64_t n) {
  switch (t) {
    case FileType::Int8:
      return convertTyped<std::int8_t>(src, dst, dstType, n);
    case FileType::Int32:
      return convertTyped<std::int32_t>(src, dst, dstType, n);
    case FileType::UInt32:
      return convertTyped<std::uint32_t>(src, dst, dstType, n);
    case FileType::Int64:
      return convertTyped<std::int64_t>(src, dst, dstType, n);
    case FileType::UInt64:
      return convertTyped<std::uint64_t>(src, dst, dstType, n);
    case FileType::Float64:
      return convertTyped<double>(src, dst, dstType, n);
    default:
      break;
  }
  throw std::logic_error("convert: type needs no conversion");
}

bool storedAsIs(FileType t) {
  return t == FileType::UInt8 || t == FileType::Int16 || t == FileType::UInt16 ||
         t == FileType::Float32;
}

}  // namespace

Volume loadPayload(const std::string& dataPath, std::uint64_t offset, std::uint64_t skip, bool gzip,
                   const Dims& dims, FileType t, bool swap, const std::string& what,
                   const Progress& progress) {
  PayloadPart part{dataPath, offset, skip, checkedVolumeBytes(dims, fileTypeSize(t), what), gzip};
  return loadPayloadParts({part}, dims, t, swap, what, progress);
}

namespace {
/// Refuses a part its file cannot hold, before any allocation.
void checkPart(const PayloadPart& p, const std::string& what) {
  const std::uint64_t size = fileSize(p.path);
  if (!p.gzip) {
    if (p.offset > size || size - p.offset < p.bytes)
      fail(what, ": declares ", p.bytes, " bytes of voxels at byte ", p.offset, " but ",
           baseName(p.path), " holds only ", size, " bytes");
  } else {
    if (p.offset >= size) fail(what, ": data offset ", p.offset, " is beyond the end of the file");
    if (p.bytes + p.skip > maxInflatedBytes(size - p.offset))
      fail(what, ": declares ", p.bytes, " bytes of voxels, more than the ", size - p.offset,
           " compressed bytes of ", baseName(p.path), " can hold");
  }
}

/// Reads one part into dst; progress gets the fraction of all parts done.
void readPart(const PayloadPart& p, std::uint8_t* dst, std::uint64_t before, std::uint64_t total,
              const std::string& what, const Progress& progress) {
  const auto overall = [&](double fraction) {
    return !progress || progress((double(before) + fraction * double(p.bytes)) / double(total));
  };
  if (p.gzip) {
    inflateExactly(p.path, p.offset, p.skip, dst, p.bytes, what,
                   progress ? Progress(overall) : Progress());
    return;
  }
  File f(p.path, "rb");
  f.seek(p.offset);
  constexpr std::uint64_t kChunk = 16u << 20;
  for (std::uint64_t done = 0; done < p.bytes;) {
    const std::uint64_t n = std::min(kChunk, p.bytes - done);
    f.readExactly(dst + done, n, what);
    done += n;
    if (!overall(double(done) / double(p.bytes))) fail("loading cancelled");
  }
}
}  // namespace

Volume loadPayloadParts(const std::vector<PayloadPart>& parts, const Dims& dims, FileType t,
                        bool swap, const std::string& what, const Progress& progress) {
  const std::uint64_t bytes = checkedVolumeBytes(dims, fileTypeSize(t), what);
  std::uint64_t sum = 0;
  for (const PayloadPart& p : parts) {
    if (p.bytes > bytes - sum) fail(what, ": the data files hold more voxels than the volume");
    sum += p.bytes;
  }
  if (sum != bytes) fail(what, ": the data files hold ", sum, " of the ", bytes, " voxel bytes");
  // Validate against what the files can hold before any allocation.
  for (const PayloadPart& p : parts) checkPart(p, what);
  const VoxelType storage = storageTypeFor(t);
  // The volume and, for converted types, the staging copy of the file's voxels.
  const std::uint64_t needed =
      checkedVolumeBytes(dims, voxelSize(storage), what) + (storedAsIs(t) ? 0 : bytes);
  // Voxels stored as they are in one uncompressed run are the file's own pages: no copy, and
  // no memory of Voxplore's (the page cache holds them, and gives them back under pressure).
  if (parts.size() == 1 && !parts[0].gzip && parts[0].skip == 0 && storedAsIs(t) && !swap) {
    if (auto mapped = Volume::mapFile(parts[0].path, parts[0].offset, dims, storage)) {
      if (progress && !progress(1.0)) fail("loading cancelled");
      mapped->source = parts[0].path;
      return std::move(*mapped);
    }
  }
  checkMemoryBudget(needed, what);
  Volume volume(dims, storage);
  std::vector<std::uint8_t> staging;
  std::uint8_t* dst = volume.data();
  if (!storedAsIs(t)) {
    staging.resize(bytes);
    dst = staging.data();
  }
  std::uint64_t done = 0;
  for (const PayloadPart& p : parts) {
    readPart(p, dst + done, done, bytes, what, progress);
    done += p.bytes;
  }
  if (swap) swapBytes(dst, bytes / fileTypeSize(t), fileTypeSize(t));
  if (!storedAsIs(t)) {
    convert(staging.data(), t, volume.data(), storage, bytes / fileTypeSize(t));
    volume.notes().push_back(
        format(fileTypeName(t), " voxels converted to ", voxelTypeName(storage)));
  }
  volume.source = parts.empty() ? std::string() : parts.front().path;
  return volume;
}

PayloadBuffer::PayloadBuffer(const Dims& dims, FileType t, const std::string& what,
                             std::uint64_t extraBytes)
    : type_(t), bytes_(checkedVolumeBytes(dims, fileTypeSize(t), what)) {
  const VoxelType storage = storageTypeFor(t);
  const std::uint64_t volumeBytes = checkedVolumeBytes(dims, voxelSize(storage), what);
  const std::uint64_t staging = storedAsIs(t) ? 0 : bytes_;
  const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() / 4;
  if (volumeBytes > limit || staging > limit || extraBytes > limit)
    fail(what, ": the volume is too large");
  checkMemoryBudget(volumeBytes + staging + extraBytes, what);
  volume_ = Volume(dims, storage);
  dst_ = volume_.data();
  if (!storedAsIs(t)) {
    staging_.resize(bytes_);
    dst_ = staging_.data();
  }
}

Volume PayloadBuffer::finish(bool swap) {
  if (swap) swapBytes(dst_, bytes_ / fileTypeSize(type_), fileTypeSize(type_));
  if (!storedAsIs(type_)) {
    const VoxelType storage = volume_.type();
    convert(staging_.data(), type_, volume_.data(), storage, bytes_ / fileTypeSize(type_));
    volume_.notes().push_back(
        format(fileTypeName(type_), " voxels converted to ", voxelTypeName(storage)));
    std::vector<std::uint8_t>().swap(staging_);
  }
  return std::move(volume_);
}

Volume applyScaling(Volume volume, double slope, double intercept) {
  if (slope == 1.0 && intercept == 0.0) return volume;
  const std::int64_t n = volume.voxelCount();
  Volume out(volume.dims(), VoxelType::Float32, volume.spacing(), volume.origin());
  dispatchVoxelType(volume.type(), [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    const T* src = volume.as<T>();
    float* dst = out.as<float>();
    tbb::parallel_for(tbb::blocked_range<std::int64_t>(0, n, 1 << 16),
                      [&](const tbb::blocked_range<std::int64_t>& r) {
                        for (std::int64_t i = r.begin(); i < r.end(); ++i)
                          dst[i] = toFloatVoxel(slope * double(src[i]) + intercept);
                      });
  });
  out.notes() = volume.notes();
  out.notes().push_back(
      format("values scaled by ", slope, " and offset by ", intercept, " into float32"));
  out.source = volume.source;
  return out;
}

}  // namespace voxplore
