#include "io/image_io.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "test_util.h"

namespace voxplore {
namespace {

namespace fs = std::filesystem;

class ImageIoTest : public ::testing::Test {
 protected:
  std::string path(const std::string& name) const { return tmp_.file(name); }
  /// Names of the files in the scratch folder (to check no temporary file is left).
  std::vector<std::string> files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    return out;
  }
  test::TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

/// Raw channel values of a file as OIIO stores them (straight alpha kept), as floats in [0, 1].
std::vector<float> rawChannels(const std::string& path, int& channels) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(path, &config);
  EXPECT_TRUE(in) << OIIO::geterror();
  if (!in) return {};
  const OIIO::ImageSpec& s = in->spec();
  channels = s.nchannels;
  std::vector<float> v(static_cast<std::size_t>(s.width) * s.height * s.nchannels);
  EXPECT_TRUE(in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, v.data()));
  return v;
}

template <typename T>
void writeWithOiio(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type,
                   const std::vector<T>& data, bool unassociated = false) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  OIIO::ImageSpec spec(w, h, channels, type);
  if (unassociated) spec.attribute("oiio:UnassociatedAlpha", 1);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(type, data.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

/// An image whose premultiplied channels are quantised values k/255 (alpha 1).
Image quantisedOpaqueImage() {
  Image img(7, 5);
  int k = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x, k += 37)
      img.at(x, y) = glm::vec4((k % 256) / 255.0f, ((k * 3 + 11) % 256) / 255.0f,
                               ((k * 7 + 5) % 256) / 255.0f, 1.0f);
  return img;
}

TEST_F(ImageIoTest, PngRoundTripIsExactFor8BitQuantisedValues) {
  const Image img = quantisedOpaqueImage();
  writeImage(img, path("a.png"));
  const Image back = readImage(path("a.png"));
  ASSERT_EQ(back.width, img.width);
  ASSERT_EQ(back.height, img.height);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(back.pixels[i][c], img.pixels[i][c]) << i << " " << c;
  int channels = 0;
  rawChannels(path("a.png"), channels);
  EXPECT_EQ(channels, 3);  // opaque export has no alpha channel
}

TEST_F(ImageIoTest, TopRowIsFirstRowOfTheFile) {
  Image img(2, 2);
  img.at(0, 0) = glm::vec4(1, 0, 0, 1);
  img.at(1, 1) = glm::vec4(0, 0, 1, 1);
  writeImage(img, path("o.png"));
  int channels = 0;
  const std::vector<float> raw = rawChannels(path("o.png"), channels);
  ASSERT_EQ(raw.size(), 12u);
  EXPECT_EQ(raw[0], 1.0f);   // (0, 0) red, first in the file
  EXPECT_EQ(raw[11], 1.0f);  // (1, 1) blue, last
}

TEST_F(ImageIoTest, OpaqueExportCompositesOverBackground) {
  Image img(3, 1);
  img.at(0, 0) = glm::vec4(0.2f, 0.1f, 0.0f, 0.5f);  // premultiplied, half covered
  img.at(1, 0) = glm::vec4(0.0f, 0.0f, 0.0f, 0.0f);  // empty: background only
  img.at(2, 0) = glm::vec4(0.3f, 0.6f, 0.9f, 1.0f);  // opaque: background hidden
  ImageWriteOptions opt;
  opt.background = glm::vec4(0.4f, 0.8f, 1.0f, 1.0f);
  writeImage(img, path("bg.png"), opt);
  int channels = 0;
  const std::vector<float> raw = rawChannels(path("bg.png"), channels);
  ASSERT_EQ(channels, 3);
  auto q = [](float v) { return std::round(255.0f * v) / 255.0f; };
  const float expected[9] = {q(0.2f + 0.5f * 0.4f),
                             q(0.1f + 0.5f * 0.8f),
                             q(0.0f + 0.5f * 1.0f),
                             q(0.4f),
                             q(0.8f),
                             q(1.0f),
                             q(0.3f),
                             q(0.6f),
                             q(0.9f)};
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(raw[static_cast<std::size_t>(i)], expected[i], 1e-6f) << i;
}

