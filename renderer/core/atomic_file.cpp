#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <random>

#include "core/error.h"
#include "core/file_info.h"

namespace voxplore {

namespace fs = std::filesystem;

namespace {

std::string folderOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

/// Removes the temporary files of saves to `path` whose process no longer runs (a save killed
/// before its rename), so killed saves do not pile up beside the user's file.
void removeStaleTemporaries(const std::string& path) {
  const fs::path target(path);
  const std::string prefix = target.filename().string() + ".tmp";
  // Only names tempPathBeside makes: prefix, a pid, '-', 16 hex digits.
  auto parsePid = [&](const std::string& name) -> pid_t {
    // The pid has 1 to 7 digits.
    if (name.size() < prefix.size() + 18 || name.size() > prefix.size() + 24 ||
        name.compare(0, prefix.size(), prefix) != 0)
      return 0;
    const std::size_t dash = name.size() - 17;
    if (name[dash] != '-') return 0;
    for (std::size_t i = dash + 1; i < name.size(); ++i)
      if (!std::isxdigit(static_cast<unsigned char>(name[i]))) return 0;
    std::int64_t pid = 0;
    for (std::size_t i = prefix.size(); i < dash; ++i) {
      if (!std::isdigit(static_cast<unsigned char>(name[i]))) return 0;
      pid = pid * 10 + (name[i] - '0');
    }
    return pid > 0 && pid <= (1 << 22) ? static_cast<pid_t>(pid) : 0;
  };
  std::error_code ec;
  const auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(folderOf(path), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const pid_t pid = parsePid(name);
    if (pid == 0 || pid == ::getpid()) continue;
    std::error_code st;
    if (!fs::is_regular_file(fs::symlink_status(it->path(), st))) continue;
    // A save in progress writes its file; one untouched for 5 minutes whose process is gone
    // (here: a process of another PID namespace looks gone, hence the age) was killed.
    const auto written = fs::last_write_time(it->path(), st);
    if (st || now - written < std::chrono::minutes(5)) continue;
    if (::kill(pid, 0) != 0 && errno == ESRCH) {
      std::error_code rm;
      fs::remove(it->path(), rm);
    }
  }
}

/// A temporary path beside `path` for atomic replacement: "<path>.tmp<pid>-<16 hex digits>",
/// unique and naming the process, so a later save can remove what a killed one left.
std::string tempPathBeside(const std::string& path) {
  std::random_device rd;
  const std::uint64_t r = (std::uint64_t(rd()) << 32) ^ rd();
  return format(path, ".tmp", ::getpid(), "-", std::hex, std::setw(16), std::setfill('0'), r);
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(tempPathBeside(path_)) {
  // O_EXCL | O_NOFOLLOW: never write through a file or link that is already there.
  fd_ = ::open(tmp_.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    const int e = errno;
    std::error_code ec;
    if (e == ENOENT && !fs::is_directory(folderOf(path_), ec))
      voxplore::fail(baseName(path_), ": cannot write, the folder ", folderOf(path_),
                     " does not exist");
    fail(std::strerror(e));
  }
}

AtomicFile::~AtomicFile() {
  removeTemporary();
}

void AtomicFile::removeTemporary() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!committed_) ::unlink(tmp_.c_str());
}

void AtomicFile::fail(const std::string& cause) const {
  struct stat st;
  const bool earlier = ::lstat(path_.c_str(), &st) == 0;
  voxplore::fail(baseName(path_), ": cannot write (", cause, "); ",
                 earlier ? "the earlier file is unchanged" : "the file was not created");
}

void AtomicFile::write(const void* data, std::size_t n) {
  writeAt(size_, data, n);
}

void AtomicFile::writeAt(std::uint64_t offset, const void* data, std::size_t n) {
  if (fd_ < 0) fail("the file is already closed");
  const char* p = static_cast<const char*>(data);
  std::uint64_t at = offset;
  // A short write is not an error by itself (a signal, a file-size limit reached midway): go on
  // until every byte is written or the system names the error.
  while (n > 0) {
    const ssize_t done = ::pwrite(fd_, p, n, static_cast<off_t>(at));
    if (done < 0 && errno == EINTR) continue;
    if (done < 0) fail(std::strerror(errno));
    if (done == 0) fail("the file system took no bytes");
    p += done;
    at += static_cast<std::uint64_t>(done);
    n -= static_cast<std::size_t>(done);
  }
  if (at > size_) size_ = at;
}

std::size_t AtomicFile::readAt(std::uint64_t offset, void* data, std::size_t n) const {
  if (fd_ < 0) return 0;
  char* p = static_cast<char*>(data);
  std::size_t total = 0;
  while (total < n) {
    const ssize_t got = ::pread(fd_, p + total, n - total, static_cast<off_t>(offset + total));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    total += static_cast<std::size_t>(got);
  }
  return total;
}

void AtomicFile::commit() {
  if (fd_ < 0) fail("the file is already closed");
  // Errors the file system reports late (delayed allocation, NFS) surface at fsync or close.
  if (::fsync(fd_) != 0) fail(std::strerror(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(std::strerror(errno));
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail(std::strerror(errno));
  committed_ = true;
  // Make the rename itself durable, then tidy up after saves that were killed.
  const int dir = ::open(folderOf(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    const int rc = ::fsync(dir);
    const int e = errno;
    ::close(dir);
    // (Some file systems cannot sync a folder at all: EINVAL.)
    if (rc != 0 && e != EINVAL)
      voxplore::fail(baseName(path_), ": written, but syncing its folder failed (",
                     std::strerror(e), "), so the new file may not survive a power cut");
  }
  removeStaleTemporaries(path_);
}

void writeFileAtomic(const std::string& path, std::string_view bytes) {
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

}  // namespace voxplore
