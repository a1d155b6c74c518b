// Every file writer of the library on a full disk (a file-size limit makes write() fail as
// ENOSPC would): one sentence naming the file and the cause, no file where there was none, and
// an earlier file of the same name byte for byte as it was.
#include <gtest/gtest.h>

#include <random>

#include "core/image.h"
#include "io/image_io.h"
#include "io/nrrd.h"
#include "io/procedural_nrrd.h"
#include "test_util.h"

namespace voxplore {
namespace {

/// An image of noise, so that no format compresses it below a few kilobytes.
Image noiseImage() {
  Image image(64, 64);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (glm::vec4& p : image.pixels) p = {u(rng), u(rng), u(rng), 1.0f};
  return image;
}

TEST(WriteFailure, PngOnAFullDiskIsAnErrorAndKeepsTheEarlierFile) {
  test::TempDir dir;
  const Image image = noiseImage();
  test::expectFailedWriteLeavesNoTrace(dir.file("out.png"),
                                       [&] { writeImage(image, dir.file("out.png")); });
}

TEST(WriteFailure, TiffOnAFullDiskIsAnErrorAndKeepsTheEarlierFile) {
  test::TempDir dir;
  const Image image = noiseImage();
  test::expectFailedWriteLeavesNoTrace(dir.file("out.tif"),
                                       [&] { writeImage(image, dir.file("out.tif")); });
}

TEST(WriteFailure, ExrOnAFullDiskIsAnErrorAndKeepsTheEarlierFile) {
  test::TempDir dir;
  const Image image = noiseImage();
  test::expectFailedWriteLeavesNoTrace(dir.file("out.exr"),
                                       [&] { writeImage(image, dir.file("out.exr")); });
}

TEST(WriteFailure, NrrdOnAFullDiskIsAnErrorAndKeepsTheEarlierFile) {
  test::TempDir dir;
  const Volume v = generateVolume(ProceduralKind::Turbulence, {32, 32, 32}, VoxelType::UInt8);
  for (bool gzip : {false, true}) {
    SCOPED_TRACE(gzip ? "gzip" : "raw");
    test::expectFailedWriteLeavesNoTrace(dir.file("v.nrrd"),
                                         [&] { writeNrrd(v, dir.file("v.nrrd"), gzip); });
  }
}

TEST(WriteFailure, StreamedGenerationOnAFullDiskIsAnErrorAndKeepsTheEarlierFile) {
  test::TempDir dir;
  test::expectFailedWriteLeavesNoTrace(dir.file("g.nrrd"), [&] {
    generateToNrrd(ProceduralKind::Sphere, {32, 32, 32}, VoxelType::UInt8, dir.file("g.nrrd"));
  });
}

}  // namespace
}  // namespace voxplore
