// Malformed files of every format: each is refused with one sentence naming the file and the
// field, never a crash, never an allocation beyond what the file can hold (ASan checks the
// latter in the asan preset).
#include <gtest/gtest.h>

#include <functional>

#include "core/error.h"
#include "io/nifti_writer.h"
#include "io/volume_io.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::NiftiHeader;

struct Malformed {
  std::string name;  // file name: its extension picks the reader
  std::function<void(const std::string& path)> write;
  std::vector<std::string> mustContain;
  std::string raw = "";  // raw descriptor, for raw files
};

std::string nrrd(const std::string& fields, const std::string& payload = std::string(24, '\1')) {
  std::string s = "NRRD0004\n";  // appended piecewise: GCC 12 warns falsely on a + b + c here
  s.append(fields).append("\n").append(payload);
  return s;
}
const std::string kGood = "type: uint8\ndimension: 3\nsizes: 2 3 4\nencoding: raw\n";

std::function<void(const std::string&)> bytes(std::string b) {
  return [b](const std::string& p) { test::writeBytes(p, b); };
}
std::function<void(const std::string&)> nifti(std::function<void(NiftiHeader&)> edit,
                                              std::size_t payload = 24, bool gz = false) {
  return [edit, payload, gz](const std::string& p) {
    NiftiHeader h;
    edit(h);
    test::writeNifti(p, h, std::string(payload, '\2'), gz);
  };
}
std::function<void(const std::string&)> truncated(std::function<void(const std::string&)> w,
                                                  std::size_t keep) {
  return [w, keep](const std::string& p) {
    w(p);
    test::writeBytes(p, test::readBytes(p).substr(0, keep));
  };
}

