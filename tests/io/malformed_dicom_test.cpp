// Malformed DICOM series, written by GDCM's writer with a field left out or spoilt: each is
// refused with one sentence naming the file (or series) and the field or the problem, never a
// silently wrong volume; every prefix of a valid file is refused without a crash.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"
#include "dicom_writer.h"
#include "io/dicom.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::DicomSpec;
using test::TempDir;

void expectRefused(const std::string& path, std::initializer_list<const char*> parts) {
  const std::string message = test::errorOf([&] { loadVolume(path); });
  for (const char* p : parts)
    EXPECT_NE(message.find(p), std::string::npos) << "message: " << message << "\nmissing: " << p;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.find("Doe"), std::string::npos) << "names the patient: " << message;
}

/// prefix + k (appended: GCC 12 warns falsely on "a" + std::to_string(k) here).
std::string named(const std::string& prefix, int k) {
  std::string s = prefix;
  s.append(std::to_string(k));
  return s;
}

/// One 5 x 4 slice with the spec's fields.
std::string oneFile(const TempDir& dir, DicomSpec s, const std::string& name = "bad.dcm") {
  if (s.values.empty()) s.values.assign(std::size_t(s.columns * s.rows * s.frames), 7);
  // Each file in a folder of its own: a file opens with the files of its series beside it.
  const std::filesystem::path folder = dir.path() / (name + ".d");
  std::filesystem::create_directories(folder);
  const std::string path = (folder / name).string();
  test::writeDicom(path, s);
  return path;
}

/// One slice of a series, written into the folder itself.
void sliceIn(const TempDir& dir, DicomSpec s, const std::string& name) {
  if (s.values.empty()) s.values.assign(std::size_t(s.columns * s.rows * s.frames), 7);
  test::writeDicom(dir.file(name), s);
}

TEST(MalformedDicom, HeaderFieldsAreNamed) {
  TempDir dir;
  DicomSpec s;
  s.pixelSpacing.reset();
  s.imagerPixelSpacing = "0.4\\-1";
  expectRefused(oneFile(dir, s, "a.dcm"),
                {"a.dcm", "ImagerPixelSpacing (0018,1164) = 0.4\\-1", "must be positive"});
  s = {};
  s.pixelSpacing = "0\\0.5";
  expectRefused(oneFile(dir, s, "b.dcm"), {"b.dcm", "PixelSpacing", "must be positive"});
  s.pixelSpacing = "nan\\0.5";
  expectRefused(oneFile(dir, s, "c.dcm"), {"c.dcm", "PixelSpacing", "finite numbers"});
  s.pixelSpacing = "0.5";
  expectRefused(oneFile(dir, s, "d.dcm"), {"d.dcm", "PixelSpacing", "must give 2"});
  s = {};
  s.rowsText = "0";
  expectRefused(oneFile(dir, s, "e.dcm"), {"e.dcm", "Rows x Columns", "at least 1"});
  s = {};
  s.framesText = "2000000000";
  expectRefused(oneFile(dir, s, "f.dcm"), {"f.dcm", "NumberOfFrames (0028,0008)"});
  s = {};
  s.rowsText = "65535";
  s.columnsText = "65535";
  expectRefused(oneFile(dir, s, "g.dcm"), {"g.dcm: the pixel data holds 40 bytes",
                                           "(65535 x 65535 x 1 x 16) need 8589672450"});
  s = {};
  s.bitsAllocatedWritten = 32;
  expectRefused(oneFile(dir, s, "h.dcm"), {"h.dcm", "BitsAllocated (0028,0100) = 32"});
  s = {};
  s.photometric = "RGB";
  expectRefused(oneFile(dir, s, "i.dcm"), {"i.dcm", "PhotometricInterpretation"});
  s = {};
  s.slope = 0.0;
  expectRefused(oneFile(dir, s, "j.dcm"), {"j.dcm", "RescaleSlope"});
  s = {};
  s.truncateBy = 10;
  EXPECT_EQ(test::errorOf([&] { loadVolume(oneFile(dir, s, "k.dcm")); }),
            "k.dcm: the pixel data holds 30 bytes, the header's rows x columns x frames x bits (4 "
            "x 5 x 1 x 16) need 40 bytes");
  s = {};
  s.orientation = std::array<double, 6>{1, 0, 0, 1, 0, 0};
  expectRefused(oneFile(dir, s, "l.dcm"), {"l.dcm", "ImageOrientationPatient", "orthogonal"});
}

TEST(MalformedDicom, AFileThatEndsInsideItsPixelDataIsRefusedNotPadded) {
  TempDir dir;
  DicomSpec s;
  s.values.assign(20, 7);
  for (const char* syntax : {"", "1.2.840.10008.1.2"}) {  // explicit, implicit VR little endian
    const std::string path = oneFile(dir, s, *syntax ? "implicit.dcm" : "explicit.dcm");
    if (*syntax) test::recompressDicom(path, syntax);
    const std::string bytes = test::readBytes(path);
    ASSERT_NO_THROW(loadVolume(path));
    // The file's last 3 bytes cut: its PixelData length still says 40 bytes.
    test::writeBytes(path, bytes.substr(0, bytes.size() - 3));
    const std::string name = *syntax ? "implicit.dcm" : "explicit.dcm";
    const std::string expected = name +
                                 ": the pixel data holds 37 bytes, the header's rows x columns x "
                                 "frames x bits (4 x 5 x 1 x 16) need 40 bytes";
    EXPECT_EQ(test::errorOf([&] { loadVolume(path); }), expected);
    EXPECT_EQ(test::errorOf([&] { probeVolume(path); }), expected);
  }
}

