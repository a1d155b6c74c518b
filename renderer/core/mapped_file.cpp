#include "core/mapped_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/error.h"

namespace voxplore {

namespace {

/// What the SIGBUS handler may read: plain atomics, no locks, no allocation.
struct Slot {
  std::atomic<std::uintptr_t> begin{0}, end{0};
  std::atomic<bool> faulted{false};
};
constexpr int kSlots = 256;
std::array<Slot, kSlots> slots;

/// What the rest of the program keeps of each mapping (never read by the handler).
struct Source {
  std::string path;
  int fd = -1;  ///< kept open: the file mapped, even once a new one takes its name
  std::uintmax_t size = 0;
  std::int64_t mtimeNs = 0;
};
std::mutex sourcesMutex;
std::array<Source, kSlots> sources;

/// On unless VOXPLORE_MAP_FILES=0 (for A/B figures of mapped against read loads).
std::atomic<bool> enabled{[] {
  const char* v = std::getenv("VOXPLORE_MAP_FILES");
  return !(v && std::string(v) == "0");
}()};
struct sigaction previousBus;

std::uintptr_t pageSize() {
  static const auto size = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  return size;
}

/// A page of a mapped file past its end: a zero page in its place, and the mapping marked. Any
/// other SIGBUS is handed to the action that was there before (by default, the end of the
/// program).
void onBus(int sig, siginfo_t* info, void* context) {
  const auto addr = reinterpret_cast<std::uintptr_t>(info->si_addr);
  for (Slot& s : slots) {
    const std::uintptr_t b = s.begin.load(std::memory_order_acquire);
    if (b == 0 || addr < b || addr >= s.end.load(std::memory_order_acquire)) continue;
    void* page = reinterpret_cast<void*>(addr & ~(pageSize() - 1));
    if (::mmap(page, pageSize(), PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED,
               -1, 0) == MAP_FAILED)
      break;
    s.faulted.store(true, std::memory_order_release);
    return;  // the access runs again, on the zero page
  }
  if (previousBus.sa_flags & SA_SIGINFO) {
    if (previousBus.sa_sigaction) return previousBus.sa_sigaction(sig, info, context);
  } else if (previousBus.sa_handler != SIG_DFL && previousBus.sa_handler != SIG_IGN) {
    return previousBus.sa_handler(sig);
  }
  ::signal(SIGBUS, SIG_DFL);  // the fault repeats on return, now with the default action
}

void installHandler() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa {};
    sa.sa_sigaction = onBus;
    sa.sa_flags = SA_SIGINFO | SA_NODEFER;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGBUS, &sa, &previousBus);
  });
}

std::int64_t mtimeNs(const struct stat& st) {
  return std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

}  // namespace

bool fileMappingEnabled() {
  return enabled.load();
}

void setFileMappingEnabled(bool on) {
  enabled.store(on);
}

