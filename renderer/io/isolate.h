// Running a fragile library call in a forked child process, so that a fault inside the library
// (a damaged file that makes it read wild pointers) becomes one sentence instead of a crash of
// the program. The child shares only what the parent mapped MAP_SHARED before the call (a
// Volume with Volume::Storage::Shared); progress and errors come back through a pipe.
#pragma once

#include <functional>
#include <string>

namespace voxplore {

/// Sends a progress fraction from the isolated work to the parent.
using PostProgress = std::function<void(double)>;

/// Runs `work` in a forked child and waits for it. Every fraction the work posts reaches
/// `progress` in the parent as it arrives; `progress` may throw to stop, which kills the child
/// and rethrows. An exception thrown by `work` is rethrown in the parent as Error with its
/// message. A child killed by a signal throws Error("<crashed> (signal N); the file is
/// damaged"); one that exits abnormally without a message throws Error("<failed>; the file is
/// damaged"). Returns false without running anything when the process cannot fork. The caller
/// must make sure no other thread holds a lock the work takes (the child has one thread).
bool runIsolated(const std::function<void(const PostProgress&)>& work,
                 const std::function<void(double)>& progress, const std::string& crashed,
                 const std::string& failed);

}  // namespace voxplore
