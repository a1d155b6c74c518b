// runIsolated: work in a forked child, its progress and errors in the parent, its faults as one
// sentence, and a shared volume filled by the child.
#include "io/isolate.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/volume.h"
#include "test_util.h"

namespace {

using voxplore::PostProgress;
using voxplore::runIsolated;
using voxplore::test::errorOf;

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
      [&](double f) { seen.push_back(f); }, "crashed", "failed");
  ASSERT_TRUE(ran);
  EXPECT_EQ(seen, (std::vector<double>{0.5, 1.0}));
  for (std::int64_t i = 0; i < v.voxelCount(); ++i) ASSERT_EQ(v.as<std::uint16_t>()[i], 1000 + i);
  // The padding past the last voxel stays zero, as for private storage.
  for (std::size_t i = v.bytes(); i < v.bytes() + voxplore::Volume::kPaddingBytes; ++i)
    EXPECT_EQ(v.data()[i], 0);
}

TEST(Isolate, PrivateMemoryWrittenByTheChildStaysTheChilds) {
  int value = 1;
  ASSERT_TRUE(runIsolated([&](const PostProgress&) { value = 2; }, {}, "crashed", "failed"));
  EXPECT_EQ(value, 1);
}

TEST(Isolate, AnErrorInTheChildIsRethrownWithItsMessage) {
  const std::string msg = errorOf([] {
    runIsolated(
        [](const PostProgress&) {
          voxplore::fail("f.h5: cannot read z-slices 0 to 3 of dataset /v");
        },
        {}, "crashed", "failed");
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
          {}, "f.h5: the HDF5 library crashed reading this file's data", "failed");
    });
    EXPECT_EQ(msg, "f.h5: the HDF5 library crashed reading this file's data (signal " +
                       std::to_string(sig) + "); the file is damaged");
  }
}

TEST(Isolate, AChildThatExitsWithoutAMessageIsRefused) {
  const std::string msg = errorOf([] {
    runIsolated([](const PostProgress&) { ::_exit(3); }, {}, "crashed", "f.h5: the library failed");
  });
  EXPECT_EQ(msg, "f.h5: the library failed; the file is damaged");
}

TEST(Isolate, ProgressThatThrowsStopsTheChild) {
  // The child would post forever; the parent's progress cancels after three fractions.
  int calls = 0;
  const std::string msg = errorOf([&] {
    runIsolated(
        [](const PostProgress& post) {
          for (;;) post(0.5);
        },
        [&](double) {
          if (++calls == 3) voxplore::fail("loading cancelled");
        },
        "crashed", "failed");
  });
  EXPECT_EQ(msg, "loading cancelled");
  EXPECT_EQ(calls, 3);
}

}  // namespace