std::optional<FileMapping> mapFileRange(const std::string& path, std::uint64_t offset,
                                        std::uint64_t bytes, std::size_t padding) {
  if (!enabled.load() || bytes == 0) return std::nullopt;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || std::uint64_t(st.st_size) < offset ||
      std::uint64_t(st.st_size) - offset < bytes) {
    ::close(fd);
    return std::nullopt;
  }
  const std::uint64_t page = pageSize();
  const std::uint64_t lead = offset % page;
  const std::uint64_t fileLength = (lead + bytes + page - 1) / page * page;
  const std::uint64_t length = (lead + bytes + padding + page - 1) / page * page;
  // Zero pages for all of it first, then the file over the part it holds: the padding past the
  // file's pages stays zero. The address is 2 MiB aligned with the file offset, so that the
  // page cache's large folios can be mapped as huge pages (fewer TLB misses for the gathers).
  constexpr std::uint64_t kHuge = std::uint64_t(2) << 20;
  void* reserved = ::mmap(nullptr, length + kHuge, PROT_READ | PROT_WRITE,
                          MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (reserved == MAP_FAILED) {
    ::close(fd);
    return std::nullopt;
  }
  const auto start = reinterpret_cast<std::uintptr_t>(reserved);
  const std::uintptr_t phase = (offset - lead) % kHuge;
  const std::uintptr_t aligned = (start - phase + kHuge - 1) / kHuge * kHuge + phase;
  if (aligned > start) ::munmap(reserved, aligned - start);
  if (aligned + length < start + length + kHuge)
    ::munmap(reinterpret_cast<void*>(aligned + length), start + length + kHuge - aligned - length);
  void* base = reinterpret_cast<void*>(aligned);
  void* file = ::mmap(base, fileLength, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_FIXED, fd,
                      static_cast<off_t>(offset - lead));
  if (file == MAP_FAILED) {
    ::munmap(base, length);
    ::close(fd);
    return std::nullopt;
  }
  ::madvise(base, fileLength, MADV_HUGEPAGE);  // (advice: where the kernel cannot, no matter)
  installHandler();
  FileMapping m;
  m.base = static_cast<std::uint8_t*>(base);
  m.length = length;
  m.data = m.base + lead;
  for (int i = 0; i < kSlots && m.slot < 0; ++i) {
    std::uintptr_t free = 0;
    if (slots[std::size_t(i)].end.compare_exchange_strong(free, 1)) m.slot = i;
  }
  if (m.slot < 0) {  // every entry taken: read the file instead
    ::munmap(base, length);
    ::close(fd);
    return std::nullopt;
  }
  {
    const std::lock_guard<std::mutex> lock(sourcesMutex);
    sources[std::size_t(m.slot)] = {path, fd, std::uintmax_t(st.st_size), mtimeNs(st)};
  }
  Slot& s = slots[std::size_t(m.slot)];
  s.faulted.store(false);
  s.end.store(reinterpret_cast<std::uintptr_t>(m.base) + fileLength, std::memory_order_release);
  s.begin.store(reinterpret_cast<std::uintptr_t>(m.base), std::memory_order_release);
  // The bytes of the file's last page after the voxels are padding too: zero, as for any volume.
  const std::uint64_t tail = std::min<std::uint64_t>(padding, fileLength - lead - bytes);
  if (tail > 0 && std::uint64_t(st.st_size) > offset + bytes) std::memset(m.data + bytes, 0, tail);
  return m;
}

void unmapFileRange(const FileMapping& m) {
  if (!m.base) return;
  if (m.slot >= 0) {
    Slot& s = slots[std::size_t(m.slot)];
    s.begin.store(0, std::memory_order_release);
    ::munmap(m.base, m.length);
    {
      const std::lock_guard<std::mutex> lock(sourcesMutex);
      Source& src = sources[std::size_t(m.slot)];
      if (src.fd >= 0) ::close(src.fd);
      src = Source{};
    }
    s.faulted.store(false);
    s.end.store(0, std::memory_order_release);  // free for the next mapping
    return;
  }
  ::munmap(m.base, m.length);
}

std::string fileMappingProblem(const FileMapping& m) {
  if (m.slot < 0) return {};
  Source src;
  {
    const std::lock_guard<std::mutex> lock(sourcesMutex);
    src = sources[std::size_t(m.slot)];
  }
  const std::string name = std::filesystem::path(src.path).filename().string();
  const char* reopen = "; reopen it to see what it holds now";
  // (the mapping holds the file opened: one replaced by another of its name is no change)
  struct stat st {};
  const bool known = src.fd >= 0 && ::fstat(src.fd, &st) == 0;
  if (slots[std::size_t(m.slot)].faulted.load(std::memory_order_acquire) ||
      (known && std::uintmax_t(st.st_size) < src.size))
    return format(name, ": the file was cut short while open (its missing voxels read as zero)",
                  reopen);
  if (known && (std::uintmax_t(st.st_size) != src.size || mtimeNs(st) != src.mtimeNs))
    return format(name,
                  ": the file changed on disk while open (the view may mix old and new voxels)",
                  reopen);
  return {};
}

}  // namespace voxplore
