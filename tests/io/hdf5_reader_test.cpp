// HDF5 reader tests: every file is written here with the HDF5 C API into a temporary directory.
#include "io/hdf5_reader.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/mapped_file.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using voxplore::Volume;
using voxplore::VoxelType;
using voxplore::test::errorOf;

void check(herr_t status, const char* what) {
  if (status < 0) throw std::runtime_error(std::string("test HDF5 call failed: ") + what);
}
hid_t checkId(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(std::string("test HDF5 call failed: ") + what);
  return id;
}

/// Writes an HDF5 file with the C API, holding the process-wide HDF5 lock while it exists.
class TestFile {
 public:
  explicit TestFile(const std::string& path) : lock_(voxplore::hdf5Mutex()) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    file_ = checkId(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "H5Fcreate");
  }
  ~TestFile() { H5Fclose(file_); }
  TestFile(const TestFile&) = delete;
  TestFile& operator=(const TestFile&) = delete;

  /// Creates dataset `path` (intermediate groups too) of `shape` (C order) and writes `data`
  /// (memory type `memType`) unless it is null.
  void dataset(const std::string& path, hid_t fileType, const std::vector<hsize_t>& shape,
               hid_t memType, const void* data, hid_t dcpl = H5P_DEFAULT) {
    const hid_t space = checkId(
        H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), "H5Screate");
    const hid_t lcpl = checkId(H5Pcreate(H5P_LINK_CREATE), "H5Pcreate");
    check(H5Pset_create_intermediate_group(lcpl, 1), "H5Pset_create_intermediate_group");
    const hid_t ds = checkId(
        H5Dcreate2(file_, path.c_str(), fileType, space, lcpl, dcpl, H5P_DEFAULT), "H5Dcreate2");
    if (data) check(H5Dwrite(ds, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite");
    H5Dclose(ds);
    H5Pclose(lcpl);
    H5Sclose(space);
  }

  void group(const std::string& path) {
    const hid_t lcpl = checkId(H5Pcreate(H5P_LINK_CREATE), "H5Pcreate");
    check(H5Pset_create_intermediate_group(lcpl, 1), "H5Pset_create_intermediate_group");
    const hid_t g =
        checkId(H5Gcreate2(file_, path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT), "H5Gcreate2");
    H5Gclose(g);
    H5Pclose(lcpl);
  }

  /// Adds a float64 attribute with `values` to the object at `path`.
  void attribute(const std::string& path, const std::string& name,
                 const std::vector<double>& values) {
    const hid_t object = checkId(H5Oopen(file_, path.c_str(), H5P_DEFAULT), "H5Oopen");
    const hsize_t n = values.size();
    const hid_t space = checkId(H5Screate_simple(1, &n, nullptr), "H5Screate");
    const hid_t attr =
        checkId(H5Acreate2(object, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT),
                "H5Acreate2");
    check(H5Awrite(attr, H5T_NATIVE_DOUBLE, values.data()), "H5Awrite");
    H5Aclose(attr);
    H5Sclose(space);
    H5Oclose(object);
  }

  hid_t id() const { return file_; }

 private:
  std::lock_guard<std::mutex> lock_;
  hid_t file_ = H5I_INVALID_HID;
};

/// A chunked, deflate-compressed creation property list.
class ChunkedDeflate {
 public:
  ChunkedDeflate(const std::vector<hsize_t>& chunk, unsigned level) {
    std::lock_guard<std::mutex> lock(voxplore::hdf5Mutex());
    dcpl_ = checkId(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate");
    check(H5Pset_chunk(dcpl_, static_cast<int>(chunk.size()), chunk.data()), "H5Pset_chunk");
    if (level > 0) check(H5Pset_deflate(dcpl_, level), "H5Pset_deflate");
  }
  ~ChunkedDeflate() {
    std::lock_guard<std::mutex> lock(voxplore::hdf5Mutex());
    H5Pclose(dcpl_);
  }
  ChunkedDeflate(const ChunkedDeflate&) = delete;
  ChunkedDeflate& operator=(const ChunkedDeflate&) = delete;
  hid_t id() const { return dcpl_; }

 private:
  hid_t dcpl_ = H5I_INVALID_HID;
};

class Hdf5Reader : public ::testing::Test {
 protected:
  std::string file(const std::string& name) const { return tmp_.file(name); }

