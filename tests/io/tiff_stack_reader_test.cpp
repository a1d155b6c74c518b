#include "io/tiff_stack_reader.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "test_util.h"

namespace voxplore {
namespace {

namespace fs = std::filesystem;
using test::errorOf;

class TiffStackTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return tmp_.file(name); }
  test::TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

/// Writes `pages` pages of w x h x channels pixels of `type`; page z holds data[z].
template <typename T>
void writePages(const std::string& path, int w, int h, OIIO::TypeDesc type,
                const std::vector<std::vector<T>>& data, int channels = 1,
                const char* compression = "zip") {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, channels, type);
  spec.attribute("compression", compression);
  for (std::size_t z = 0; z < data.size(); ++z) {
    const auto mode = z == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendSubimage;
    ASSERT_TRUE(out->open(path, spec, mode)) << out->geterror();
    ASSERT_TRUE(out->write_image(type, data[z].data())) << out->geterror();
  }
  ASSERT_TRUE(out->close());
}

template <typename T>
std::vector<std::vector<T>> ramp(int w, int h, int d, T start, T step) {
  std::vector<std::vector<T>> pages(static_cast<std::size_t>(d));
  T v = start;
  for (auto& p : pages)
    for (int i = 0; i < w * h; ++i, v = static_cast<T>(v + step)) p.push_back(v);
  return pages;
}

template <typename T>
void expectVoxels(const Volume& vol, const std::vector<std::vector<T>>& pages, int w, int h) {
  ASSERT_EQ(vol.dims(), (Dims{w, h, static_cast<std::int64_t>(pages.size())}));
  for (std::size_t z = 0; z < pages.size(); ++z)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        ASSERT_EQ(vol.at(x, y, static_cast<std::int64_t>(z)),
                  static_cast<double>(pages[z][static_cast<std::size_t>(y * w + x)]))
            << x << " " << y << " " << z;
}

TEST_F(TiffStackTest, MultiPage8BitRoundTrip) {
  const auto pages = ramp<std::uint8_t>(5, 3, 4, 0, 13);
  writePages(path("s8.tif"), 5, 3, OIIO::TypeDesc::UINT8, pages);
  const Volume vol = readTiffStack(path("s8.tif"));
  test::expectProbeMatches(probeTiffStack(path("s8.tif")), vol);
  EXPECT_EQ(vol.type(), VoxelType::UInt8);
  expectVoxels(vol, pages, 5, 3);
  EXPECT_EQ(vol.spacing(), glm::dvec3(1, 1, 1));
  EXPECT_EQ(vol.source, path("s8.tif"));
  EXPECT_EQ(vol.minValue(), 0.0);
}

TEST_F(TiffStackTest, MultiPage16BitRoundTrip) {
  const auto pages = ramp<std::uint16_t>(4, 6, 3, 100, 911);
  writePages(path("s16.tiff"), 4, 6, OIIO::TypeDesc::UINT16, pages, 1, "none");
  const Volume vol = readTiffStack(path("s16.tiff"));
  EXPECT_EQ(vol.type(), VoxelType::UInt16);
  expectVoxels(vol, pages, 4, 6);
  EXPECT_EQ(vol.maxValue(), 100.0 + 911.0 * (4 * 6 * 3 - 1));
}

TEST_F(TiffStackTest, MultiPageFloatRoundTrip) {
  const auto pages = ramp<float>(3, 2, 5, -2.5f, 0.37f);
  writePages(path("sf.tif"), 3, 2, OIIO::TypeDesc::FLOAT, pages);
  const Volume vol = readTiffStack(path("sf.tif"));
  EXPECT_EQ(vol.type(), VoxelType::Float32);
  expectVoxels(vol, pages, 3, 2);
}

TEST_F(TiffStackTest, Signed16BitKeepsNegativeValues) {
  const std::vector<std::vector<std::int16_t>> pages = {{-32768, -1, 0}, {1, 2, 32767}};
  writePages(path("s.tif"), 3, 1, OIIO::TypeDesc::INT16, pages);
  const Volume vol = readTiffStack(path("s.tif"));
  EXPECT_EQ(vol.type(), VoxelType::Int16);
  expectVoxels(vol, pages, 3, 1);
  EXPECT_EQ(vol.minValue(), -32768.0);
}

