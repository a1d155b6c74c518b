#include "io/isolate.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <exception>
#include <vector>

#include "core/error.h"

namespace voxplore {

namespace {

// Messages on the pipe: a tag byte, then a double (progress) or a length and the text (error).
constexpr char kProgress = 'p', kError = 'e';

/// Moves exactly `size` bytes through `io` (::read or ::write), resuming after signals; false
/// at the end of the stream or on an error (the other side is gone).
template <typename Byte, typename Io>
bool transferAll(int fd, Byte* p, std::size_t size, Io io) {
  while (size > 0) {
    const ssize_t n = io(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= std::size_t(n);
  }
  return true;
}
bool writeAll(int fd, const void* data, std::size_t size) {
  return transferAll(fd, static_cast<const char*>(data), size, ::write);
}
bool readAll(int fd, void* data, std::size_t size) {
  return transferAll(fd, static_cast<char*>(data), size, ::read);
}

int waitFor(pid_t child) {
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

[[noreturn]] void childMain(int fd, const std::function<void(const PostProgress&)>& work) {
  // A fault kills the child plainly (no sanitizer or fuzzer handler reports it as the parent's).
  for (int sig : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT}) ::signal(sig, SIG_DFL);
  ::signal(SIGPIPE, SIG_IGN);  // a parent that stopped listening must not kill us mid-message
  auto sendError = [&](const char* what) {
    const std::uint32_t n = static_cast<std::uint32_t>(std::strlen(what));
    writeAll(fd, &kError, 1);
    writeAll(fd, &n, sizeof n);
    writeAll(fd, what, n);
  };
  try {
    work([&](double fraction) {
      writeAll(fd, &kProgress, 1);
      writeAll(fd, &fraction, sizeof fraction);
    });
  } catch (const std::exception& e) {
    sendError(e.what());
    ::_exit(1);
  } catch (...) {
    sendError("unknown error");
    ::_exit(1);
  }
  ::_exit(0);
}

}  // namespace

bool runIsolated(const std::function<void(const PostProgress&)>& work,
                 const std::function<void(double)>& progress, const std::string& crashed,
                 const std::string& failed) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return false;
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return false;
  }
  if (child == 0) {
    ::close(fds[0]);
    childMain(fds[1], work);
  }
  ::close(fds[1]);
  std::string message;
  bool haveMessage = false;
  try {
    char tag = 0;
    while (readAll(fds[0], &tag, 1)) {
      if (tag == kProgress) {
        double fraction = 0;
        if (!readAll(fds[0], &fraction, sizeof fraction)) break;
        if (progress) progress(fraction);
      } else if (tag == kError) {
        std::uint32_t n = 0;
        if (!readAll(fds[0], &n, sizeof n) || n > (1u << 20)) break;
        std::vector<char> text(n);
        if (!readAll(fds[0], text.data(), n)) break;
        message.assign(text.begin(), text.end());
        haveMessage = true;
      } else {
        break;
      }
    }
  } catch (...) {
    // Stopped by progress (cancelled): end the child, then pass the reason on.
    ::kill(child, SIGKILL);
    ::close(fds[0]);
    waitFor(child);
    throw;
  }
  ::close(fds[0]);
  const int status = waitFor(child);
  if (WIFSIGNALED(status)) fail(crashed, " (signal ", WTERMSIG(status), "); the file is damaged");
  if (haveMessage) fail(message);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) fail(failed, "; the file is damaged");
  return true;
}

}  // namespace voxplore