  voxplore::test::TempDir tmp_;
  const fs::path& dir_ = tmp_.path();
};

constexpr hsize_t kNz = 3, kNy = 4, kNx = 5;
constexpr std::size_t kCount = kNz * kNy * kNx;

template <typename T>
std::vector<T> ramp(double scale, double offset) {
  std::vector<T> v(kCount);
  for (std::size_t i = 0; i < kCount; ++i)
    v[i] = static_cast<T>(static_cast<double>(i) * scale + offset);
  return v;
}

/// Checks shape, type and every voxel of a (kNz, kNy, kNx) volume against `data` (C order).
template <typename T>
void expectVoxels(const Volume& v, VoxelType type, const std::vector<T>& data) {
  ASSERT_EQ(v.dims(), (voxplore::Dims{kNx, kNy, kNz}));
  ASSERT_EQ(v.type(), type);
  for (hsize_t k = 0; k < kNz; ++k)
    for (hsize_t j = 0; j < kNy; ++j)
      for (hsize_t i = 0; i < kNx; ++i)
        ASSERT_DOUBLE_EQ(v.at(static_cast<std::int64_t>(i), static_cast<std::int64_t>(j),
                              static_cast<std::int64_t>(k)),
                         static_cast<double>(static_cast<float>(data[(k * kNy + j) * kNx + i])))
            << "voxel " << i << "," << j << "," << k;
}

bool hasNote(const Volume& v, const std::string& text) {
  for (const auto& n : v.notes())
    if (n.find(text) != std::string::npos) return true;
  return false;
}

template <typename T>
Volume writeAndRead(const std::string& path, hid_t fileType, hid_t memType,
                    const std::vector<T>& data) {
  {
    TestFile f(path);
    f.dataset("/volume", fileType, {kNz, kNy, kNx}, memType, data.data());
  }
  Volume v = voxplore::readHdf5(path, "/volume");
  voxplore::test::expectProbeMatches(voxplore::probeHdf5(path, "/volume"), v);
  voxplore::test::expectProbeMatches(voxplore::probeHdf5(path), v);  // the only dataset
  return v;
}

TEST_F(Hdf5Reader, UInt8RoundTrips) {
  const auto data = ramp<std::uint8_t>(3, 7);
  const Volume v = writeAndRead(file("u8.h5"), H5T_STD_U8LE, H5T_NATIVE_UINT8, data);
  expectVoxels(v, VoxelType::UInt8, data);
  EXPECT_TRUE(v.notes().empty());
  EXPECT_EQ(v.source, file("u8.h5"));
  EXPECT_DOUBLE_EQ(v.minValue(), 7);
  EXPECT_DOUBLE_EQ(v.maxValue(), 7 + 3 * (kCount - 1));
  EXPECT_EQ(v.spacing(), glm::dvec3(1, 1, 1));
}

TEST_F(Hdf5Reader, Int16RoundTrips) {
  const auto data = ramp<std::int16_t>(-311, 1000);
  const Volume v = writeAndRead(file("i16.h5"), H5T_STD_I16LE, H5T_NATIVE_INT16, data);
  expectVoxels(v, VoxelType::Int16, data);
  EXPECT_TRUE(v.notes().empty());
}

TEST_F(Hdf5Reader, BigEndianInt16RoundTrips) {
  const auto data = ramp<std::int16_t>(-257, 300);
  const Volume v = writeAndRead(file("i16be.h5"), H5T_STD_I16BE, H5T_NATIVE_INT16, data);
  expectVoxels(v, VoxelType::Int16, data);
}

TEST_F(Hdf5Reader, UInt16RoundTrips) {
  const auto data = ramp<std::uint16_t>(1000, 5);
  const Volume v = writeAndRead(file("u16.h5"), H5T_STD_U16LE, H5T_NATIVE_UINT16, data);
  expectVoxels(v, VoxelType::UInt16, data);
}

TEST_F(Hdf5Reader, Float32RoundTrips) {
  const auto data = ramp<float>(-0.25, 3.5);
  const Volume v = writeAndRead(file("f32.h5"), H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, data);
  expectVoxels(v, VoxelType::Float32, data);
  EXPECT_TRUE(v.notes().empty());
}

TEST_F(Hdf5Reader, Float64IsConvertedToFloat32WithNote) {
  const auto data = ramp<double>(0.125, -2.0);
  const Volume v = writeAndRead(file("f64.h5"), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data);
  expectVoxels(v, VoxelType::Float32, data);
  EXPECT_TRUE(hasNote(v, "float64 voxels converted to float32"));
}

TEST_F(Hdf5Reader, Int32IsConvertedToFloat32WithNote) {
  const auto data = ramp<std::int32_t>(-100000, 70000);
  const Volume v = writeAndRead(file("i32.h5"), H5T_STD_I32LE, H5T_NATIVE_INT32, data);
  expectVoxels(v, VoxelType::Float32, data);
  EXPECT_TRUE(hasNote(v, "int32 voxels converted to float32"));
}

TEST_F(Hdf5Reader, Int8IsConvertedToInt16WithNote) {
  const auto data = ramp<std::int8_t>(-2, 60);
  const Volume v = writeAndRead(file("i8.h5"), H5T_STD_I8LE, H5T_NATIVE_INT8, data);
  expectVoxels(v, VoxelType::Int16, data);
  EXPECT_TRUE(hasNote(v, "int8 voxels converted to int16"));
}

TEST_F(Hdf5Reader, UInt64IsConvertedToFloat32WithNote) {
  const auto data = ramp<std::uint64_t>(12345, 1);
  const Volume v = writeAndRead(file("u64.h5"), H5T_STD_U64LE, H5T_NATIVE_UINT64, data);
  expectVoxels(v, VoxelType::Float32, data);
  EXPECT_TRUE(hasNote(v, "uint64 voxels converted to float32"));
}

TEST_F(Hdf5Reader, ChunkedDeflateRoundTrips) {
  constexpr hsize_t nz = 37, ny = 20, nx = 30;
  std::vector<std::int16_t> data(nz * ny * nx);
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = static_cast<std::int16_t>((i * 7919) % 4001 - 2000);
  const std::string path = file("chunked.h5");
  {
    ChunkedDeflate dcpl({4, 8, 16}, 6);
    TestFile f(path);
    f.dataset("/data", H5T_STD_I16LE, {nz, ny, nx}, H5T_NATIVE_INT16, data.data(), dcpl.id());
  }
  const Volume v = voxplore::readHdf5(path, "data");
  ASSERT_EQ(v.dims(), (voxplore::Dims{nx, ny, nz}));
  ASSERT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(std::memcmp(v.data(), data.data(), data.size() * sizeof(std::int16_t)), 0);

  const auto list = voxplore::listHdf5Datasets(path);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_TRUE(list[0].chunked);
  EXPECT_EQ(list[0].compression, "deflate");
}

// Only two chunks written (one at the dataset's corner, partial): the sparse path reads them
// one by one and everything else is the fill value; a written-everywhere dataset of the same
// layout goes through the slab reader and must agree.
TEST_F(Hdf5Reader, SparseChunkedDatasetReadsWrittenChunksAndFillValue) {
  constexpr hsize_t nz = 37, ny = 20, nx = 30;
  constexpr std::int16_t kFill = -7;
  std::vector<std::int16_t> expected(nz * ny * nx, kFill);
  const hsize_t starts[2][3] = {{4, 8, 0}, {36, 16, 16}};  // chunk origins; the 2nd is partial
  const hsize_t extents[2][3] = {{4, 8, 16}, {1, 4, 14}};
  std::vector<std::vector<std::int16_t>> blocks;
  for (int b = 0; b < 2; ++b) {
    std::vector<std::int16_t> block(extents[b][0] * extents[b][1] * extents[b][2]);
    std::size_t n = 0;
    for (hsize_t z = 0; z < extents[b][0]; ++z)
      for (hsize_t y = 0; y < extents[b][1]; ++y)
        for (hsize_t x = 0; x < extents[b][2]; ++x, ++n) {
          block[n] = static_cast<std::int16_t>(100 * b + n % 97);
          expected[((starts[b][0] + z) * ny + starts[b][1] + y) * nx + starts[b][2] + x] = block[n];
        }
    blocks.push_back(std::move(block));
  }
  const std::string path = file("sparse.h5");
  {
    ChunkedDeflate dcpl({4, 8, 16}, 6);
    TestFile f(path);
    check(H5Pset_fill_value(dcpl.id(), H5T_NATIVE_INT16, &kFill), "H5Pset_fill_value");
    f.dataset("/data", H5T_STD_I16LE, {nz, ny, nx}, H5T_NATIVE_INT16, nullptr, dcpl.id());
    const hid_t ds = checkId(H5Dopen2(f.id(), "/data", H5P_DEFAULT), "H5Dopen2");
    const hid_t fileSpace = checkId(H5Dget_space(ds), "H5Dget_space");
    for (int b = 0; b < 2; ++b) {
      const hid_t mem = checkId(H5Screate_simple(3, extents[b], nullptr), "H5Screate");
      check(H5Sselect_hyperslab(fileSpace, H5S_SELECT_SET, starts[b], nullptr, extents[b], nullptr),
            "H5Sselect_hyperslab");
      check(H5Dwrite(ds, H5T_NATIVE_INT16, mem, fileSpace, H5P_DEFAULT, blocks[b].data()),
            "H5Dwrite");
      H5Sclose(mem);
    }
    H5Sclose(fileSpace);
    H5Dclose(ds);
  }
  std::vector<double> fractions;
  const Volume v = voxplore::readHdf5(path, "data", [&](double f) {
    fractions.push_back(f);
    return true;
  });
  ASSERT_EQ(v.dims(), (voxplore::Dims{nx, ny, nz}));
  ASSERT_EQ(v.type(), VoxelType::Int16);
  EXPECT_EQ(std::memcmp(v.data(), expected.data(), expected.size() * sizeof(std::int16_t)), 0);
  // One report per written chunk (and 0 or the last fraction again while waiting on the child).
  fractions.erase(std::unique(fractions.begin(), fractions.end()), fractions.end());
  fractions.erase(std::remove(fractions.begin(), fractions.end(), 0.0), fractions.end());
  ASSERT_EQ(fractions.size(), 2u);
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
  EXPECT_EQ(v.minValue(), kFill);

  // The same voxels, every chunk written: the slab reader gives the same volume.
  const std::string dense = file("dense.h5");
  {
    ChunkedDeflate dcpl({4, 8, 16}, 6);
    TestFile f(dense);
    f.dataset("/data", H5T_STD_I16LE, {nz, ny, nx}, H5T_NATIVE_INT16, expected.data(), dcpl.id());
  }
  const Volume d = voxplore::readHdf5(dense, "data");
  EXPECT_EQ(std::memcmp(d.data(), v.data(), v.bytes()), 0);
}

// Chunks larger than the current shape are legal where the dataset may grow (unlimited
// maximum shape); only a fixed dimension bounds them (damaged files that break that are
// refused: tests/fuzz/crashes/hdf5).
TEST_F(Hdf5Reader, ExtendibleDatasetWithChunksBeyondItsShapeIsRead) {
  const std::vector<std::uint16_t> data = ramp<std::uint16_t>(3.0, 7.0);
  const std::string path = file("extendible.h5");
  {
    ChunkedDeflate dcpl({8, 8, 8}, 1);
    TestFile f(path);
    const hsize_t shape[3] = {kNz, kNy, kNx},
                  maxShape[3] = {H5S_UNLIMITED, H5S_UNLIMITED, H5S_UNLIMITED};
    const hid_t space = checkId(H5Screate_simple(3, shape, maxShape), "H5Screate");
    const hid_t ds =
        checkId(H5Dcreate2(f.id(), "/v", H5T_STD_U16LE, space, H5P_DEFAULT, dcpl.id(), H5P_DEFAULT),
                "H5Dcreate2");
    check(H5Dwrite(ds, H5T_NATIVE_UINT16, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "H5Dwrite");
    H5Dclose(ds);
    H5Sclose(space);
  }
  const Volume v = voxplore::readHdf5(path, "/v");
  expectVoxels(v, VoxelType::UInt16, data);
  voxplore::test::expectProbeMatches(voxplore::probeHdf5(path, "/v"), v);
}

TEST_F(Hdf5Reader, DatasetInNestedGroupIsRead) {
  const auto data = ramp<std::uint16_t>(11, 2);
  const std::string path = file("nested.h5");
  {
    TestFile f(path);
    f.dataset("/exported/level1/raw", H5T_STD_U16LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT16,
              data.data());
  }
  expectVoxels(voxplore::readHdf5(path, "/exported/level1/raw"), VoxelType::UInt16, data);
  // The only 3D dataset is found without a name too.
  expectVoxels(voxplore::readHdf5(path, ""), VoxelType::UInt16, data);
}

TEST_F(Hdf5Reader, ListingFindsNested3DDatasetsAndSkipsOthers) {
  const std::string path = file("listing.h5");
  {
    ChunkedDeflate dcpl({2, 2, 2}, 4);
    TestFile f(path);
    std::vector<std::uint8_t> bytes(2 * 3 * 4, 1);
    std::vector<float> floats(6 * 7 * 8, 0.5f);
    std::vector<std::int16_t> flat(3 * 4, 2);
    f.dataset("/top", H5T_STD_U8LE, {2, 3, 4}, H5T_NATIVE_UINT8, bytes.data());
    f.dataset("/g/h/deep", H5T_IEEE_F32LE, {6, 7, 8}, H5T_NATIVE_FLOAT, floats.data(), dcpl.id());
    f.dataset("/g/flat", H5T_STD_I16LE, {3, 4}, H5T_NATIVE_INT16, flat.data());
    f.dataset("/g/h/i32", H5T_STD_I32BE, {2, 3, 4}, H5T_NATIVE_UINT8, bytes.data());
    f.group("/empty/group");
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, 4);
    std::vector<char> text(2 * 2 * 2 * 4, 'a');
    f.dataset("/g/strings", str, {2, 2, 2}, str, text.data());
    H5Tclose(str);
  }
  const auto list = voxplore::listHdf5Datasets(path);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].path, "/g/h/deep");
  EXPECT_EQ(list[0].dims, (voxplore::Dims{8, 7, 6}));
  EXPECT_EQ(list[0].type, "float32");
  EXPECT_TRUE(list[0].chunked);
  EXPECT_EQ(list[0].compression, "deflate");
  EXPECT_EQ(list[1].path, "/g/h/i32");
  EXPECT_EQ(list[1].type, "int32");
  EXPECT_EQ(list[2].path, "/top");
  EXPECT_EQ(list[2].dims, (voxplore::Dims{4, 3, 2}));
  EXPECT_EQ(list[2].type, "uint8");
  EXPECT_FALSE(list[2].chunked);
  EXPECT_EQ(list[2].compression, "");
}

