// runIsolated: work in a forked child, its progress and errors in the parent, its faults as one
// sentence, and a shared volume filled by the child.
#include "io/isolate.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <future>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/volume.h"
#include "test_util.h"

namespace {

using voxplore::IsolatedCall;
using voxplore::PostProgress;
using voxplore::runIsolated;
using voxplore::test::errorOf;
using namespace std::chrono_literals;

/// A page shared with the forked child, where the child leaves its pid.
class SharedPid {
 public:
  SharedPid() {
    void* p = ::mmap(nullptr, sizeof(std::atomic<pid_t>), PROT_READ | PROT_WRITE,
                     MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    EXPECT_NE(p, MAP_FAILED);
    pid_ = new (p) std::atomic<pid_t>(0);
  }
  ~SharedPid() { ::munmap(pid_, sizeof *pid_); }
  SharedPid(const SharedPid&) = delete;
  SharedPid& operator=(const SharedPid&) = delete;
  /// Called in the child.
  void setToMine() { pid_->store(::getpid()); }
  pid_t get() const { return pid_->load(); }

 private:
  std::atomic<pid_t>* pid_ = nullptr;
};

/// Waits for `call` (running runIsolated on another thread) and returns its error message. The
/// wait is bounded only as a guard against a hang: when the call has not returned after a
/// minute, the child is killed so that it can return, and the test fails.
std::string guardedError(std::future<std::string>& call, const SharedPid& child) {
  if (call.wait_for(60s) != std::future_status::ready) {
    ADD_FAILURE() << "runIsolated did not return: the hung child was never stopped";
    if (child.get() > 0) ::kill(child.get(), SIGKILL);
  }
  return call.get();
}

/// The messages of an isolated call, and its stall timeout.
IsolatedCall messages(const std::string& crashed = "crashed", const std::string& failed = "failed",
                      std::chrono::milliseconds stallTimeout = voxplore::kDefaultStallTimeout) {
  IsolatedCall call;
  call.crashed = crashed;
  call.failed = failed;
  call.stalled = "f.h5: the HDF5 library stopped responding";
  call.stallTimeout = stallTimeout;
  return call;
}

/// The fractions the child posted, from what the parent's progress saw: while the child posts
/// nothing the parent calls progress again with the last fraction (0 before the first).
std::vector<double> posted(std::vector<double> seen) {
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  if (!seen.empty() && seen.front() == 0.0) seen.erase(seen.begin());
  return seen;
}

/// The child was reaped: no zombie is left.
void expectReaped(pid_t child) {
  ASSERT_GT(child, 0) << "the child never ran";
  errno = 0;
  EXPECT_EQ(::waitpid(child, nullptr, WNOHANG), -1) << "the child is left as a zombie";
  EXPECT_EQ(errno, ECHILD);
}

TEST(Isolate, SharedVolumeIsFilledByTheChildAndProgressArrivesInOrder) {
  voxplore::Volume v({7, 5, 3}, voxplore::VoxelType::UInt16, {1, 1, 1}, {0, 0, 0},
                     voxplore::Volume::Storage::Shared);
  std::vector<double> seen;
  const bool ran = runIsolated(
      [&](const PostProgress& post) {
        auto* p = v.as<std::uint16_t>();
        for (std::int64_t i = 0; i < v.voxelCount(); ++i)
          p[i] = static_cast<std::uint16_t>(1000 + i);
        post(0.5);
        post(1.0);
      },
      [&](double f) { seen.push_back(f); }, messages());
  ASSERT_TRUE(ran);
  EXPECT_EQ(posted(seen), (std::vector<double>{0.5, 1.0}));
  for (std::int64_t i = 0; i < v.voxelCount(); ++i) ASSERT_EQ(v.as<std::uint16_t>()[i], 1000 + i);
  // The padding past the last voxel stays zero, as for private storage.
  for (std::size_t i = v.bytes(); i < v.bytes() + voxplore::Volume::kPaddingBytes; ++i)
    EXPECT_EQ(v.data()[i], 0);
}

TEST(Isolate, PrivateMemoryWrittenByTheChildStaysTheChilds) {
  int value = 1;
  ASSERT_TRUE(runIsolated([&](const PostProgress&) { value = 2; }, {}, messages()));
  EXPECT_EQ(value, 1);
}

TEST(Isolate, AnErrorInTheChildIsRethrownWithItsMessage) {
  const std::string msg = errorOf([] {
    runIsolated(
        [](const PostProgress&) {
          voxplore::fail("f.h5: cannot read z-slices 0 to 3 of dataset /v");
        },
        {}, messages());
  });
  EXPECT_EQ(msg, "f.h5: cannot read z-slices 0 to 3 of dataset /v");
}

TEST(Isolate, AFaultInTheChildIsOneSentenceAndTheParentLives) {
  for (int sig : {SIGSEGV, SIGBUS, SIGABRT}) {
    const std::string msg = errorOf([&] {
      runIsolated(
          [&](const PostProgress& post) {
            post(0.25);
            ::raise(sig);
          },
          {}, messages("f.h5: the HDF5 library crashed reading this file's data"));
    });
    EXPECT_EQ(msg, "f.h5: the HDF5 library crashed reading this file's data (signal " +
                       std::to_string(sig) + "); the file is damaged");
  }
}

TEST(Isolate, AChildThatExitsWithoutAMessageIsRefused) {
  const std::string msg = errorOf([] {
    runIsolated([](const PostProgress&) { ::_exit(3); }, {},
                messages("crashed", "f.h5: the library failed"));
  });
  EXPECT_EQ(msg, "f.h5: the library failed; the file is damaged");
}

TEST(Isolate, ProgressThatThrowsStopsTheChild) {
  // The child would post forever; the parent's progress cancels after three fractions.
  SharedPid child;
  int calls = 0;
  const std::string msg = errorOf([&] {
    runIsolated(
        [&](const PostProgress& post) {
          child.setToMine();
          for (;;) post(0.5);
        },
        [&](double) {
          if (++calls == 3) voxplore::fail("loading cancelled");
        },
        messages());
  });
  EXPECT_EQ(msg, "loading cancelled");
  EXPECT_EQ(calls, 3);
  expectReaped(child.get());
}

TEST(Isolate, CancelStopsAChildThatHangsWithoutPostingAndReapsIt) {
  SharedPid child;
  std::atomic<bool> cancel{false};
  std::atomic<int> arrived{0};
  auto call = std::async(std::launch::async, [&] {
    return errorOf([&] {
      runIsolated(
          [&](const PostProgress& post) {
            child.setToMine();
            post(0.25);
            for (;;) ::sleep(1000);  // hangs inside the library, posting nothing more
          },
          [&](double fraction) {
            if (fraction == 0.25) ++arrived;
            if (cancel) voxplore::fail("loading cancelled");
          },
          messages());
    });
  });
  // Cancel once the progress has arrived (the user presses Cancel while the child hangs).
  for (int i = 0; i < 6000 && arrived == 0; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_GE(arrived.load(), 1) << "the child's progress did not arrive";
  cancel = true;
  EXPECT_EQ(guardedError(call, child), "loading cancelled");
  expectReaped(child.get());
}

TEST(Isolate, AChildThatPostsNothingForTheStallTimeoutIsKilledWithOneSentence) {
  SharedPid child;
  std::vector<double> seen;
  auto call = std::async(std::launch::async, [&] {
    return errorOf([&] {
      runIsolated(
          [&](const PostProgress& post) {
            child.setToMine();
            post(0.5);
            for (;;) ::sleep(1000);
          },
          [&](double f) { seen.push_back(f); }, messages("crashed", "failed", 200ms));
    });
  });
  EXPECT_EQ(guardedError(call, child),
            "f.h5: the HDF5 library stopped responding (no progress for 0.2 s); the load was "
            "stopped");
  EXPECT_EQ(posted(seen), std::vector<double>{0.5});  // the progress before the hang arrived
  expectReaped(child.get());
}

TEST(Isolate, AStallIsDetectedWithoutAProgressCallbackToo) {
  // (The HDF5 metadata check of listing and probing has no progress to report to.)
  SharedPid child;
  auto call = std::async(std::launch::async, [&] {
    return errorOf([&] {
      runIsolated(
          [&](const PostProgress&) {
            child.setToMine();
            for (;;) ::sleep(1000);
          },
          {}, messages("crashed", "failed", 100ms));
    });
  });
  EXPECT_EQ(guardedError(call, child),
            "f.h5: the HDF5 library stopped responding (no progress for 0.1 s); the load was "
            "stopped");
  expectReaped(child.get());
}

TEST(Isolate, ProgressKeepsASlowChildAliveBeyondTheStallTimeout) {
  // The child works three times the stall timeout in all, never a tenth of it without posting.
  SharedPid child;
  std::vector<double> seen;
  auto call = std::async(std::launch::async, [&]() -> std::string {
    try {
      runIsolated(
          [&](const PostProgress& post) {
            child.setToMine();
            for (int i = 1; i <= 30; ++i) {
              std::this_thread::sleep_for(100ms);
              post(i / 30.0);
            }
          },
          [&](double f) { seen.push_back(f); }, messages("crashed", "failed", 1000ms));
    } catch (const voxplore::Error& e) {
      return e.what();
    }
    return "";
  });
  EXPECT_EQ(guardedError(call, child), "");
  EXPECT_EQ(posted(seen).size(), 30u);
  expectReaped(child.get());
}

/// A counter in a page shared with forked children: how many checks ran, in which processes.
class SharedCount {
 public:
  SharedCount() {
    void* p =
        ::mmap(nullptr, sizeof(Counts), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    EXPECT_NE(p, MAP_FAILED);
    counts_ = new (p) Counts{};
  }
  ~SharedCount() { ::munmap(counts_, sizeof *counts_); }
  SharedCount(const SharedCount&) = delete;
  SharedCount& operator=(const SharedCount&) = delete;
  void count() {
    ++counts_->checks;
    const pid_t me = ::getpid();
    pid_t none = 0;
    if (!counts_->first.compare_exchange_strong(none, me) && none != me) ++counts_->otherPids;
  }
  int checks() const { return counts_->checks.load(); }
  int otherPids() const { return counts_->otherPids.load(); }
  pid_t first() const { return counts_->first.load(); }

 private:
  struct Counts {
    std::atomic<int> checks{0}, otherPids{0};
    std::atomic<pid_t> first{0};
  };
  Counts* counts_ = nullptr;
};

/// Files of `dir` named `names`, each holding its name.
std::vector<std::string> filesNamed(const voxplore::test::TempDir& dir,
                                    std::initializer_list<const char*> names) {
  std::vector<std::string> files;
  for (const char* name : names) {
    files.push_back(dir.file(name));
    voxplore::test::writeBytes(files.back(), name);
  }
  return files;
}

TEST(Isolate, FilesCheckedTogetherRunInOneChildAndAreRememberedWhenAllPass) {
  voxplore::test::TempDir dir;
  const std::vector<std::string> files = filesNamed(dir, {"a", "b", "c"});
  SharedCount counted;
  voxplore::checkFilesInChild(
      "batch-pass", files, [&](const std::string&) { counted.count(); }, messages());
  EXPECT_EQ(counted.checks(), 3);
  EXPECT_EQ(counted.otherPids(), 0) << "one child for all the files";
  EXPECT_NE(counted.first(), ::getpid());
  // Remembered: a later check of one of them by the same kind does not run.
  for (const std::string& f : files)
    voxplore::checkFileInChild(
        "batch-pass", f, [&](const PostProgress&) { counted.count(); }, [](double) {}, messages());
  EXPECT_EQ(counted.checks(), 3);
}

TEST(Isolate, WhenOneFileOfABatchFailsNothingIsRememberedAndTheFileIsNamedWhenRead) {
  voxplore::test::TempDir dir;
  const std::vector<std::string> files = filesNamed(dir, {"good", "bad", "later"});
  const auto check = [&](const std::string& path) {
    if (path == files[1]) ::abort();  // a fault inside the library
  };
  SharedCount counted;
  EXPECT_NO_THROW(voxplore::checkFilesInChild("batch-fail", files, check, messages()));
  voxplore::checkFileInChild(
      "batch-fail", files[0], [&](const PostProgress&) { counted.count(); }, [](double) {},
      messages());
  EXPECT_EQ(counted.checks(), 1) << "the good file is checked again on its own";
  EXPECT_EQ(errorOf([&] {
              voxplore::checkFileInChild(
                  "batch-fail", files[1], [&](const PostProgress&) { check(files[1]); },
                  [](double) {}, messages("bad: crashed"));
            }).rfind("bad: crashed (signal ", 0),
            0u);
}

}  // namespace