TEST_F(TiffStackTest, SinglePageTiffIsOneSlice) {
  const auto pages = ramp<std::uint8_t>(4, 4, 1, 1, 1);
  writePages(path("one.tif"), 4, 4, OIIO::TypeDesc::UINT8, pages);
  expectVoxels(readTiffStack(path("one.tif")), pages, 4, 4);
}

TEST_F(TiffStackTest, Int8IsWidenedToInt16WithNote) {
  const std::vector<std::vector<std::int8_t>> pages = {{-128, -1}, {0, 127}};
  writePages(path("i8.tif"), 2, 1, OIIO::TypeDesc::INT8, pages);
  const Volume vol = readTiffStack(path("i8.tif"));
  EXPECT_EQ(vol.type(), VoxelType::Int16);
  expectVoxels(vol, pages, 2, 1);
  ASSERT_FALSE(vol.notes().empty());
  EXPECT_NE(vol.notes()[0].find("int16"), std::string::npos) << vol.notes()[0];
}

TEST_F(TiffStackTest, UInt32AndHalfBecomeFloatWithNote) {
  const std::vector<std::vector<std::uint32_t>> u = {{0, 70000, 16777216}};
  writePages(path("u32.tif"), 3, 1, OIIO::TypeDesc::UINT32, u);
  const Volume vu = readTiffStack(path("u32.tif"));
  EXPECT_EQ(vu.type(), VoxelType::Float32);
  expectVoxels(vu, u, 3, 1);
  EXPECT_EQ(vu.notes()[0], "uint32 pixels converted to float32");

  // Half pages, written from floats that half holds exactly.
  const std::vector<std::vector<float>> h = {{-1.5f, 0.25f}, {1024.0f, 3.0f}};
  {
    auto out = OIIO::ImageOutput::create(path("f16.tif"));
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(2, 1, 1, OIIO::TypeDesc::HALF);
    spec.attribute("tiff:half", 1);  // OIIO writes float otherwise
    for (std::size_t z = 0; z < h.size(); ++z) {
      ASSERT_TRUE(out->open(path("f16.tif"), spec,
                            z ? OIIO::ImageOutput::AppendSubimage : OIIO::ImageOutput::Create));
      ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, h[z].data()));
    }
    ASSERT_TRUE(out->close());
  }
  const Volume vh = readTiffStack(path("f16.tif"));
  EXPECT_EQ(vh.type(), VoxelType::Float32);
  expectVoxels(vh, h, 2, 1);
  EXPECT_EQ(vh.notes()[0], "float16 pixels converted to float32");
}

TEST_F(TiffStackTest, Float64PagesAreRefusedNotReadAsZeros) {
  // OIIO 2.4 "reads" 64-bit TIFF samples as zeros; a blank volume must not come back.
  const std::vector<std::vector<double>> d = {{-1.5, 0.25}, {1e6, 3.0}};
  writePages(path("f64.tif"), 2, 1, OIIO::TypeDesc::DOUBLE, d, 1, "none");
  EXPECT_EQ(errorOf([&] { readTiffStack(path("f64.tif")); }),
            "f64.tif page 1: float64 pixels cannot be read through OpenImageIO, save as float32");
}

TEST_F(TiffStackTest, FolderOfPngSlicesIsSortedNaturally) {
  fs::create_directories(dir_ / "stack");
  // Written out of order; slice_2 must come before slice_10.
  for (int k : {10, 2, 1}) {
    const std::vector<std::vector<std::uint8_t>> page = {{static_cast<std::uint8_t>(k), 0, 0, 200}};
    writePages(path("stack/slice_" + std::to_string(k) + ".png"), 2, 2, OIIO::TypeDesc::UINT8,
               page);
  }
  std::fclose(std::fopen(path("stack/notes.txt").c_str(), "w"));  // ignored
  EXPECT_TRUE(isImageStackFolder(path("stack")));
  const Volume vol = readTiffStack(path("stack"));
  ASSERT_EQ(vol.dims(), (Dims{2, 2, 3}));
  EXPECT_EQ(vol.at(0, 0, 0), 1.0);
  EXPECT_EQ(vol.at(0, 0, 1), 2.0);
  EXPECT_EQ(vol.at(0, 0, 2), 10.0);
  EXPECT_EQ(vol.at(1, 1, 2), 200.0);
}