TEST_F(Hdf5Reader, SpacingFromElementSizeUmIsZyx) {
  const auto data = ramp<std::uint8_t>(1, 0);
  const std::string path = file("esu.h5");
  {
    TestFile f(path);
    f.dataset("/stack", H5T_STD_U8LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT8, data.data());
    f.attribute("/stack", "element_size_um", {3.0, 2.0, 0.5});
  }
  const Volume v = voxplore::readHdf5(path, "/stack");
  EXPECT_EQ(v.spacing(), glm::dvec3(0.5, 2.0, 3.0));
}

TEST_F(Hdf5Reader, SpacingFromSpacingAttributeIsZyx) {
  const auto data = ramp<std::uint8_t>(1, 0);
  const std::string path = file("spacing.h5");
  {
    TestFile f(path);
    f.dataset("/stack", H5T_STD_U8LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT8, data.data());
    f.attribute("/stack", "spacing", {1.5, 0.25, 0.75});
  }
  EXPECT_EQ(voxplore::readHdf5(path, "/stack").spacing(), glm::dvec3(0.75, 0.25, 1.5));
}

TEST_F(Hdf5Reader, SpacingFromParentGroupWhenDatasetHasNone) {
  const auto data = ramp<std::uint8_t>(1, 0);
  const std::string path = file("group_spacing.h5");
  {
    TestFile f(path);
    f.dataset("/scan/volume", H5T_STD_U8LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT8, data.data());
    f.attribute("/scan", "voxel_size", {4.0, 5.0, 6.0});
  }
  EXPECT_EQ(voxplore::readHdf5(path, "/scan/volume").spacing(), glm::dvec3(6.0, 5.0, 4.0));
}

