// AtomicFile: the bytes reach the target only whole, after every write, the sync and the close
// succeeded; any failure is one sentence and leaves the earlier file as it was.
#include "core/atomic_file.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"
#include "test_util.h"

namespace voxplore {
namespace {

TEST(AtomicFile, CommitReplacesTheTargetWithExactlyTheBytesWritten) {
  test::TempDir dir;
  const std::string path = dir.file("a.bin");
  test::writeBytes(path, "old contents");
  {
    AtomicFile file(path);
    file.write("header-XXXX-");
    file.write(std::string(10000, 'd'));
    // An encoder that seeks back patches a field written before.
    file.writeAt(7, "1234", 4);
    EXPECT_EQ(file.size(), 12u + 10000u);
    char back[4] = {};
    EXPECT_EQ(file.readAt(7, back, 4), 4u);
    EXPECT_EQ(std::string(back, 4), "1234");
    // Nothing is visible at the target before the commit.
    EXPECT_EQ(test::readBytes(path), "old contents");
    file.commit();
  }
  EXPECT_TRUE(test::readBytes(path) == "header-1234-" + std::string(10000, 'd'));
  EXPECT_EQ(test::folderEntries(dir.path()), std::vector<std::string>{"a.bin"});
}

TEST(AtomicFile, AFileNotCommittedLeavesNothingBehind) {
  test::TempDir dir;
  const std::string path = dir.file("a.bin");
  {
    AtomicFile file(path);
    file.write("half a file");
  }
  EXPECT_TRUE(test::folderEntries(dir.path()).empty());
  test::writeBytes(path, "earlier");
  {
    AtomicFile file(path);
    file.write("new");
  }
  EXPECT_EQ(test::readBytes(path), "earlier");
  EXPECT_EQ(test::folderEntries(dir.path()), std::vector<std::string>{"a.bin"});
}

TEST(AtomicFile, AFullDiskIsOneSentenceNamingTheCause) {
  test::TempDir dir, far, whole;
  test::expectFailedWriteLeavesNoTrace(dir.file("big.bin"), [&] {
    AtomicFile file(dir.file("big.bin"));
    file.write(std::string(3000, 'a'));
    file.write(std::string(3000, 'b'));  // crosses the limit: a short write, then EFBIG
    file.commit();
  });
  // A write that starts beyond the limit fails at once.
  test::expectFailedWriteLeavesNoTrace(far.file("far.bin"), [&] {
    AtomicFile file(far.file("far.bin"));
    file.writeAt(1 << 20, "x", 1);
    file.commit();
  });
  test::expectFailedWriteLeavesNoTrace(whole.file("whole.bin"), [&] {
    writeFileAtomic(whole.file("whole.bin"), std::string(5000, 'w'));
  });
}

TEST(AtomicFile, AMissingFolderIsNamed) {
  test::TempDir dir;
  EXPECT_EQ(test::errorOf([&] { writeFileAtomic(dir.file("nope/x.json"), "{}"); }),
            "x.json: cannot write, the folder " + dir.file("nope") + " does not exist");
}

TEST(AtomicFile, AFolderThatTakesNoFilesIsOneSentence) {
  // (/proc/self refuses new files to everyone, root included.)
  EXPECT_EQ(test::errorOf([] {
              writeFileAtomic("/proc/self/x.json", "{}");
            }).rfind("x.json: cannot write (", 0),
            0u);
}

}  // namespace
}  // namespace voxplore