TEST_F(TiffStackTest, FolderOf16BitTiffSlices) {
  fs::create_directories(dir_ / "t");
  const auto pages = ramp<std::uint16_t>(3, 2, 3, 1000, 1000);
  for (std::size_t z = 0; z < pages.size(); ++z)
    writePages(path("t/img" + std::to_string(z) + ".TIF"), 3, 2, OIIO::TypeDesc::UINT16,
               std::vector<std::vector<std::uint16_t>>{pages[z]});
  expectVoxels(readTiffStack(path("t")), pages, 3, 2);
}

TEST_F(TiffStackTest, MismatchedSliceSizeNamesTheSlice) {
  fs::create_directories(dir_ / "m");
  writePages(path("m/s1.png"), 2, 2, OIIO::TypeDesc::UINT8, ramp<std::uint8_t>(2, 2, 1, 0, 1));
  writePages(path("m/s2.png"), 2, 2, OIIO::TypeDesc::UINT8, ramp<std::uint8_t>(2, 2, 1, 0, 1));
  writePages(path("m/s3.png"), 3, 2, OIIO::TypeDesc::UINT8, ramp<std::uint8_t>(3, 2, 1, 0, 1));
  EXPECT_EQ(errorOf([&] { readTiffStack(path("m")); }),
            "s3.png: 3 x 2 uint8, but s1.png is 2 x 2 uint8");
}

TEST_F(TiffStackTest, MismatchedSliceTypeNamesTheSlice) {
  fs::create_directories(dir_ / "m");
  writePages(path("m/a1.tif"), 2, 2, OIIO::TypeDesc::UINT8, ramp<std::uint8_t>(2, 2, 1, 0, 1));
  writePages(path("m/a2.tif"), 2, 2, OIIO::TypeDesc::UINT16, ramp<std::uint16_t>(2, 2, 1, 0, 1));
  EXPECT_EQ(errorOf([&] { readTiffStack(path("m")); }),
            "a2.tif: 2 x 2 uint16, but a1.tif is 2 x 2 uint8");
}

TEST_F(TiffStackTest, MismatchedPageSizeNamesThePage) {
  auto out = OIIO::ImageOutput::create(path("p.tif"));
  ASSERT_TRUE(out);
  const std::vector<std::uint8_t> px(16, 7);
  OIIO::ImageSpec a(4, 4, 1, OIIO::TypeDesc::UINT8), b(2, 4, 1, OIIO::TypeDesc::UINT8);
  ASSERT_TRUE(out->open(path("p.tif"), a));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
  ASSERT_TRUE(out->open(path("p.tif"), a, OIIO::ImageOutput::AppendSubimage));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
  ASSERT_TRUE(out->open(path("p.tif"), b, OIIO::ImageOutput::AppendSubimage));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data()));
  ASSERT_TRUE(out->close());
  EXPECT_EQ(errorOf([&] { readTiffStack(path("p.tif")); }),
            "p.tif page 3: 2 x 4 uint8, but p.tif page 1 is 4 x 4 uint8");
}

TEST_F(TiffStackTest, RgbSliceIsRefused) {
  writePages(path("a.tif"), 2, 2, OIIO::TypeDesc::UINT8, ramp<std::uint8_t>(6, 2, 1, 0, 1), 3);
  EXPECT_EQ(errorOf([&] { readTiffStack(path("a.tif")); }),
            "a.tif: 3 channels; choose one with --channel (0 to 2)");
}

TEST_F(TiffStackTest, EmptyFolderIsRefused) {
  fs::create_directories(dir_ / "empty");
  EXPECT_FALSE(isImageStackFolder(path("empty")));
  EXPECT_EQ(errorOf([&] { readTiffStack(path("empty")); }),
            "empty: no .tif, .tiff or .png slices in the folder");
  std::fclose(std::fopen(path("empty/readme.txt").c_str(), "w"));
  std::fclose(std::fopen(path("empty/.hidden.tif").c_str(), "w"));
  EXPECT_FALSE(isImageStackFolder(path("empty")));
  EXPECT_THROW(readTiffStack(path("empty")), Error);
}