TEST_F(ImageIoTest, ExportClampsOutOfRangeAndNanValues) {
  Image img(3, 1);
  img.at(0, 0) = glm::vec4(2.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(), 1.0f);
  img.at(1, 0) = glm::vec4(std::numeric_limits<float>::infinity(), 0.5f, 1.0f, 1.0f);
  writeImage(img, path("c.png"));
  int channels = 0;
  const std::vector<float> raw = rawChannels(path("c.png"), channels);
  ASSERT_EQ(raw.size(), 9u);
  EXPECT_EQ(raw[0], 1.0f);
  EXPECT_EQ(raw[1], 0.0f);
  EXPECT_EQ(raw[2], 0.0f);
  EXPECT_EQ(raw[3], 1.0f);
  EXPECT_NEAR(raw[4], 128.0f / 255.0f, 1e-6f);  // round(127.5) = 128
}

TEST_F(ImageIoTest, TransparentPngStoresStraightAlphaAndReadsBackPremultiplied) {
  Image img(4, 1);
  img.at(0, 0) = glm::vec4(0.3f, 0.15f, 0.05f, 0.6f);
  img.at(1, 0) = glm::vec4(0.0f, 0.0f, 0.0f, 0.0f);
  img.at(2, 0) = glm::vec4(0.01f, 0.02f, 0.03f, 0.04f);
  img.at(3, 0) = glm::vec4(0.9f, 0.5f, 1.0f, 1.0f);
  ImageWriteOptions opt;
  opt.transparent = true;
  opt.background = glm::vec4(1, 1, 1, 1);  // ignored for transparent output
  writeImage(img, path("t.png"), opt);

  int channels = 0;
  const std::vector<float> raw = rawChannels(path("t.png"), channels);
  ASSERT_EQ(channels, 4);
  // The file holds straight colour C/A, quantised.
  EXPECT_NEAR(raw[0], std::round(255.0f * 0.5f) / 255.0f, 1e-6f);
  EXPECT_NEAR(raw[1], std::round(255.0f * 0.25f) / 255.0f, 1e-6f);
  EXPECT_NEAR(raw[3], std::round(255.0f * 0.6f) / 255.0f, 1e-6f);
  for (int c = 4; c < 8; ++c) EXPECT_EQ(raw[static_cast<std::size_t>(c)], 0.0f);  // A = 0 -> 0

  const Image back = readImage(path("t.png"));
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(back.pixels[i][c], img.pixels[i][c], 1.0f / 255.0f + 1e-6f) << i << " " << c;
}

TEST_F(ImageIoTest, TiffRoundTripIsWithin16BitQuantisation) {
  Image img(16, 9);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (auto& p : img.pixels) p = glm::vec4(u(rng), u(rng), u(rng), 1.0f);
  writeImage(img, path("a.tif"));
  const Image back = readImage(path("a.tif"));
  ASSERT_EQ(back.width, 16);
  ASSERT_EQ(back.height, 9);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(back.pixels[i][c], img.pixels[i][c], 0.5f / 65535.0f + 1e-7f) << i << " " << c;
}

TEST_F(ImageIoTest, TransparentTiffRoundTripIsWithin16BitQuantisation) {
  Image img(3, 1);
  img.at(0, 0) = glm::vec4(0.3f, 0.15f, 0.05f, 0.6f);
  img.at(1, 0) = glm::vec4(0.0f, 0.0f, 0.0f, 0.0f);
  img.at(2, 0) = glm::vec4(0.001f, 0.002f, 0.0f, 0.004f);
  ImageWriteOptions opt;
  opt.transparent = true;
  writeImage(img, path("t.tiff"), opt);
  const Image back = readImage(path("t.tiff"));
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(back.pixels[i][c], img.pixels[i][c], 1.0f / 65535.0f + 1e-7f) << i << " " << c;
}

