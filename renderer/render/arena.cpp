#include "render/arena.h"

#include <map>
#include <memory>
#include <mutex>

namespace voxplore {

tbb::task_arena& arenaFor(int threads) {
  if (threads <= 0) threads = tbb::this_task_arena::max_concurrency();
  static std::mutex mutex;
  static auto* arenas = new std::map<int, std::unique_ptr<tbb::task_arena>>;
  std::lock_guard lock(mutex);
  std::unique_ptr<tbb::task_arena>& arena = (*arenas)[threads];
  if (!arena) arena = std::make_unique<tbb::task_arena>(threads);
  return *arena;
}

}  // namespace voxplore