std::vector<Malformed> cases() {
  std::vector<Malformed> c;
  // NRRD
  c.push_back({"magic.nrrd", bytes("NRRX0004\ntype: uint8\n\n"), {"magic.nrrd", "NRRD magic"}});
  c.push_back({"empty.nrrd", bytes(""), {"empty.nrrd", "NRRD"}});
  c.push_back({"notype.nrrd",
               bytes(nrrd("dimension: 3\nsizes: 2 3 4\nencoding: raw\n")),
               {"notype.nrrd", "'type'"}});
  c.push_back({"badtype.nrrd",
               bytes(nrrd("type: complex\ndimension: 3\nsizes: 2 3 4\nencoding: raw\n")),
               {"badtype.nrrd", "type = 'complex'"}});
  c.push_back({"dim2.nrrd",
               bytes(nrrd("type: uint8\ndimension: 2\nsizes: 2 3\nencoding: raw\n")),
               {"dim2.nrrd", "dimension = 2"}});
  c.push_back(
      {"dim9.nrrd",
       bytes(nrrd("type: uint8\ndimension: 99999999999999999999\nsizes: 2 3\nencoding: raw\n")),
       {"dim9.nrrd", "dimension"}});
  c.push_back({"sizes2.nrrd",
               bytes(nrrd("type: uint8\ndimension: 3\nsizes: 2 3\nencoding: raw\n")),
               {"sizes2.nrrd", "sizes has 2"}});
  c.push_back({"negsize.nrrd",
               bytes(nrrd("type: uint8\ndimension: 3\nsizes: 2 -3 4\nencoding: raw\n")),
               {"negsize.nrrd", "sizes[1] = -3"}});
  c.push_back({"zerosize.nrrd",
               bytes(nrrd("type: uint8\ndimension: 3\nsizes: 0 3 4\nencoding: raw\n")),
               {"zerosize.nrrd", "sizes[0] = 0"}});
  c.push_back({"textsize.nrrd",
               bytes(nrrd("type: uint8\ndimension: 3\nsizes: 2 x 4\nencoding: raw\n")),
               {"textsize.nrrd", "sizes[1]"}});
  c.push_back({"overflow.nrrd",
               bytes(nrrd("type: double\ndimension: 3\nsizes: 4000000000 4000000000 "
                          "4000000000\nencoding: raw\nendian: little\n")),
               {"overflow.nrrd", "overflow"}});
  c.push_back({"huge.nrrd",
               bytes(nrrd("type: uint8\ndimension: 3\nsizes: 100000 100000 1000\nencoding: raw\n")),
               {"huge.nrrd", "holds only"}});
  c.push_back(
      {"short.nrrd", bytes(nrrd(kGood, std::string(23, '\1'))), {"short.nrrd", "holds only"}});
  c.push_back({"noend.nrrd",
               bytes(nrrd("type: uint16\ndimension: 3\nsizes: 2 3 4\nencoding: raw\n",
                          std::string(48, '\1'))),
               {"noend.nrrd", "'endian'"}});
  c.push_back(
      {"badend.nrrd",
       bytes(nrrd("type: uint16\ndimension: 3\nsizes: 2 3 4\nencoding: raw\nendian: middle\n")),
       {"badend.nrrd", "endian = 'middle'"}});
  c.push_back({"enc.nrrd",
               bytes(nrrd("type: uint8\ndimension: 3\nsizes: 2 3 4\nencoding: bzip2\n")),
               {"enc.nrrd", "encoding = 'bzip2'"}});
  c.push_back({"spacing0.nrrd",
               bytes(nrrd(kGood + "spacings: 1 0 1\n")),
               {"spacing0.nrrd", "spacing[1] = 0"}});
  c.push_back({"spacingnan.nrrd",
               bytes(nrrd(kGood + "spacings: 1 nan 1\n")),
               {"spacingnan.nrrd", "spacing"}});
  c.push_back({"spacingneg.nrrd",
               bytes(nrrd(kGood + "spacings: -1 1 1\n")),
               {"spacingneg.nrrd", "spacing[0] = -1"}});
  c.push_back({"oblique.nrrd",
               bytes(nrrd(kGood + "space directions: (1,1,0) (0,1,0) (0,0,1)\n")),
               {"oblique.nrrd", "not perpendicular"}});
  c.push_back({"dirs2.nrrd",
               bytes(nrrd(kGood + "space directions: (1,0,0) (0,1,0)\n")),
               {"dirs2.nrrd", "3 vectors"}});
  c.push_back({"dirsopen.nrrd",
               bytes(nrrd(kGood + "space directions: (1,0,0 (0,1,0) (0,0,1)\n")),
               {"dirsopen.nrrd", "space directions"}});
  c.push_back({"noblank.nrrd", bytes("NRRD0004\n" + kGood), {"noblank.nrrd", "blank line"}});
  c.push_back({"badline.nrrd",
               bytes(nrrd(kGood + "this is not a field\n")),
               {"badline.nrrd", "field: value"}});
  c.push_back({"nodata.nhdr",
               bytes(nrrd(kGood + "data file: missing.raw\n", "")),
               {"missing.raw", "no such file"}});
  c.push_back(
      {"list.nhdr", bytes(nrrd(kGood + "data file: LIST\n", "")), {"list.nhdr", "several files"}});
  c.push_back({"byteskip.nrrd",
               bytes(nrrd(kGood + "byte skip: -7\n")),
               {"byteskip.nrrd", "byte skip = -7"}});
  c.push_back({"gzcorrupt.nrrd",
               bytes(nrrd("type: uint8\ndimension: 3\nsizes: 2 3 4\nencoding: gzip\n",
                          "\x1f\x8b garbage that is not deflate")),
               {"gzcorrupt.nrrd", "gzip"}});
  c.push_back({"gzshort.nrrd",
               [](const std::string& p) {
                 test::gzipFile(p + ".gz", std::string(10, '\1'));
                 test::writeBytes(p,
                                  nrrd("type: uint8\ndimension: 3\nsizes: 2 3 4\nencoding: gzip\n",
                                       test::readBytes(p + ".gz")));
               },
               {"gzshort.nrrd", "ends after 10 of 24"}});
  c.push_back({"gzbomb.nrrd",
               bytes(nrrd("type: uint8\ndimension: 3\nsizes: 1000 1000 1000\nencoding: gzip\n",
                          std::string(100, '\1'))),
               {"gzbomb.nrrd", "can hold"}});
  c.push_back(
      {"header.nrrd", bytes("NRRD0004\n" + std::string(2 << 20, '#')), {"header.nrrd", "1 MB"}});
  // NIfTI-1
  c.push_back({"tiny.nii", bytes("abc"), {"tiny.nii", "shorter than a NIfTI-1 header"}});
  c.push_back({"sizeof.nii",
               nifti([](NiftiHeader& h) { h.sizeofHdr = 540; }),
               {"sizeof.nii", "sizeof_hdr"}});
  c.push_back(
      {"magic.nii", nifti([](NiftiHeader& h) { h.magic[1] = 'x'; }), {"magic.nii", "magic"}});
  c.push_back(
      {"dim0.nii", nifti([](NiftiHeader& h) { h.dim[0] = 9; }), {"dim0.nii", "dim[0] = 9"}});
  c.push_back({"negdim.nii",
               nifti([](NiftiHeader& h) { h.dim[3] = -4; }),
               {"negdim.nii", "dim[3] = -4, must be > 0"}});
  c.push_back(
      {"zerodim.nii", nifti([](NiftiHeader& h) { h.dim[1] = 0; }), {"zerodim.nii", "dim[1] = 0"}});
  c.push_back({"datatype.nii",
               nifti([](NiftiHeader& h) { h.datatype = 32; }),
               {"datatype.nii", "datatype = 32"}});
  c.push_back(
      {"bitpix.nii", nifti([](NiftiHeader& h) { h.bitpix = 16; }), {"bitpix.nii", "bitpix = 16"}});
  c.push_back({"pixdim.nii",
               nifti([](NiftiHeader& h) { h.pixdim[2] = 0; }),
               {"pixdim.nii", "pixdim[2] = 0"}});
  c.push_back({"pixdimnan.nii",
               nifti([](NiftiHeader& h) { h.pixdim[1] = std::nanf(""); }),
               {"pixdimnan.nii", "pixdim[1]"}});
  c.push_back({"voxoffset.nii",
               nifti([](NiftiHeader& h) { h.voxOffset = 100; }),
               {"voxoffset.nii", "vox_offset = 100"}});
  c.push_back({"voxoffsetnan.nii",
               nifti([](NiftiHeader& h) { h.voxOffset = std::nanf(""); }),
               {"voxoffsetnan.nii", "vox_offset"}});
  c.push_back({"voxbeyond.nii",
               nifti([](NiftiHeader& h) { h.voxOffset = 1e9f; }),
               {"voxbeyond.nii", "holds only"}});
  c.push_back({"short.nii", nifti([](NiftiHeader&) {}, 10), {"short.nii", "holds only"}});
  c.push_back({"huge.nii",
               nifti([](NiftiHeader& h) {
                 h.dim[1] = h.dim[2] = h.dim[3] = 32767;
                 h.datatype = 64;
                 h.bitpix = 64;
               }),
               {"huge.nii", "holds only"}});
  c.push_back(
      {"short.nii.gz", nifti([](NiftiHeader&) {}, 10, true), {"short.nii.gz", "gzip data ends"}});
  c.push_back({"bomb.nii.gz",
               nifti([](NiftiHeader& h) { h.dim[1] = h.dim[2] = h.dim[3] = 30000; }, 24, true),
               {"bomb.nii.gz", "can hold"}});
  c.push_back(
      {"trunc.nii.gz", truncated(nifti([](NiftiHeader&) {}, 4000, true), 30), {"trunc.nii.gz"}});
  c.push_back({"inter.nii",
               nifti([](NiftiHeader& h) {
                 h.sclSlope = 2;
                 h.sclInter = std::numeric_limits<float>::infinity();
               }),
               {"inter.nii", "scl_inter"}});
  c.push_back({"noimg.hdr",
               [](const std::string& p) {
                 NiftiHeader h;
                 std::memcpy(h.magic, "ni1", 4);
                 h.voxOffset = 0;
                 test::writeBytes(p, test::niftiHeaderBytes(h).substr(0, 348));
               },
               {"noimg.img", "no such file"}});
  // raw
  c.push_back(
      {"short.raw", bytes(std::string(10, '\0')), {"short.raw", "holds only 10"}, "4x4x4:uint8"});
  c.push_back({"offset.raw",
               bytes(std::string(10, '\0')),
               {"offset.raw", "holds only"},
               "2x2x2:float64le"});
  // generic
  c.push_back(
      {"unknown.xyz", bytes("hello"), {"unknown.xyz", "not a format Voxplore opens by itself"}});
  c.push_back({"missing.nrrd", nullptr, {"missing.nrrd", "no such file"}});
  c.push_back({"fake.h5", bytes("not hdf5 at all"), {"fake.h5", "HDF5"}});
  c.push_back({"fake.tif", bytes("II*\0garbage"), {"fake.tif"}});
  return c;
}