TEST_F(ImageIoTest, ExrKeepsPremultipliedFloatsExactly) {
  Image img(3, 2);
  img.at(0, 0) = glm::vec4(0.1f, 0.2f, 0.3f, 0.5f);
  img.at(1, 0) = glm::vec4(1e-8f, 2.5f, 0.0f, 1.0f);  // tiny and above 1 are kept
  img.at(2, 0) = glm::vec4(0.123456789f, 0.987654321f, 0.333333333f, 0.75f);
  img.at(0, 1) = glm::vec4(0.0f, 0.0f, 0.0f, 0.0f);
  ImageWriteOptions opt;
  opt.background = glm::vec4(1, 0, 0, 1);  // not applied to float files
  opt.transparent = false;
  writeImage(img, path("a.exr"), opt);
  const Image back = readImage(path("a.exr"));
  ASSERT_EQ(back.width, 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(back.pixels[i][c], img.pixels[i][c]) << i << " " << c;
}

TEST_F(ImageIoTest, MetadataRoundTripsInPngTiffAndExr) {
  Image img(2, 2);
  ImageWriteOptions opt;
  opt.metadata = {{"camera", "eye=1,2,3 target=0,0,0"},
                  {"transfer", "line one\nline two \\ backslash"},
                  {"description", "Rendered by Voxplore"}};
  for (const std::string name : {"m.png", "m.tif", "m.exr"}) {
    writeImage(img, path(name), opt);
    EXPECT_EQ(readImageAttribute(path(name), "voxplore:camera"), "eye=1,2,3 target=0,0,0") << name;
    EXPECT_EQ(readImageAttribute(path(name), "voxplore:transfer"),
              "line one\nline two \\ backslash")
        << name;
    EXPECT_EQ(readImageAttribute(path(name), "voxplore:description"), "Rendered by Voxplore")
        << name;
    EXPECT_EQ(readImageAttribute(path(name), "voxplore:missing"), "") << name;
    const std::string description = readImageAttribute(path(name), "ImageDescription");
    EXPECT_EQ(
        description.rfind("Rendered by Voxplore\nvoxplore:camera=eye=1,2,3 target=0,0,0\n", 0), 0u)
        << name << ": " << description;
  }
}

TEST_F(ImageIoTest, TiffKeepsMetadataWithoutDescription) {
  Image img(2, 2);
  ImageWriteOptions opt;
  opt.metadata = {{"camera", "orbit 30"}};
  writeImage(img, path("k.tif"), opt);
  EXPECT_EQ(readImageAttribute(path("k.tif"), "voxplore:camera"), "orbit 30");
  EXPECT_EQ(readImageAttribute(path("k.tif"), "voxplore:description"), "");
  writeImage(img, path("k.png"), opt);
  EXPECT_EQ(readImageAttribute(path("k.png"), "voxplore:camera"), "orbit 30");
  EXPECT_EQ(readImageAttribute(path("k.png"), "ImageDescription"), "");  // only with a description
}

TEST_F(ImageIoTest, UnsupportedExtensionIsRefused) {
  Image img(2, 2);
  try {
    writeImage(img, path("out.bmp"));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "out.bmp: unsupported image format, use .png, .tif or .exr");
  }
  EXPECT_TRUE(files().empty());
}

TEST_F(ImageIoTest, UppercaseExtensionIsAccepted) {
  writeImage(quantisedOpaqueImage(), path("UP.PNG"));
  EXPECT_EQ(readImage(path("UP.PNG")).width, 7);
}

