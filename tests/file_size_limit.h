// A full disk on demand, for the tests of every writer (GoogleTest and QtTest alike: it needs
// neither): while a FileSizeLimit lives, writes to regular files past a size fail with EFBIG.
#pragma once

#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <stdexcept>

namespace voxplore::test {

/// While alive, writes to regular files past `bytes` fail with EFBIG, as writes to a full disk
/// fail: lowers this process's soft RLIMIT_FSIZE and ignores SIGXFSZ (which would kill it),
/// restoring both when it dies. Tests run one at a time, so nothing else writes meanwhile.
/// Throws std::runtime_error when the limit cannot be set (the test then fails).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    rlimit limit = saved_;
    limit.rlim_cur = saved_.rlim_max == RLIM_INFINITY ? bytes : std::min(bytes, saved_.rlim_max);
    if (setrlimit(RLIMIT_FSIZE, &limit) != 0)
      throw std::runtime_error("cannot lower RLIMIT_FSIZE for a full-disk test");
    previous_ = signal(SIGXFSZ, SIG_IGN);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    signal(SIGXFSZ, previous_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;

 private:
  rlimit saved_{};
  sighandler_t previous_ = SIG_DFL;
};

}  // namespace voxplore::test
