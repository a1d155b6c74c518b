// The HDF5 reader's access to a file: the HDF5 error stack as one sentence's detail, the
// signature check, and opening the file read-only.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include "core/error.h"
#include "io/hdf5_internal.h"

namespace voxplore::hdf5detail {

namespace {

herr_t noteFailure(unsigned, const H5E_error2_t* error, void* data) {
  auto* out = static_cast<Hdf5Failure*>(data);
  if (!error) return 0;
  if (error->min_num == H5E_TRUNCATED) out->truncated = true;
  if (out->description.empty() && error->desc && error->desc[0]) {
    try {
      out->description = error->desc;
    } catch (...) {
      return -1;
    }
  }
  return 0;
}

}  // namespace

/// Reads and clears the HDF5 error stack.
Hdf5Failure hdf5Failure() {
  Hdf5Failure failure;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, noteFailure, &failure);
  H5Eclear2(H5E_DEFAULT);
  return failure;
}

/// " (most specific HDF5 error description)" for the failure just reported, or "".
std::string hdf5Detail() {
  const std::string d = hdf5Failure().description;
  return d.empty() ? std::string() : " (" + d + ")";
}

/// Turns off HDF5's printing of its error stack; the callers report errors themselves.
void silenceHdf5() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

/// Looks for the HDF5 signature at 0, 512, 1024, 2048, ... (the possible superblock offsets).
Signature findSignature(const std::string& path, std::string* why) {
  static constexpr unsigned char kMagic[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    if (why) *why = "is a directory";
    return Signature::Unreadable;
  }
  errno = 0;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) {
    if (why) *why = errno ? std::strerror(errno) : "cannot open";
    return Signature::Unreadable;
  }
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) return Signature::Absent;
  for (std::uint64_t offset = 0; offset + sizeof kMagic <= size;
       offset = offset == 0 ? 512 : offset * 2) {
    unsigned char buffer[sizeof kMagic];
    if (std::fseek(f.get(), static_cast<long>(offset), SEEK_SET) != 0) break;
    if (std::fread(buffer, 1, sizeof buffer, f.get()) != sizeof buffer) break;
    if (std::memcmp(buffer, kMagic, sizeof kMagic) == 0) return Signature::Present;
    if (offset > (std::uint64_t{1} << 40)) break;
  }
  return Signature::Absent;
}

/// Opens the file read-only; the caller holds the HDF5 lock.
Hid openFile(const std::string& path, const std::string& name) {
  std::string why;
  switch (findSignature(path, &why)) {
    case Signature::Unreadable:
      fail(name, ": cannot open the file (", why, ")");
    case Signature::Absent:
      fail(name, ": not an HDF5 file");
    case Signature::Present:
      break;
  }
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid()) fail(name, ": cannot set up HDF5 file access", hdf5Detail());
#if H5_VERSION_GE(1, 10, 7)
  // Keep HDF5's file locking but do not fail on file systems without locks (NFS etc.).
  H5Pset_file_locking(fapl.get(), true, true);
#endif
  Hid file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!file.valid()) {
    const Hdf5Failure failure = hdf5Failure();
    if (failure.truncated) {
      std::error_code ec;
      const std::uintmax_t size = std::filesystem::file_size(path, ec);
      fail(name, ": the HDF5 file is truncated (", ec ? 0 : size,
           " bytes on disk, fewer than its superblock records)");
    }
    fail(name, ": cannot open the HDF5 file",
         failure.description.empty() ? std::string() : " (" + failure.description + ")");
  }
  return file;
}

}  // namespace voxplore::hdf5detail
