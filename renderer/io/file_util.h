// Small helpers shared by the readers: bounded file reads, gzip inflation stopped at a declared
// size, endian swaps and conversion of foreign voxel types. Names and sizes of files come from
// core/file_info.h and files are written through core/atomic_file.h (both included here for
// the code that includes this header).
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/file_info.h"
#include "core/volume.h"

namespace voxplore {

/// RAII FILE*.
class File {
 public:
  File(const std::string& path, const char* mode);
  ~File();
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  std::FILE* get() const { return f_; }
  /// Reads exactly n bytes at the current position or throws Error naming `what`.
  void readExactly(void* dst, std::size_t n, const std::string& what);
  void seek(std::uint64_t offset);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

/// Inflates a gzip (or zlib) stream starting at byte `offset` of the file, discards the first
/// `skip` inflated bytes, then fills exactly `bytes` bytes of `dst`. Stops at the declared size
/// (a longer stream is not read further); a short or corrupt stream is an Error naming `what`.
/// Calls progress(fraction) now and then; returning false cancels with an Error.
void inflateExactly(const std::string& path, std::uint64_t offset, std::uint64_t skip,
                    std::uint8_t* dst, std::uint64_t bytes, const std::string& what,
                    const Progress& progress);

/// The most bytes a deflate stream of `compressedBytes` can inflate to (ratio 1032:1): a
/// declared size beyond it cannot be held by the file and is refused before allocating.
std::uint64_t maxInflatedBytes(std::uint64_t compressedBytes);

/// True when the first bytes of the file are the gzip magic.
bool isGzipFile(const std::string& path);

/// Reads the start of a file (at most `maxBytes`), gunzipping it when it is gzip.
std::vector<std::uint8_t> readHead(const std::string& path, std::size_t maxBytes);

/// "time step T is out of range: the file holds N steps (0 to N-1)", for readers of files with
/// time steps (the caller puts the file's name first).
std::string timeStepRange(std::size_t steps, std::size_t time,
                          const std::string& holder = "the file");

/// Swaps the bytes of n elements of size `size` in place.
void swapBytes(std::uint8_t* data, std::uint64_t n, std::size_t size);

/// Scalar types that files hold, before conversion to a VoxelType.
enum class FileType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };
std::size_t fileTypeSize(FileType t);
const char* fileTypeName(FileType t);
/// The VoxelType a file type is stored as (int8 -> int16; 32/64-bit ints, float64 -> float32).
VoxelType storageTypeFor(FileType t);

/// Applies value = slope * stored + intercept (NIfTI scl_slope/scl_inter); the result is float32
/// unless the mapping is the identity. Returns the new volume (or the same one moved).
Volume applyScaling(Volume volume, double slope, double intercept);

/// Loads the raw payload of `bytes` at `offset` (raw or gzip) into a new volume of file type
/// `t`, swapping bytes when `swap`. Shared by the raw, NRRD and NIfTI readers.
/// `skip` counts inflated bytes to discard first (gzip only: NIfTI's vox_offset in a .nii.gz).
/// The declared size is checked against the bytes in the file before allocating.
Volume loadPayload(const std::string& dataPath, std::uint64_t offset, std::uint64_t skip, bool gzip,
                   const Dims& dims, FileType t, bool swap, const std::string& what,
                   const Progress& progress);

/// The voxels of a file type that a reader decodes itself (text, base64, blocks): the buffer
/// holds `dims` values of type `t` in the file's byte order, in the volume itself when `t` is
/// stored as it is, else in a staging copy. The constructor checks the memory budget (with
/// `extraBytes` more the reader needs meanwhile) before allocating.
class PayloadBuffer {
 public:
  PayloadBuffer(const Dims& dims, FileType t, const std::string& what,
                std::uint64_t extraBytes = 0);
  std::uint8_t* data() { return dst_; }
  std::uint64_t bytes() const { return bytes_; }
  /// "time step T is out of range: the file holds N steps (0 to N-1)", for readers of files with
  /// time steps (the caller puts the file's name first).
  std::string timeStepRange(std::size_t steps, std::size_t time,
                            const std::string& holder = "the file");

  /// Swaps the bytes when `swap`, converts a foreign type (with a note) and returns the volume.
  Volume finish(bool swap);

 private:
  FileType type_;
  Volume volume_;
  std::vector<std::uint8_t> staging_;
  std::uint8_t* dst_ = nullptr;
  std::uint64_t bytes_ = 0;
};

/// One run of a volume's voxels in a file: `bytes` bytes (inflated, when `gzip`) at `offset`,
/// after `skip` inflated bytes. A volume may be split over several files (one per slice).
struct PayloadPart {
  std::string path;
  std::uint64_t offset = 0;
  std::uint64_t skip = 0;
  std::uint64_t bytes = 0;
  bool gzip = false;  ///< a gzip or zlib stream
};

/// Loads a volume whose voxels are the parts one after the other (x fastest), as loadPayload
/// does: each part is checked against its file, and the whole against the memory budget, before
/// allocating; progress covers all parts. The parts' bytes must add up to the volume's.
Volume loadPayloadParts(const std::vector<PayloadPart>& parts, const Dims& dims, FileType t,
                        bool swap, const std::string& what, const Progress& progress);

}  // namespace voxplore