TEST_F(Hdf5Reader, EmptyNameWithSeveralDatasetsListsThem) {
  const auto data = ramp<std::uint8_t>(1, 0);
  const std::string path = file("two.h5");
  {
    TestFile f(path);
    f.dataset("/raw", H5T_STD_U8LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT8, data.data());
    f.dataset("/seg/labels", H5T_STD_U8LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT8, data.data());
  }
  const std::string msg = errorOf([&] { voxplore::readHdf5(path, ""); });
  EXPECT_NE(msg.find("two.h5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/raw"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/seg/labels"), std::string::npos) << msg;
  // Naming one of them works.
  expectVoxels(voxplore::readHdf5(path, "seg/labels"), VoxelType::UInt8, data);
}

TEST_F(Hdf5Reader, FileWithoutVolumeIsRefused) {
  const std::string path = file("flat_only.h5");
  {
    TestFile f(path);
    std::vector<std::uint8_t> flat(12, 0);
    f.dataset("/image", H5T_STD_U8LE, {3, 4}, H5T_NATIVE_UINT8, flat.data());
  }
  const std::string msg = errorOf([&] { voxplore::readHdf5(path, ""); });
  EXPECT_NE(msg.find("flat_only.h5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no 3D numeric dataset"), std::string::npos) << msg;
}

TEST_F(Hdf5Reader, Rank2DatasetIsRefused) {
  const std::string path = file("rank2.h5");
  {
    TestFile f(path);
    std::vector<std::uint8_t> flat(12, 0);
    f.dataset("/a", H5T_STD_U8LE, {3, 4}, H5T_NATIVE_UINT8, flat.data());
  }
  EXPECT_EQ(errorOf([&] { voxplore::readHdf5(path, "/a"); }),
            "rank2.h5: dataset /a has rank 2, must be 3 (or 4 with time first)");
}

TEST_F(Hdf5Reader, StringDatasetIsRefused) {
  const std::string path = file("strings.h5");
  {
    TestFile f(path);
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, 4);
    std::vector<char> text(2 * 2 * 2 * 4, 'x');
    f.dataset("/names", str, {2, 2, 2}, str, text.data());
    H5Tclose(str);
  }
  const std::string msg = errorOf([&] { voxplore::readHdf5(path, "/names"); });
  EXPECT_NE(msg.find("strings.h5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/names"), std::string::npos) << msg;
  EXPECT_NE(msg.find("string"), std::string::npos) << msg;
  EXPECT_NE(msg.find("must be numeric"), std::string::npos) << msg;
}

TEST_F(Hdf5Reader, NonHdf5FileIsRefused) {
  const std::string path = file("x.h5");
  std::ofstream(path) << "this is plain text, not HDF5\n";
  EXPECT_FALSE(voxplore::isHdf5File(path));
  EXPECT_EQ(errorOf([&] { voxplore::readHdf5(path, ""); }), "x.h5: not an HDF5 file");
  EXPECT_EQ(errorOf([&] { voxplore::listHdf5Datasets(path); }), "x.h5: not an HDF5 file");
}

TEST_F(Hdf5Reader, MissingFileIsRefused) {
  const std::string msg = errorOf([&] { voxplore::readHdf5(file("absent.h5"), ""); });
  EXPECT_NE(msg.find("absent.h5: cannot open the file"), std::string::npos) << msg;
  EXPECT_FALSE(voxplore::isHdf5File(file("absent.h5")));
}

TEST_F(Hdf5Reader, IsHdf5FileDetectsSignature) {
  const std::string path = file("sig.h5");
  { TestFile f(path); }
  EXPECT_TRUE(voxplore::isHdf5File(path));
}

TEST_F(Hdf5Reader, TruncatedFileIsRefused) {
  const std::string path = file("truncated.h5");
  std::vector<std::uint8_t> data(64 * 64 * 64);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 13);
  {
    TestFile f(path);
    f.dataset("/volume", H5T_STD_U8LE, {64, 64, 64}, H5T_NATIVE_UINT8, data.data());
  }
  fs::resize_file(path, fs::file_size(path) / 2);
  const std::string msg = errorOf([&] { voxplore::readHdf5(path, "/volume"); });
  EXPECT_NE(msg.find("truncated.h5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated", std::strlen("truncated.h5")), std::string::npos) << msg;
  const std::string listMsg = errorOf([&] { voxplore::listHdf5Datasets(path); });
  EXPECT_NE(listMsg.find("truncated.h5"), std::string::npos) << listMsg;
}

