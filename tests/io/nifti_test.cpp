#include "io/nifti.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "io/nifti_writer.h"
#include "io/volume_io.h"

namespace voxplore {
namespace {

using test::NiftiHeader;
using test::TempDir;

template <typename T>
std::string payloadOf(int n, bool swap, T (*f)(int)) {
  std::string s(static_cast<std::size_t>(n) * sizeof(T), '\0');
  for (int i = 0; i < n; ++i) {
    T v = f(i);
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (swap)
      for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
    std::memcpy(s.data() + i * sizeof(T), b, sizeof(T));
  }
  return s;
}

TEST(Nifti, ReadsEveryDatatypeInBothEndiansAndGzip) {
  TempDir dir;
  struct Case {
    std::int16_t datatype, bitpix;
    VoxelType stored;
  };
  for (bool big : {false, true}) {
    for (bool gz : {false, true}) {
      for (const Case c : {Case{2, 8, VoxelType::UInt8}, Case{4, 16, VoxelType::Int16},
                           Case{512, 16, VoxelType::UInt16}, Case{16, 32, VoxelType::Float32},
                           Case{8, 32, VoxelType::Float32}, Case{64, 64, VoxelType::Float32},
                           Case{256, 8, VoxelType::Int16}}) {
        NiftiHeader h;
        h.bigEndian = big;
        h.datatype = c.datatype;
        h.bitpix = c.bitpix;
        h.pixdim[1] = 0.5f;
        h.pixdim[2] = 0.75f;
        h.pixdim[3] = 2.0f;
        std::string payload;
        switch (c.datatype) {
          case 2:
            payload = payloadOf<std::uint8_t>(24, big, [](int i) { return std::uint8_t(i); });
            break;
          case 4:
            payload = payloadOf<std::int16_t>(24, big, [](int i) { return std::int16_t(i - 5); });
            break;
          case 512:
            payload =
                payloadOf<std::uint16_t>(24, big, [](int i) { return std::uint16_t(i * 1000); });
            break;
          case 16:
            payload = payloadOf<float>(24, big, [](int i) { return i * 0.5f; });
            break;
          case 8:
            payload = payloadOf<std::int32_t>(24, big, [](int i) { return i * 100000; });
            break;
          case 64:
            payload = payloadOf<double>(24, big, [](int i) { return i * 0.25; });
            break;
          case 256:
            payload = payloadOf<std::int8_t>(24, big, [](int i) { return std::int8_t(-i); });
            break;
        }
        const std::string path = dir.file(gz ? "v.nii.gz" : "v.nii");
        test::writeNifti(path, h, payload, gz);
        SCOPED_TRACE(testing::Message()
                     << "datatype " << c.datatype << " big " << big << " gz " << gz);
        const Volume v = loadVolume(path);
        test::expectProbeMatches(probeVolume(path), v);
        EXPECT_EQ(v.type(), c.stored);
        EXPECT_EQ(v.dims(), (Dims{4, 3, 2}));
        EXPECT_EQ(v.spacing(), glm::dvec3(0.5, 0.75, 2.0));
        const double expected1 = c.datatype == 2     ? 1
                                 : c.datatype == 4   ? -4
                                 : c.datatype == 512 ? 1000
                                 : c.datatype == 16  ? 0.5
                                 : c.datatype == 8   ? 100000
                                 : c.datatype == 64  ? 0.25
                                                     : -1;
        EXPECT_EQ(v.at(1, 0, 0), expected1);
      }
    }
  }
}

TEST(Nifti, SclSlopeAndInterGiveDataUnits) {
  TempDir dir;
  NiftiHeader h;
  h.datatype = 4;
  h.bitpix = 16;
  h.sclSlope = 2;
  h.sclInter = -1024;
  test::writeNifti(dir.file("ct.nii"), h,
                   payloadOf<std::int16_t>(24, false, [](int i) { return std::int16_t(i); }));
  const Volume v = loadVolume(dir.file("ct.nii"));
  EXPECT_EQ(v.type(), VoxelType::Float32);
  EXPECT_EQ(v.at(0, 0, 0), -1024);
  EXPECT_EQ(v.at(1, 0, 0), -1022);
  // Slope 0 means "no scaling" (NIfTI-1).
  h.sclSlope = 0;
  test::writeNifti(dir.file("n.nii"), h,
                   payloadOf<std::int16_t>(24, false, [](int i) { return std::int16_t(i); }));
  EXPECT_EQ(loadVolume(dir.file("n.nii")).type(), VoxelType::Int16);
}

TEST(Nifti, VoxOffsetAndSformOriginAreHonoured) {
  TempDir dir;
  NiftiHeader h;
  h.voxOffset = 400;
  h.sformCode = 1;
  h.srow[0][0] = -1;  // x runs towards -x: flipped into place
  h.srow[0][3] = 10;
  h.srow[1][3] = -5;
  h.srow[2][3] = 2;
  test::writeNifti(dir.file("o.nii"), h,
                   payloadOf<std::uint8_t>(24, false, [](int i) { return std::uint8_t(i); }));
  const Volume v = loadVolume(dir.file("o.nii"));
  EXPECT_EQ(v.at(0, 0, 0), 3);  // the file's x = 3 sits at world x = 7, now the first
  EXPECT_EQ(v.origin(), glm::dvec3(7, -5, 2));
}

TEST(Nifti, HeaderImagePairIsRead) {
  TempDir dir;
  NiftiHeader h;
  std::memcpy(h.magic, "ni1", 4);
  h.voxOffset = 0;
  test::writeBytes(dir.file("p.hdr"), test::niftiHeaderBytes(h).substr(0, 348));
  test::writeBytes(dir.file("p.img"),
                   payloadOf<std::uint8_t>(24, false, [](int i) { return std::uint8_t(2 * i); }));
  EXPECT_EQ(loadVolume(dir.file("p.hdr")).at(1, 0, 0), 2);
}

}  // namespace
}  // namespace voxplore
