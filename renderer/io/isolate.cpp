#include "io/isolate.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>
#include <set>
#include <thread>

#include "core/error.h"

namespace voxplore {

namespace {

using Clock = std::chrono::steady_clock;

// Messages on the pipe: a tag byte, then a double (progress) or a length and the text (error).
// The child writes each message with one write, so a message is never split by another.
constexpr char kProgress = 'p', kError = 'e';
constexpr std::uint32_t kMaxErrorBytes = 1u << 20;

/// Writes all bytes, resuming after signals; false when the parent is gone.
bool writeAll(int fd, const char* p, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= std::size_t(n);
  }
  return true;
}

[[noreturn]] void childMain(int fd, const std::function<void(const PostProgress&)>& work) {
  // A fault kills the child plainly (no sanitizer or fuzzer handler reports it as the parent's).
  for (int sig : {SIGSEGV, SIGBUS, SIGILL, SIGFPE, SIGABRT}) ::signal(sig, SIG_DFL);
  ::signal(SIGPIPE, SIG_IGN);  // a parent that stopped listening must not kill us mid-message
  auto sendError = [&](const char* what) {
    const std::uint32_t n =
        std::min<std::uint32_t>(static_cast<std::uint32_t>(std::strlen(what)), kMaxErrorBytes);
    std::string message(1, kError);
    message.append(reinterpret_cast<const char*>(&n), sizeof n);
    message.append(what, n);
    writeAll(fd, message.data(), message.size());
  };
  try {
    work([&](double fraction) {
      char message[1 + sizeof fraction];
      message[0] = kProgress;
      std::memcpy(message + 1, &fraction, sizeof fraction);
      writeAll(fd, message, sizeof message);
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

/// The forked child, killed and reaped when the parent leaves early (cancel, stall, error).
class Child {
 public:
  explicit Child(pid_t pid) : pid_(pid) {}
  ~Child() {
    if (!reaped_) killAndReap();
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// Reaps the child if it has ended; true then, with its wait status in `status`.
  bool tryReap(int& status) {
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_ || (r < 0 && errno == ECHILD)) {
      // (ECHILD: reaped elsewhere already, its status unknown; taken as a clean exit.)
      if (r < 0) status = 0;
      reaped_ = true;
    }
    return reaped_;
  }

  /// SIGKILL, then reaping. A child stuck in the kernel (a read from a hung network disk) dies
  /// only when that call returns, so after two seconds a detached thread waits for it instead
  /// of the caller; either way no zombie stays.
  void killAndReap() {
    ::kill(pid_, SIGKILL);
    reaped_ = true;  // from here on the pid is never signalled again
    int status = 0;
    for (int i = 0; i < 200; ++i) {
      const pid_t r = ::waitpid(pid_, &status, WNOHANG);
      if (r == pid_ || (r < 0 && errno != EINTR)) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::thread([pid = pid_] {
      int s = 0;
      while (::waitpid(pid, &s, 0) < 0 && errno == EINTR) {
      }
    }).detach();
  }

 private:
  pid_t pid_;
  bool reaped_ = false;
};

/// The parent's end of the pipe, closed when the parent leaves.
struct Fd {
  int fd;
  ~Fd() { close(); }
  void close() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

/// Splits the bytes from the pipe into messages.
class Inbox {
 public:
  /// Appends bytes; calls onProgress(fraction) per complete progress message and keeps the
  /// error text. False on bytes that are no message (the child's stream is broken).
  template <typename OnProgress>
  bool take(const char* data, std::size_t n, OnProgress&& onProgress) {
    bytes_.append(data, n);
    std::size_t at = 0;
    bool ok = true;
    while (at < bytes_.size()) {
      const char tag = bytes_[at];
      if (tag == kProgress) {
        double fraction = 0;
        if (bytes_.size() - at < 1 + sizeof fraction) break;
        std::memcpy(&fraction, bytes_.data() + at + 1, sizeof fraction);
        at += 1 + sizeof fraction;
        onProgress(fraction);
      } else if (tag == kError) {
        std::uint32_t length = 0;
        if (bytes_.size() - at < 1 + sizeof length) break;
        std::memcpy(&length, bytes_.data() + at + 1, sizeof length);
        if (length > kMaxErrorBytes) {
          ok = false;
          break;
        }
        if (bytes_.size() - at < 1 + sizeof length + length) break;
        error_.assign(bytes_, at + 1 + sizeof length, length);
        haveError_ = true;
        at += 1 + sizeof length + length;
      } else {
        ok = false;
        break;
      }
    }
    bytes_.erase(0, at);
    return ok;
  }
  bool haveError() const { return haveError_; }
  const std::string& error() const { return error_; }

 private:
  std::string bytes_;
  std::string error_;
  bool haveError_ = false;
};

}  // namespace

bool runIsolated(const std::function<void(const PostProgress&)>& work,
                 const std::function<void(double)>& progress, const IsolatedCall& call) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return false;
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return false;
  }
  if (pid == 0) {
    ::close(fds[0]);
    childMain(fds[1], work);
  }
  ::close(fds[1]);
  Fd pipe{fds[0]};
  ::fcntl(pipe.fd, F_SETFL, ::fcntl(pipe.fd, F_GETFL) | O_NONBLOCK);
  Child child(pid);

  // The parent never blocks for longer than the poll interval: a child that hangs inside the
  // library posts nothing, and the caller's cancel (progress throwing) must still be seen.
  Inbox inbox;
  double last = 0.0;
  auto lastPost = Clock::now();
  auto lastCall = lastPost;
  int status = 0;
  for (;;) {
    if (pipe.fd >= 0) {
      const auto left = call.stallTimeout - (Clock::now() - lastPost);
      const auto wait = std::clamp(std::chrono::duration_cast<std::chrono::milliseconds>(left),
                                   std::chrono::milliseconds(0), kCancelPollInterval);
      pollfd p{pipe.fd, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(wait.count()) + 1);
      if (ready < 0 && errno != EINTR) pipe.close();
      if (ready > 0) {
        char buffer[4096];
        const ssize_t n = ::read(pipe.fd, buffer, sizeof buffer);
        if (n > 0) {
          const bool ok = inbox.take(buffer, std::size_t(n), [&](double fraction) {
            last = fraction;
            lastPost = lastCall = Clock::now();
            if (progress) progress(fraction);
          });
          if (!ok) pipe.close();  // a broken stream: wait for the child to end
        } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
          pipe.close();  // the child has ended (or closed its end): reap it below
        }
      }
    }
    if (pipe.fd < 0) {
      if (child.tryReap(status)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const auto now = Clock::now();
    if (now - lastPost >= call.stallTimeout) {
      child.killAndReap();
      fail(call.stalled, " (no progress for ", double(call.stallTimeout.count()) / 1000.0,
           " s); the load was stopped");
    }
    if (progress && now - lastCall >= kCancelPollInterval) {
      lastCall = now;
      progress(last);  // may throw (cancel): Child kills and reaps the child
    }
  }
  if (WIFSIGNALED(status))
    fail(call.crashed, " (signal ", WTERMSIG(status), "); the file is damaged");
  if (inbox.haveError()) fail(inbox.error());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) fail(call.failed, "; the file is damaged");
  return true;
}

IsolatedCall libraryCall(const std::string& name, const std::string& library,
                         const std::string& what) {
  IsolatedCall call;
  call.crashed = format(name, ": ", library, " crashed reading ", what);
  call.failed = format(name, ": ", library, " failed reading ", what);
  call.stalled = format(name, ": ", library, " stopped responding reading ", what);
  return call;
}

namespace {

/// How many passed checks are remembered: more than the slices of a large micro-CT DICOM
/// series, one file each (a key is some 150 bytes).
constexpr std::size_t kMaxRemembered = std::size_t(1) << 16;

/// The files whose check of a kind passed, by path, size and modification time.
class PassedChecks {
 public:
  /// The key of `path` for `kind`, or empty when its size or time cannot be read.
  static std::string key(const std::string& kind, const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code sizeError, timeError;
    const auto size = fs::file_size(path, sizeError);
    const auto time = fs::last_write_time(path, timeError);
    if (sizeError || timeError) return {};
    return format(kind, "|", path, "|", size, "|", time.time_since_epoch().count());
  }
  bool has(const std::string& key) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return passed_.count(key) > 0;
  }
  void add(const std::string& key) {
    if (key.empty()) return;
    const std::lock_guard<std::mutex> lock(mutex_);
    if (passed_.size() >= kMaxRemembered) passed_.clear();  // a bound for a long session
    passed_.insert(key);
  }

 private:
  std::mutex mutex_;
  std::set<std::string> passed_;
};

PassedChecks& passedChecks() {
  static PassedChecks checks;
  return checks;
}

}  // namespace

void checkFileInChild(const std::string& kind, const std::string& path,
                      const std::function<void(const PostProgress&)>& check,
                      const std::function<void(double)>& progress, const IsolatedCall& call) {
  const std::string key = PassedChecks::key(kind, path);
  if (!key.empty() && passedChecks().has(key)) return;
  if (!runIsolated(check, progress, call)) return;  // cannot fork: the caller reads in-process
  passedChecks().add(key);
}

void checkFilesInChild(const std::string& kind, const std::vector<std::string>& paths,
                       const std::function<void(const std::string&)>& check,
                       const IsolatedCall& call) {
  std::vector<std::string> todo, keys;
  for (const std::string& path : paths) {
    std::string key = PassedChecks::key(kind, path);
    if (!key.empty() && passedChecks().has(key)) continue;
    todo.push_back(path);
    keys.push_back(std::move(key));
  }
  if (todo.size() < 2) return;  // one file is checked on its own as it is read
  try {
    const bool ran = runIsolated(
        [&](const PostProgress& post) {
          for (std::size_t i = 0; i < todo.size(); ++i) {
            check(todo[i]);
            post(double(i + 1) / double(todo.size()));  // alive: the stall timeout is per file
          }
        },
        [](double) {}, call);
    if (!ran) return;
  } catch (const Error&) {
    return;  // some file failed: checkFileInChild finds it, as each is read, and names it
  }
  for (const std::string& key : keys) passedChecks().add(key);
}

}  // namespace voxplore