TEST_F(TiffStackTest, IsImageStackFolderIsFalseForFilesAndMissingPaths) {
  writePages(path("x.tif"), 1, 1, OIIO::TypeDesc::UINT8, ramp<std::uint8_t>(1, 1, 1, 0, 1));
  EXPECT_FALSE(isImageStackFolder(path("x.tif")));
  EXPECT_FALSE(isImageStackFolder(path("nope")));
  EXPECT_TRUE(isImageStackFolder(dir_.string()));
}

TEST_F(TiffStackTest, MissingPathIsRefused) {
  EXPECT_EQ(errorOf([&] { readTiffStack(path("nope.tif")); }), "nope.tif: no such file or folder");
}

TEST_F(TiffStackTest, TruncatedTiffGivesErrorNotCrash) {
  const auto pages = ramp<std::uint16_t>(64, 64, 4, 0, 37);
  for (const char* compression : {"none", "zip"}) {
    writePages(path("full.tif"), 64, 64, OIIO::TypeDesc::UINT16, pages, 1, compression);
    ASSERT_NO_THROW(readTiffStack(path("full.tif")));
    const auto size = fs::file_size(path("full.tif"));
    for (double fraction : {0.98, 0.9, 0.75, 0.6, 0.5, 0.3, 0.1, 0.01, 0.0005}) {
      const auto cut = static_cast<std::uintmax_t>(static_cast<double>(size) * fraction);
      fs::copy_file(path("full.tif"), path("cut.tif"), fs::copy_options::overwrite_existing);
      fs::resize_file(path("cut.tif"), cut);
      EXPECT_THROW(readTiffStack(path("cut.tif")), Error) << compression << " cut at " << cut;
    }
  }
}

TEST_F(TiffStackTest, CorruptTiffGivesError) {
  std::FILE* f = std::fopen(path("junk.tif").c_str(), "wb");
  std::fputs("II*\0 this is not a TIFF", f);
  std::fclose(f);
  const std::string e = errorOf([&] { readTiffStack(path("junk.tif")); });
  EXPECT_EQ(e.rfind("junk.tif: cannot read the image (", 0), 0u) << e;
}

TEST_F(TiffStackTest, EarlierCorruptFileDoesNotSpoilTheNextRead) {
  // libtiff error texts linger per thread inside OIIO; a good stack read afterwards must work.
  std::FILE* f = std::fopen(path("junk.tif").c_str(), "wb");
  std::fputs("II*\0 this is not a TIFF", f);
  std::fclose(f);
  EXPECT_THROW(readTiffStack(path("junk.tif")), Error);
  const auto pages = ramp<std::uint8_t>(3, 3, 3, 0, 1);
  writePages(path("ok.tif"), 3, 3, OIIO::TypeDesc::UINT8, pages);
  expectVoxels(readTiffStack(path("ok.tif")), pages, 3, 3);
}

TEST_F(TiffStackTest, MultiPageFileInAFolderIsRefused) {
  fs::create_directories(dir_ / "f");
  writePages(path("f/a1.tif"), 2, 2, OIIO::TypeDesc::UINT8, ramp<std::uint8_t>(2, 2, 2, 0, 1));
  EXPECT_EQ(errorOf([&] { readTiffStack(path("f")); }),
            "a1.tif: 2 pages, a slice in a folder must have 1");
}

TEST_F(TiffStackTest, ProgressIsReportedPerSliceAndCancelStops) {
  const auto pages = ramp<std::uint8_t>(2, 2, 4, 0, 1);
  writePages(path("p.tif"), 2, 2, OIIO::TypeDesc::UINT8, pages);
  std::vector<double> seen;
  readTiffStack(path("p.tif"), [&](double f) {
    seen.push_back(f);
    return true;
  });
  EXPECT_EQ(seen, (std::vector<double>{0.25, 0.5, 0.75, 1.0}));
  int calls = 0;
  EXPECT_EQ(errorOf([&] { readTiffStack(path("p.tif"), [&](double) { return ++calls < 2; }); }),
            "loading cancelled");
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace voxplore