TEST_F(ImageIoTest, UnwritablePathGivesError) {
  Image img(2, 2);
  EXPECT_THROW(writeImage(img, path("no/such/folder/x.png")), Error);
  fs::create_directories(dir_ / "ro");
  fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  const bool enforced = [&] {  // root ignores permissions
    std::FILE* f = std::fopen(path("ro/probe").c_str(), "w");
    if (f) std::fclose(f);
    return f == nullptr;
  }();
  if (enforced) {
    EXPECT_THROW(writeImage(img, path("ro/x.tif")), Error);
  }
  fs::permissions(dir_ / "ro", fs::perms::owner_all);
}

TEST_F(ImageIoTest, WriteReplacesExistingFileAndLeavesNoTemporaryFile) {
  writeImage(Image(3, 3), path("r.exr"));
  writeImage(Image(5, 4), path("r.exr"));
  EXPECT_EQ(readImage(path("r.exr")).width, 5);
  EXPECT_EQ(files(), std::vector<std::string>{"r.exr"});
}

TEST_F(ImageIoTest, EmptyImageIsRefused) {
  EXPECT_THROW(writeImage(Image(), path("e.png")), Error);
  EXPECT_TRUE(files().empty());
}

TEST_F(ImageIoTest, ReadingAMissingOrCorruptFileGivesError) {
  EXPECT_THROW(readImage(path("missing.png")), Error);
  EXPECT_THROW(readImageAttribute(path("missing.png"), "x"), Error);
  std::FILE* f = std::fopen(path("junk.png").c_str(), "wb");
  std::fputs("\x89PNG not really", f);
  std::fclose(f);
  EXPECT_THROW(readImage(path("junk.png")), Error);
}

TEST_F(ImageIoTest, GrayscaleIsReplicatedWithAlphaOne) {
  writeWithOiio<std::uint8_t>(path("g.png"), 2, 1, 1, OIIO::TypeDesc::UINT8, {0, 51});
  const Image back = readImage(path("g.png"));
  EXPECT_EQ(back.at(1, 0), glm::vec4(0.2f, 0.2f, 0.2f, 1.0f));
  EXPECT_EQ(back.at(0, 0), glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
}

TEST_F(ImageIoTest, GrayscaleWithAlphaIsPremultiplied) {
  writeWithOiio<std::uint8_t>(path("ga.png"), 1, 1, 2, OIIO::TypeDesc::UINT8, {255, 51}, true);
  const Image back = readImage(path("ga.png"));
  EXPECT_NEAR(back.at(0, 0).r, 0.2f, 1e-6f);
  EXPECT_NEAR(back.at(0, 0).a, 0.2f, 1e-6f);
}

TEST_F(ImageIoTest, RgbTiffGetsAlphaOne) {
  writeWithOiio<std::uint16_t>(path("rgb.tif"), 1, 1, 3, OIIO::TypeDesc::UINT16, {65535, 0, 13107});
  const Image back = readImage(path("rgb.tif"));
  EXPECT_EQ(back.at(0, 0), glm::vec4(1.0f, 0.0f, 0.2f, 1.0f));
}

TEST_F(ImageIoTest, StraightAlphaTiffIsPremultipliedAndAssociatedIsKept) {
  writeWithOiio<std::uint8_t>(path("s.tif"), 1, 1, 4, OIIO::TypeDesc::UINT8, {255, 102, 0, 51},
                              true);
  const Image s = readImage(path("s.tif"));
  EXPECT_NEAR(s.at(0, 0).r, 0.2f, 1e-6f);
  EXPECT_NEAR(s.at(0, 0).g, 0.4f * 0.2f, 1e-6f);
  EXPECT_NEAR(s.at(0, 0).a, 0.2f, 1e-6f);
  writeWithOiio<std::uint8_t>(path("p.tif"), 1, 1, 4, OIIO::TypeDesc::UINT8, {51, 20, 0, 51},
                              false);
  const Image p = readImage(path("p.tif"));
  EXPECT_NEAR(p.at(0, 0).r, 0.2f, 1e-6f);
  EXPECT_NEAR(p.at(0, 0).g, 20.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(p.at(0, 0).a, 0.2f, 1e-6f);
}

}  // namespace
}  // namespace voxplore
