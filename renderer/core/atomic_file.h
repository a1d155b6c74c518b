// Atomic file replacement, the one way the library writes a file: the bytes go to a temporary
// file beside the target, every write is checked (short writes, errors), the file is synced and
// closed (checked too), and only then is it renamed over the target and its folder synced. A
// failure anywhere throws one sentence naming the file and the cause, removes the temporary
// file and leaves any earlier file of that name as it was.
//
// It lives in core/, the bottom layer, because writers of every layer use it: core/ itself
// (transfer function files), io/ (images, NRRD volumes), session/ (sessions) and the
// application (autosave, reports). Below io/ it keeps core/ from depending on io/; it needs nothing
// but the C library, core/error.h and core/file_info.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace voxplore {

/// A file being written beside `path`; it replaces `path` only when commit() succeeds.
class AtomicFile {
 public:
  /// Creates the temporary file beside `path` (never through an existing file or link);
  /// throws Error ("out.png: cannot write (Permission denied); ...") when it cannot.
  explicit AtomicFile(std::string path);
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends `n` bytes after the furthest byte written so far; throws Error on any failure.
  void write(const void* data, std::size_t n);
  /// Appends a string's bytes.
  void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }
  /// Writes `n` bytes at `offset` (for encoders that seek back); throws Error on any failure.
  void writeAt(std::uint64_t offset, const void* data, std::size_t n);
  /// Reads up to `n` bytes at `offset` back from the temporary file; returns the bytes read.
  std::size_t readAt(std::uint64_t offset, void* data, std::size_t n) const;
  /// The size of the temporary file: one past the furthest byte written.
  std::uint64_t size() const { return size_; }

  /// Syncs and closes the temporary file, renames it over the target and syncs the folder;
  /// throws Error when any step fails (the earlier file, if any, then stays as it was).
  void commit();

  /// Throws the Error for a write that failed with `cause` ("No space left on device"):
  /// "<name>: cannot write (<cause>); the earlier file is unchanged" or "...; the file was not
  /// created". The temporary file is removed when this object dies.
  [[noreturn]] void fail(const std::string& cause) const;

  /// The target's path.
  const std::string& path() const { return path_; }

 private:
  void removeTemporary();

  std::string path_;
  std::string tmp_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  bool committed_ = false;
};

/// Writes `bytes` to `path` atomically through AtomicFile; throws Error on any failure.
void writeFileAtomic(const std::string& path, std::string_view bytes);

}  // namespace voxplore