TEST(MalformedDicom, SeriesThatMakeNoRegularGridAreRefused) {
  {  // a missing slice
    TempDir dir;
    const auto files = test::writeDicomSeries(dir.path().string(), {}, 6, 1.5, {0, 0, 0});
    std::filesystem::remove(files[3]);
    expectRefused(dir.path().string(), {"1 slice(s) missing between", "a gap of 3 mm"});
  }
  {  // mixed sizes
    TempDir dir;
    test::writeDicomSeries(dir.path().string(), {}, 3, 1.0, {0, 0, 0});
    DicomSpec wide;
    wide.columns = 6;
    wide.position = glm::dvec3(0, 0, 3);
    sliceIn(dir, wide, "wide");
    expectRefused(dir.path().string(), {"mixed image sizes", "wide is 6 x 4"});
  }
  {  // mixed orientations
    TempDir dir;
    test::writeDicomSeries(dir.path().string(), {}, 3, 1.0, {0, 0, 0});
    DicomSpec turned;
    turned.orientation = std::array<double, 6>{0, 1, 0, 1, 0, 0};
    turned.position = glm::dvec3(0, 0, 3);
    sliceIn(dir, turned, "turned");
    expectRefused(dir.path().string(), {"mixed orientations", "turned"});
  }
  {  // gantry tilt: each slice shifted along y as it moves along z
    TempDir dir;
    for (int k = 0; k < 3; ++k) {
      DicomSpec t;
      t.position = glm::dvec3(0, 0.3 * k, k);
      sliceIn(dir, t, named("T", k));
    }
    expectRefused(dir.path().string(), {"gantry tilt"});
  }
  {  // two slices at one position
    TempDir dir;
    for (int k = 0; k < 3; ++k) {
      DicomSpec t;
      t.position = glm::dvec3(0, 0, k == 2 ? 1 : k);
      sliceIn(dir, t, named("D", k));
    }
    expectRefused(dir.path().string(), {"two slices at the same position"});
  }
  {  // irregular spacing
    TempDir dir;
    const double z[] = {0, 1, 2.6, 3.4, 4.4};
    for (int k = 0; k < 5; ++k) {
      DicomSpec t;
      t.position = glm::dvec3(0, 0, z[k]);
      sliceIn(dir, t, named("R", k));
    }
    expectRefused(dir.path().string(), {"irregular slice spacing"});
  }
  {  // no positions
    TempDir dir;
    for (int k = 0; k < 2; ++k) {
      DicomSpec t;
      t.position.reset();
      sliceIn(dir, t, named("P", k));
    }
    expectRefused(dir.path().string(), {"ImagePositionPatient (0020,0032) is missing"});
  }
}

TEST(MalformedDicom, SlightlyUnevenSpacingLoadsWithANote) {
  TempDir dir;
  const double z[] = {0, 1, 2.02, 3, 4};
  for (int k = 0; k < 5; ++k) {
    DicomSpec t;
    t.position = glm::dvec3(0, 0, z[k]);
    sliceIn(dir, t, named("U", k));
  }
  const Volume v = loadVolume(dir.path().string());
  EXPECT_DOUBLE_EQ(v.spacing().z, 1.0);
  ASSERT_FALSE(v.notes().empty());
  EXPECT_NE(v.notes().front().find("spacing varies from 0.98 to 1.02"), std::string::npos)
      << v.notes().front();
}

TEST(MalformedDicom, FoldersAndFilesWithoutDicomSayWhat) {
  TempDir dir;
  test::writeBytes(dir.file("notes.txt"), "no images here");
  expectRefused(dir.path().string(), {"folder holds no DICOM series"});
  test::writeBytes(dir.file("fake.dcm"), "not DICOM at all");
  expectRefused(dir.file("fake.dcm"), {"fake.dcm", "not a readable DICOM file"});
  expectRefused(dir.path().string(), {"fake.dcm", "not a readable DICOM file"});
}

TEST(MalformedDicom, EveryPrefixOfAFileIsRefusedWithoutACrash) {
  TempDir dir;
  DicomSpec s;
  s.slope = 1;
  s.intercept = -5;
  const std::string path = oneFile(dir, s, "whole.dcm");
  const std::string bytes = test::readBytes(path);
  ASSERT_NO_THROW(loadVolume(path));
  // Cut anywhere, also inside the pixel data's value (which GDCM pads).
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::string cut = dir.file("cut.dcm");
    test::writeBytes(cut, bytes.substr(0, n));
    try {
      loadVolume(cut);
      ADD_FAILURE() << "a prefix of " << n << " bytes loaded";
    } catch (const Error&) {
    }
  }
}

}  // namespace
}  // namespace voxplore