TEST(MalformedFiles, EachIsRefusedWithOneSentenceNamingFileAndField) {
  test::TempDir dir;
  const auto all = cases();
  EXPECT_GE(all.size(), 40u);
  for (const auto& m : all) {
    SCOPED_TRACE(m.name);
    const std::string path = dir.file(m.name);
    if (m.write) m.write(path);
    LoadOptions o;
    if (!m.raw.empty()) o.raw = parseRawDescriptor(m.raw);
    try {
      loadVolume(path, o);
      ADD_FAILURE() << m.name << " was accepted";
    } catch (const Error& e) {
      const std::string msg = e.what();
      for (const auto& part : m.mustContain)
        EXPECT_NE(msg.find(part), std::string::npos) << msg << " lacks " << part;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      EXPECT_LT(msg.size(), 300u) << msg;
    }
    // The header probe (dataset browser) accepts a header whose voxels are bad, or refuses
    // it with one sentence; nothing else escapes.
    try {
      probeVolume(path, o);
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

TEST(MalformedFiles, EveryTruncationOfAValidNiftiAndNrrdIsRefusedOrReadCompletely) {
  test::TempDir dir;
  NiftiHeader h;
  test::writeNifti(dir.file("good.nii"), h, std::string(24, '\3'));
  test::writeBytes(dir.file("good.nrrd"), nrrd(kGood));
  for (const std::string name : {"good.nii", "good.nrrd"}) {
    const std::string full = test::readBytes(dir.file(name));
    for (std::size_t keep = 0; keep < full.size(); ++keep) {
      const std::string path = dir.file(std::to_string(keep).append("-").append(name));
      test::writeBytes(path, full.substr(0, keep));
      EXPECT_THROW(loadVolume(path), Error) << name << " cut at " << keep;
      std::filesystem::remove(path);
    }
  }
}

TEST(MalformedFiles, ErrorMessagesStayOnePrintableLine) {
  // Found by fuzz_nrrd: a data file name of NUL bytes made the message empty when printed.
  EXPECT_STREQ(Error(std::string("a\0b\nc\x7f\td\xc3\xa9", 10)).what(),
               "a\\x00b\\x0ac\\x7f\\x09d\xc3\xa9");
  test::TempDir dir;
  test::writeBytes(dir.file("nul.nhdr"), nrrd(kGood + std::string("data file: \0\0x\n", 15), ""));
  test::expectErrorContaining([&] { loadVolume(dir.file("nul.nhdr")); },
                              {"nul.nhdr: data file \\x00\\x00x: no such file"});
}

TEST(MalformedFiles, GzipStreamsCutBeforeTheirEndOrFailingTheirCheckAreRefused) {
  test::TempDir dir;
  const std::string header =
      "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 3 4\nencoding: gzip\n\n";
  test::gzipFile(dir.file("z.gz"), std::string(24, '\7'));
  const std::string gz = test::readBytes(dir.file("z.gz"));
  test::writeBytes(dir.file("whole.nrrd"), header + gz);
  EXPECT_EQ(loadVolume(dir.file("whole.nrrd")).at(1, 2, 3), 7.0);
  // Without the 8-byte trailer (CRC and length) every voxel inflates, but the file is cut.
  test::writeBytes(dir.file("notrailer.nrrd"), header + gz.substr(0, gz.size() - 8));
  test::expectErrorContaining([&] { loadVolume(dir.file("notrailer.nrrd")); },
                              {"notrailer.nrrd", "truncated"});
  std::string badCrc = gz;
  badCrc[gz.size() - 8] = static_cast<char>(badCrc[gz.size() - 8] ^ 1);
  test::writeBytes(dir.file("crc.nrrd"), header + badCrc);
  test::expectErrorContaining([&] { loadVolume(dir.file("crc.nrrd")); }, {"crc.nrrd", "corrupt"});
  // Trailing data inside the stream is ignored, as trailing bytes of a raw payload are.
  test::gzipFile(dir.file("long.gz"), std::string(100, '\7'));
  test::writeBytes(dir.file("long.nrrd"), header + test::readBytes(dir.file("long.gz")));
  EXPECT_EQ(loadVolume(dir.file("long.nrrd")).at(1, 2, 3), 7.0);
}

TEST(MalformedFiles, GeometryBeyondFloatRangeAndConflictingFieldsAreRefused) {
  test::TempDir dir;
  test::writeBytes(dir.file("huge.nrrd"), nrrd(kGood + "spacings: 1e300 1 1\n"));
  test::expectErrorContaining([&] { loadVolume(dir.file("huge.nrrd")); },
                              {"huge.nrrd", "world box along x", "1e30"});
  test::expectErrorContaining([&] { probeVolume(dir.file("huge.nrrd")); },
                              {"huge.nrrd", "world box"});
  test::writeBytes(dir.file("both.nrrd"),
                   nrrd(kGood + "spacings: 1 1 1\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n"));
  test::expectErrorContaining([&] { loadVolume(dir.file("both.nrrd")); },
                              {"both.nrrd", "space directions and spacings"});
  test::writeBytes(dir.file("endian.nrrd"), nrrd(kGood + "endian: middle\n"));
  test::expectErrorContaining([&] { loadVolume(dir.file("endian.nrrd")); },
                              {"endian.nrrd", "endian = 'middle'"});
  // spacings of nan beside space directions are what teem writes: fine.
  test::writeBytes(
      dir.file("nan.nrrd"),
      nrrd(kGood + "spacings: nan nan NaN\nspace directions: (2,0,0) (0,1,0) (0,0,1)\n"));
  EXPECT_EQ(loadVolume(dir.file("nan.nrrd")).spacing(), glm::dvec3(2, 1, 1));
  // A non-finite sform falls back to the qform (NIfTI-1 method 2), then to pixdim, with a note.
  NiftiHeader h;
  h.sformCode = 1;
  h.srow[1][3] = std::nanf("");
  test::writeNifti(dir.file("sform.nii"), h, std::string(24, '\3'));
  const Volume v = loadVolume(dir.file("sform.nii"));
  EXPECT_EQ(v.origin(), glm::dvec3(0));
  ASSERT_FALSE(v.notes().empty());
  EXPECT_NE(v.notes().back().find("sform has a non-finite entry and is ignored"),
            std::string::npos);
  LoadOptions o;
  o.origin = glm::dvec3(0, -1e31, 0);
  test::writeBytes(dir.file("ok.nrrd"), nrrd(kGood));
  test::expectErrorContaining([&] { loadVolume(dir.file("ok.nrrd"), o); },
                              {"ok.nrrd", "world box along y"});
}

}  // namespace
}  // namespace voxplore
