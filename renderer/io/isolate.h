// Running a fragile library call in a forked child process, so that a fault inside the library
// (a damaged file that makes it read wild pointers) becomes one sentence instead of a crash of
// the program, and a hang inside it (a file or disk that never answers) can be cancelled or
// times out instead of blocking the program. The child shares only what the parent mapped
// MAP_SHARED before the call (a Volume with Volume::Storage::Shared); progress and errors come
// back through a pipe.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace voxplore {

/// Sends a progress fraction from the isolated work to the parent.
using PostProgress = std::function<void(double)>;

/// How long isolated work may post no progress before it counts as hung: generous, for a slow
/// network disk, since a live child is only ever this silent inside one library call.
inline constexpr std::chrono::milliseconds kDefaultStallTimeout{std::chrono::seconds(60)};

/// How often the parent calls `progress` when the child posts nothing, so cancel is seen soon.
inline constexpr std::chrono::milliseconds kCancelPollInterval{50};

/// What runIsolated says when the work fails, and how long the work may stay silent.
struct IsolatedCall {
  /// "<file>: the HDF5 library crashed ..."; " (signal N); the file is damaged" is added.
  std::string crashed;
  /// "<file>: the HDF5 library failed ..."; "; the file is damaged" is added.
  std::string failed;
  /// "<file>: the HDF5 library stopped responding ..."; " (no progress for N s); the load was
  /// stopped" is added.
  std::string stalled;
  /// The child is killed when it posts no progress for this long.
  std::chrono::milliseconds stallTimeout = kDefaultStallTimeout;
};

/// Runs `work` in a forked child and waits for it. Every fraction the work posts reaches
/// `progress` in the parent as it arrives, and while the child posts nothing `progress` is
/// called again with the last fraction every kCancelPollInterval; `progress` may throw to stop
/// (cancel), which kills and reaps the child and rethrows. An exception thrown by `work` is
/// rethrown in the parent as Error with its message. A child killed by a signal throws
/// Error("<crashed> (signal N); the file is damaged"); one that exits abnormally without a
/// message throws Error("<failed>; the file is damaged"); one that posts nothing for
/// `stallTimeout` is killed and reaped and throws Error("<stalled> (no progress for N s); the
/// load was stopped"). No child is left behind, not even as a zombie. Returns false without
/// running anything when the process cannot fork. The caller must make sure no other thread
/// holds a lock the work takes (the child has one thread).
bool runIsolated(const std::function<void(const PostProgress&)>& work,
                 const std::function<void(double)>& progress, const IsolatedCall& call);

/// The sentences of an IsolatedCall for `library` ("the HDF5 library", "GDCM") reading `what`
/// ("this file's metadata") of the file `name`: "<name>: <library> crashed reading <what>", and
/// the same with "failed" and "stopped responding".
IsolatedCall libraryCall(const std::string& name, const std::string& library,
                         const std::string& what);

/// Runs `check` (a walk of a file through a fragile library, which swallows the library's own
/// errors so that only a fault, an abnormal exit or a stall of the child counts) in a forked
/// child through runIsolated, once per file and `kind`: a file whose check passed is remembered
/// by its path, size and modification time, and not checked again by the same kind. Throws as
/// runIsolated does; does nothing when the process cannot fork. The caller must make sure no
/// other thread holds a lock the check takes.
void checkFileInChild(const std::string& kind, const std::string& path,
                      const std::function<void(const PostProgress&)>& check,
                      const std::function<void(double)>& progress, const IsolatedCall& call);

/// Runs `check` on each of `paths` not yet checked by `kind`, all in one forked child (a fork
/// per file costs more than the check of a small file), and remembers them all as
/// checkFileInChild does when every check passes. When one fails, nothing is remembered and
/// nothing is thrown: checkFileInChild, called as each file is read, finds it and names it.
/// `check` throws to fail. The caller must make sure no other thread holds a lock `check`
/// takes.
void checkFilesInChild(const std::string& kind, const std::vector<std::string>& paths,
                       const std::function<void(const std::string&)>& check,
                       const IsolatedCall& call);

}  // namespace voxplore