TEST_F(Hdf5Reader, UnwrittenContiguousDatasetIsRefused) {
  const std::string path = file("unwritten.h5");
  {
    TestFile f(path);
    f.dataset("/volume", H5T_STD_U16LE, {8, 8, 8}, H5T_NATIVE_UINT16, nullptr);
  }
  const std::string msg = errorOf([&] { voxplore::readHdf5(path, "/volume"); });
  EXPECT_NE(msg.find("unwritten.h5: dataset /volume stores 0 bytes"), std::string::npos) << msg;
  EXPECT_NE(msg.find("1024"), std::string::npos) << msg;
}

// An unfiltered chunk stored shorter than a whole chunk (a damaged file: libhdf5 1.10 copies a
// whole chunk out of it, past its own buffer; found by fuzz_hdf5) is refused before it is read,
// whether the dataset is read chunk by chunk (sparse) or in slabs (every chunk written).
TEST_F(Hdf5Reader, UnfilteredChunkShorterThanAWholeChunkIsRefused) {
  const hsize_t chunk[3] = {4, 8, 16};
  const std::vector<std::int16_t> whole(4 * 8 * 16, 5);
  const std::size_t full = whole.size() * sizeof(std::int16_t);
  struct Chunk {
    std::array<hsize_t, 3> offset;
    std::size_t bytes;
    std::uint32_t filterMask;  // bit i: filter i skipped
  };
  auto write = [&](const std::string& path, const std::vector<hsize_t>& shape, bool deflate,
                   const std::vector<Chunk>& chunks) {
    {
      const hid_t dcpl = checkId(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate");
      check(H5Pset_chunk(dcpl, 3, chunk), "H5Pset_chunk");
      if (deflate) check(H5Pset_deflate(dcpl, 4), "H5Pset_deflate");
      TestFile f(path);
      f.dataset("/data", H5T_STD_I16LE, shape, H5T_NATIVE_INT16, nullptr, dcpl);
      H5Pclose(dcpl);
    }
    std::lock_guard<std::mutex> lock(voxplore::hdf5Mutex());
    const hid_t file = checkId(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), "H5Fopen");
    const hid_t ds = checkId(H5Dopen2(file, "/data", H5P_DEFAULT), "H5Dopen2");
    for (const Chunk& c : chunks)
      check(H5Dwrite_chunk(ds, H5P_DEFAULT, c.filterMask, c.offset.data(), c.bytes, whole.data()),
            "H5Dwrite_chunk");
    H5Dclose(ds);
    H5Fclose(file);
  };
  // Unfiltered, sparse (2 of 60 chunks written; read chunk by chunk), one chunk 153 bytes long.
  const std::string sparse = file("short_sparse.h5");
  write(sparse, {37, 20, 30}, false, {{{0, 0, 0}, full, 0}, {{4, 8, 0}, 153, 0}});
  std::string msg = errorOf([&] { voxplore::readHdf5(sparse, "/data"); });
  EXPECT_NE(msg.find("short_sparse.h5: dataset /data stores " + std::to_string(full + 153) +
                     " bytes for 2"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("(damaged file)"), std::string::npos) << msg;
  // Unfiltered, every chunk written (read in slabs), one short.
  const std::string dense = file("short_dense.h5");
  write(dense, {8, 8, 16}, false, {{{0, 0, 0}, full, 0}, {{4, 0, 0}, 100, 0}});
  msg = errorOf([&] { voxplore::readHdf5(dense, "/data"); });
  EXPECT_NE(msg.find("short_dense.h5: dataset /data stores " + std::to_string(full + 100) +
                     " bytes for 2"),
            std::string::npos)
      << msg;
  // Deflated, sparse, with a chunk that skipped the filter (stored raw) and is short.
  const std::string skipped = file("short_skipped.h5");
  write(skipped, {37, 20, 30}, true, {{{4, 8, 0}, 153, 1}});
  msg = errorOf([&] { voxplore::readHdf5(skipped, "/data"); });
  EXPECT_NE(msg.find("short_skipped.h5: chunk 0 of dataset /data stores 153 bytes"),
            std::string::npos)
      << msg;
  // Whole chunks, raw or with a skipped filter, are read.
  const std::string good = file("whole_chunks.h5");
  write(good, {8, 8, 16}, false, {{{0, 0, 0}, full, 0}, {{4, 0, 0}, full, 0}});
  const Volume v = voxplore::readHdf5(good, "/data");
  EXPECT_EQ(v.minValue(), 5);
  EXPECT_EQ(v.maxValue(), 5);
  const std::string raw = file("whole_skipped.h5");
  write(raw, {37, 20, 30}, true, {{{4, 8, 0}, full, 1}});
  const Volume r = voxplore::readHdf5(raw, "/data");
  EXPECT_EQ(r.maxValue(), 5);
}

TEST_F(Hdf5Reader, MissingDatasetIsRefused) {
  const auto data = ramp<std::uint8_t>(1, 0);
  const std::string path = file("missing.h5");
  {
    TestFile f(path);
    f.dataset("/g/volume", H5T_STD_U8LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT8, data.data());
  }
  for (const char* name : {"/nope", "/g/nope", "/nope/deeper", "/g/volume/below"}) {
    const std::string msg = errorOf([&] { voxplore::readHdf5(path, name); });
    EXPECT_NE(msg.find("missing.h5: no dataset " + std::string(name)), std::string::npos) << msg;
    EXPECT_NE(msg.find("/g/volume"), std::string::npos) << msg;  // the choices
  }
  const std::string msg = errorOf([&] { voxplore::readHdf5(path, "/g"); });
  EXPECT_EQ(msg, "missing.h5: /g is a group, not a dataset");
}

TEST_F(Hdf5Reader, InvalidSpacingIsRefused) {
  const auto data = ramp<std::uint8_t>(1, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::vector<double>> bad = {{1, -1, 1}, {0, 1, 1}, {1, 1, nan}};
  int n = 0;
  for (const char* attribute : {"element_size_um", "spacing", "voxel_size"}) {
    for (const auto& values : bad) {
      const std::string name = "badspacing" + std::to_string(n++) + ".h5";
      {
        TestFile f(file(name));
        f.dataset("/v", H5T_STD_U8LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT8, data.data());
        f.attribute("/v", attribute, values);
      }
      const std::string msg = errorOf([&] { voxplore::readHdf5(file(name), "/v"); });
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
      EXPECT_NE(msg.find(std::string("attribute ") + attribute + " of /v"), std::string::npos)
          << msg;
      EXPECT_NE(msg.find("must be finite and > 0"), std::string::npos) << msg;
    }
  }
}

TEST_F(Hdf5Reader, SpacingWithWrongCountIsRefused) {
  const auto data = ramp<std::uint8_t>(1, 0);
  const std::string path = file("two_values.h5");
  {
    TestFile f(path);
    f.dataset("/v", H5T_STD_U8LE, {kNz, kNy, kNx}, H5T_NATIVE_UINT8, data.data());
    f.attribute("/v", "element_size_um", {1.0, 2.0});
  }
  EXPECT_EQ(errorOf([&] { voxplore::readHdf5(path, "/v"); }),
            "two_values.h5: attribute element_size_um of /v has 2 values, must be 3 (z, y, x)");
}

TEST_F(Hdf5Reader, ZeroSizedDimensionIsRefused) {
  const std::string path = file("empty.h5");
  {
    TestFile f(path);
    f.dataset("/v", H5T_STD_U8LE, {0, 4, 4}, H5T_NATIVE_UINT8, nullptr);
  }
  const std::string msg = errorOf([&] { voxplore::readHdf5(path, "/v"); });
  EXPECT_NE(msg.find("empty.h5: dataset /v has shape 0 x 4 x 4"), std::string::npos) << msg;
}

TEST_F(Hdf5Reader, OverflowingShapeIsRefusedBeforeAllocating) {
  const std::string path = file("huge.h5");
  {
    ChunkedDeflate dcpl({1, 64, 64}, 0);
    TestFile f(path);
    const hsize_t big = hsize_t{1} << 30;
    f.dataset("/v", H5T_STD_U16LE, {big, big, big}, H5T_NATIVE_UINT16, nullptr, dcpl.id());
  }
  const std::string msg = errorOf([&] { voxplore::readHdf5(path, "/v"); });
  EXPECT_NE(msg.find("huge.h5: dataset /v"), std::string::npos) << msg;
  EXPECT_NE(msg.find("overflow"), std::string::npos) << msg;
}

TEST_F(Hdf5Reader, NanVoxelsAreReplacedAndCounted) {
  auto data = ramp<float>(0.5, 1.0);
  data[3] = std::numeric_limits<float>::quiet_NaN();
  data[10] = std::numeric_limits<float>::infinity();
  data[20] = std::numeric_limits<float>::quiet_NaN();
  const Volume v = writeAndRead(file("nan.h5"), H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, data);
  EXPECT_EQ(v.nonFiniteCount(), 3);
  EXPECT_DOUBLE_EQ(v.minValue(), 1.0);
  EXPECT_DOUBLE_EQ(v.at(3, 0, 0), 1.0);
  EXPECT_DOUBLE_EQ(v.at(0, 2, 0), 1.0);  // index 10
  EXPECT_DOUBLE_EQ(v.at(0, 0, 1), 1.0);  // index 20
  EXPECT_TRUE(hasNote(v, "3 NaN or infinite voxels replaced"));
}

TEST_F(Hdf5Reader, ProgressIsReportedPerSlabAndCanCancel) {
  // 512 x 512 x 80 uint8 = 20 MiB: more than one 16 MiB slab.
  constexpr hsize_t nz = 80, ny = 512, nx = 512;
  std::vector<std::uint8_t> data(nz * ny * nx);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i % 251);
  const std::string path = file("big.h5");
  {
    TestFile f(path);
    f.dataset("/v", H5T_STD_U8LE, {nz, ny, nx}, H5T_NATIVE_UINT8, data.data());
  }
  // Read slab by slab (mapped, a contiguous dataset is no read: its one fraction is 1, and
  // a cancel then still stops the load).
  std::vector<double> fractions;
  voxplore::setFileMappingEnabled(false);
  const Volume v = voxplore::readHdf5(path, "/v", [&](double f) {
    fractions.push_back(f);
    return true;
  });
  voxplore::setFileMappingEnabled(true);
  EXPECT_FALSE(v.mapped());
  // (Fractions repeat while the parent waits on the child; each slab adds a larger one.)
  fractions.erase(std::unique(fractions.begin(), fractions.end()), fractions.end());
  ASSERT_GE(fractions.size(), 2u);
  for (std::size_t i = 1; i < fractions.size(); ++i) EXPECT_GT(fractions[i], fractions[i - 1]);
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
  EXPECT_EQ(std::memcmp(v.data(), data.data(), data.size()), 0);

  EXPECT_EQ(errorOf([&] { voxplore::readHdf5(path, "/v", [](double) { return false; }); }),
            "loading cancelled");
  std::vector<double> mappedFractions;
  const Volume m = voxplore::readHdf5(path, "/v", [&](double f) {
    mappedFractions.push_back(f);
    return true;
  });
  EXPECT_TRUE(m.mapped());
  EXPECT_EQ(mappedFractions.back(), 1.0);
  EXPECT_EQ(std::memcmp(m.data(), data.data(), data.size()), 0);
  // The lock is free again after a cancelled read.
  EXPECT_EQ(voxplore::listHdf5Datasets(path).size(), 1u);
}

}  // namespace

namespace {
TEST(Hdf5Damaged, AFileThatCrashesLibhdf5GivesOneSentence) {
  // Found by fuzz_hdf5: libhdf5 1.10.8 reads through NULL inside H5Lvisit on this damaged file.
  const std::string path =
      std::string(VOXPLORE_FUZZ_CRASHES) + "/hdf5/crash-0c7779d29b9f81fc743dc8c343bf7b09cafb5d47";
  for (int i = 0; i < 2; ++i) {  // a failed check is not remembered as passed
    const std::string msg = errorOf([&] { voxplore::listHdf5Datasets(path); });
    EXPECT_NE(msg.find("the HDF5 library crashed reading this file's metadata"), std::string::npos)
        << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  EXPECT_NE(errorOf([&] { voxplore::readHdf5(path, ""); }).find("crashed"), std::string::npos);
  EXPECT_NE(errorOf([&] { voxplore::probeHdf5(path, ""); }).find("crashed"), std::string::npos);
}
}  // namespace
