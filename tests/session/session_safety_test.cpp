// Session files survive anything a save can meet: SIGKILL at any moment of a save or an
// autosave leaves the previous or the new session, never a broken one; a full disk or a folder
// that cannot be written gives one sentence and keeps the old file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "core/error.h"
#include "session/session.h"
#include "test_util.h"

namespace voxplore {
namespace {

/// Session number n: a large TF so that each save takes a while (more moments to be killed in).
Session numbered(int n) {
  Session s;
  s.volume.path = "volume-" + std::to_string(n) + ".nrrd";
  for (int i = 0; i < 4000; ++i) s.frame.tf.opacity.push_back({double(i), (i % 97) / 96.0});
  s.frame.sampling.step = 0.25 + n * 1e-6;
  return s;
}

int numberOf(const Session& s) {
  return std::stoi(s.volume.path.substr(7));
}

TEST(SessionSafety, TwoHundredKillsDuringSavesAndAutosavesLeaveAnOpenableSession) {
  test::TempDir dir;
  const std::string paths[2] = {dir.file("work.voxplore"), dir.file("autosave.voxplore")};
  // Kill at random moments within about three saves, however fast this machine (or build) is.
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& p : paths) saveSession(numbered(0), p);
  const auto save =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0) /
      2;
  int maxDelayUs = static_cast<int>(std::max<std::int64_t>(3 * save.count(), 1000));
  std::mt19937 rng(12345);
  int next = 1;
  int seenNew = 0;
  for (int kill = 0; kill < 200; ++kill) {
    const int first = next;
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // Saves numbered sessions first..., alternating the two files, until killed.
      for (int n = first;; ++n) saveSession(numbered(n), paths[n % 2]);
    }
    std::this_thread::sleep_for(
        std::chrono::microseconds(std::uniform_int_distribution<int>(0, maxDelayUs)(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the saver ended by itself";
    for (const auto& p : paths) {
      Session s;
      ASSERT_NO_THROW(s = loadSession(p)) << "after kill " << kill << ", " << p << " does not open";
      const int n = numberOf(s);
      EXPECT_EQ(s.frame.tf, numbered(n).frame.tf);
      EXPECT_EQ(s.frame.sampling.step, numbered(n).frame.sampling.step);
      if (n >= first) ++seenNew;
      next = std::max(next, n + 1);
    }
    ++next;
    // A loaded machine can slow saves down: widen the window while no save completes.
    if (seenNew == 0 && kill % 20 == 19) maxDelayUs *= 2;
  }
  EXPECT_GT(seenNew, 0) << "no save ever completed between kills: the test killed too early";
  // A killed save leaves its temporary file; a later save removes those of dead processes once
  // they are 5 minutes old (a save in progress keeps writing its file). Age them, then save.
  int aged = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    if (e.path().filename().string().find(".tmp") != std::string::npos) {
      std::filesystem::last_write_time(
          e.path(), std::filesystem::file_time_type::clock::now() - std::chrono::minutes(6));
      ++aged;
    }
  std::cout << "  " << aged << " temporary files left by killed saves\n";
  test::writeBytes(dir.file("work.voxplore.tmp12-notmine"),
                   "a user's file that only looks like one");
  saveSession(numbered(next), paths[0]);
  saveSession(numbered(next), paths[1]);
  int leftovers = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    if (e.path().filename().string().find(".tmp") != std::string::npos) ++leftovers;
  EXPECT_TRUE(std::filesystem::exists(dir.file("work.voxplore.tmp12-notmine")));
  --leftovers;
  std::cout << "  " << seenNew << " new sessions seen over 200 kills\n";
  EXPECT_EQ(leftovers, 0) << "temporary files of killed saves were left";
}

TEST(SessionSafety, AFullDiskGivesOneSentenceAndKeepsTheOldFile) {
  test::TempDir dir;
  const std::string path = dir.file("s.voxplore");
  saveSession(numbered(1), path);
  const std::string before = test::readBytes(path);
  // A file-size limit makes write() fail as on a full disk (EFBIG; SIGXFSZ ignored).
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    signal(SIGXFSZ, SIG_IGN);
    rlimit limit{1000, 1000};
    setrlimit(RLIMIT_FSIZE, &limit);
    try {
      saveSession(numbered(2), path);
      _exit(10);  // the save must not succeed
    } catch (const Error& e) {
      const std::string m = e.what();
      _exit(m.find("s.voxplore: cannot write") == 0 && m.find('\n') == std::string::npos ? 0 : 11);
    }
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "10: the save succeeded, 11: the message was not one sentence naming the file";
  EXPECT_EQ(test::readBytes(path), before);
  EXPECT_EQ(numberOf(loadSession(path)), 1);
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos)
        << "a failed save left " << e.path();
}

TEST(SessionSafety, AFullDiskNamesTheCauseAndCreatesNoFileWhereThereWasNone) {
  test::TempDir dir;
  test::expectFailedWriteLeavesNoTrace(dir.file("s.voxplore"),
                                       [&] { saveSession(numbered(3), dir.file("s.voxplore")); });
}

TEST(SessionSafety, AFolderThatCannotBeWrittenGivesOneSentenceAndKeepsTheOldFile) {
  test::TempDir dir;
  const std::string path = dir.file("s.voxplore");
  saveSession(numbered(1), path);
  const std::string before = test::readBytes(path);
  if (geteuid() != 0) {
    // A read-only folder (root may write anywhere, so this part needs an ordinary user).
    ASSERT_EQ(chmod(dir.path().c_str(), 0555), 0);
    test::expectErrorContaining([&] { saveSession(numbered(2), path); },
                                {"s.voxplore: cannot write"});
    chmod(dir.path().c_str(), 0755);
    EXPECT_EQ(test::readBytes(path), before);
  }
  // A folder nobody can create files in, root included.
  test::expectErrorContaining([&] { saveSession(numbered(2), "/proc/self/s.voxplore"); },
                              {"s.voxplore: cannot write"});
  test::expectErrorContaining([&] { saveSession(numbered(2), dir.file("missing/s.voxplore")); },
                              {"s.voxplore: cannot write"});
  EXPECT_EQ(test::readBytes(path), before);
}

}  // namespace
}  // namespace voxplore
