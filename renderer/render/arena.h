// The renderers' task arenas: one per thread count, made once and shared by every frame.
#pragma once

#include <tbb/task_arena.h>

namespace voxplore {

/// The task arena of `threads` worker threads (<= 0: all cores), made on first use and kept: a
/// fresh arena each frame or interaction costs its threads' waking and sleeping again. Frames of
/// any renderer and thread may run in it at once. (Never destroyed: at exit, TBB may already be
/// shutting down.)
tbb::task_arena& arenaFor(int threads);

}  // namespace voxplore
