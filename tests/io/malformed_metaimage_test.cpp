// Malformed MetaImage files, field by field: each is refused with one sentence naming the file
// and the field, never a crash and never an allocation beyond what the files can hold.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "core/error.h"
#include "io/volume_io.h"
#include "metaimage_writer.h"
#include "test_util.h"

namespace voxplore {
namespace {

struct Case {
  std::string name;  // the header's file name
  std::string bytes;
  std::vector<std::string> mustContain;
  std::function<void(const test::TempDir&)> setup = nullptr;  // data files beside it
};

/// A 2 x 3 x 4 header: NDims, DimSize and ElementType as given, `extra` lines before the
/// ElementDataFile line, then the payload.
std::string mha(const std::string& extra, const std::string& dims = "2 3 4",
                const std::string& type = "MET_UCHAR", const std::string& data = "LOCAL",
                const std::string& payload = std::string(24, '\1'),
                const std::string& ndims = "3") {
  std::string s = "ObjectType = Image\nNDims = ";
  s.append(ndims).append("\nDimSize = ").append(dims).append("\n").append(extra);
  s.append("ElementType = ").append(type).append("\nElementDataFile = ").append(data);
  s.append("\n").append(payload);
  return s;
}

std::function<void(const test::TempDir&)> files(
    std::vector<std::pair<std::string, std::string>> f) {
  return [f](const test::TempDir& dir) {
    for (const auto& [name, bytes] : f) test::writeBytes(dir.file(name), bytes);
  };
}

std::vector<Case> headerCases() {
  std::vector<Case> c;
  c.push_back({"empty.mha", "", {"empty.mha", "not a MetaImage header"}});
  c.push_back(
      {"binary.mha", std::string("\x89PNG\r\n\x1a\n", 8), {"binary.mha", "not a MetaImage"}});
  c.push_back({"nodata.mha",
               "NDims = 3\nDimSize = 2 3 4\nElementType = MET_UCHAR\n",
               {"nodata.mha", "'ElementDataFile' is missing"}});
  c.push_back({"badline.mha", mha("this is not a field\n"), {"badline.mha", "'Key = Value'"}});
  c.push_back({"nokey.mha", mha(" = 3\n"), {"nokey.mha", "has no key"}});
  c.push_back({"case.mha", mha("elementspacing = 1 1 1\n"), {"case.mha", "'ElementSpacing'"}});
  c.push_back({"twice.mha", mha("DimSize = 2 3 4\n"), {"twice.mha", "DimSize is given twice"}});
  c.push_back({"object.mha",
               "ObjectType = Mesh\nNDims = 3\nDimSize = 2 3 4\nElementType = MET_UCHAR\n"
               "ElementDataFile = LOCAL\n",
               {"object.mha", "ObjectType = 'Mesh'"}});
  c.push_back({"header.mha",
               "NDims = 3\nComment = " + std::string(2 << 20, 'x') + "\n",
               {"header.mha", "1 MB"}});
  // NDims and DimSize
  c.push_back({"nondims.mha",
               "DimSize = 2 3 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
               {"nondims.mha", "'NDims' is missing"}});
  for (const char* n : {"1", "5", "0", "-3"})
    c.push_back({std::string("ndims") + n + ".mha",
                 mha("", "2 3 4", "MET_UCHAR", "LOCAL", std::string(24, '\1'), n),
                 {"ndims", std::string("NDims = ") + n}});
  c.push_back({"ndimstext.mha",
               mha("", "2 3 4", "MET_UCHAR", "LOCAL", std::string(24, '\1'), "three"),
               {"ndimstext.mha", "NDims = 'three' is not an integer"}});
  c.push_back({"nodimsize.mha",
               "NDims = 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n",
               {"nodimsize.mha", "'DimSize' is missing"}});
  c.push_back({"dims2.mha", mha("", "2 3"), {"dims2.mha: DimSize has 2 values, NDims says 3"}});
  c.push_back({"dims4.mha", mha("", "2 3 4 5"), {"dims4.mha: DimSize has 4 values, NDims says 3"}});
  c.push_back({"dimzero.mha", mha("", "0 3 4"), {"dimzero.mha", "DimSize[0] = 0, must be > 0"}});
  c.push_back({"dimneg.mha", mha("", "2 -3 4"), {"dimneg.mha", "DimSize[1] = -3, must be > 0"}});
  c.push_back({"dimtext.mha", mha("", "2 3 x"), {"dimtext.mha", "DimSize[2] = 'x'"}});
  c.push_back({"dimhuge.mha",
               mha("", "99999999999999999999 3 4"),
               {"dimhuge.mha", "DimSize[0]", "not an integer in range"}});
  c.push_back({"overflow.mha",
               mha("", "4000000000 4000000000 4000000000", "MET_DOUBLE"),
               {"overflow.mha", "overflow"}});
  c.push_back({"frames.mha",
               mha("", "2 3 4 2", "MET_UCHAR", "LOCAL", std::string(48, '\1'), "4"),
               {"frames.mha", "DimSize[3] = 2", "one 3D volume"}});
  // ElementType and channels
  c.push_back({"notype.mha",
               "NDims = 3\nDimSize = 2 3 4\nElementDataFile = LOCAL\n",
               {"notype.mha", "'ElementType' is missing"}});
  c.push_back(
      {"type.mha", mha("", "2 3 4", "MET_COMPLEX"), {"type.mha", "ElementType = 'MET_COMPLEX'"}});
  c.push_back({"array.mha", mha("", "2 3 4", "MET_FLOAT_ARRAY"), {"array.mha", "array type"}});
  c.push_back({"ascii.mha", mha("", "2 3 4", "MET_ASCII_CHAR"), {"ascii.mha", "MET_ASCII_CHAR"}});
  c.push_back({"channels.mha",
               mha("ElementNumberOfChannels = 3\n"),
               {"channels.mha", "ElementNumberOfChannels = 3", "1 channel"}});
  c.push_back({"channels0.mha",
               mha("ElementNumberOfChannels = 0\n"),
               {"channels0.mha", "ElementNumberOfChannels = 0"}});
  return c;
}

std::vector<Case> geometryCases() {
  std::vector<Case> c;
  c.push_back({"spacing2.mha",
               mha("ElementSpacing = 1 1\n"),
               {"spacing2.mha: ElementSpacing has 2 values, NDims says 3"}});
  c.push_back({"spacing0.mha",
               mha("ElementSpacing = 1 0 1\n"),
               {"spacing0.mha", "ElementSpacing[1] = 0, must be > 0"}});
  c.push_back({"spacingneg.mha",
               mha("ElementSpacing = -1 1 1\n"),
               {"spacingneg.mha", "ElementSpacing[0] = -1"}});
  c.push_back({"spacingnan.mha",
               mha("ElementSpacing = nan 1 1\n"),
               {"spacingnan.mha", "ElementSpacing[0] = 'nan' is not a finite number"}});
  c.push_back({"spacinginf.mha",
               mha("ElementSpacing = 1 1 1e309\n"),
               {"spacinginf.mha", "ElementSpacing[2]"}});
  c.push_back({"size.mha", mha("ElementSize = 1 1 -1\n"), {"size.mha", "ElementSize[2] = -1"}});
  c.push_back({"offset.mha", mha("Offset = inf 0 0\n"), {"offset.mha", "Offset[0] = 'inf'"}});
  c.push_back({"origin.mha", mha("Origin = 1 2\n"), {"origin.mha", "Origin has 2 values"}});
  c.push_back({"position.mha",
               mha("Offset = 1 2 3\nPosition = 1 2 4\n"),
               {"position.mha", "Offset and Position disagree"}});
  c.push_back({"far.mha", mha("Offset = 1e31 0 0\n"), {"far.mha", "world box along x", "1e30"}});
  c.push_back({"matrix4.mha",
               mha("TransformMatrix = 1 0 0 1\n"),
               {"matrix4.mha", "TransformMatrix has 4 values, NDims = 3 needs 9"}});
  c.push_back({"singular.mha",
               mha("TransformMatrix = 1 0 0 1 0 0 0 0 1\n"),
               {"singular.mha", "TransformMatrix is singular"}});
  c.push_back({"matrixnan.mha",
               mha("Rotation = 1 0 0 0 nan 0 0 0 1\n"),
               {"matrixnan.mha", "Rotation[4] = 'nan'"}});
  c.push_back({"orient.mha",
               mha("TransformMatrix = 1 0 0 0 1 0 0 0 1\nOrientation = 0 1 0 1 0 0 0 0 1\n"),
               {"orient.mha", "TransformMatrix and Orientation disagree"}});
  return c;
}

std::vector<Case> dataCases() {
  std::vector<Case> c;
  c.push_back({"binary.mhd", mha("BinaryData = False\n"), {"binary.mhd", "BinaryData = False"}});
  c.push_back({"binmaybe.mha",
               mha("BinaryData = maybe\n"),
               {"binmaybe.mha", "BinaryData = 'maybe', must be True or False"}});
  c.push_back({"msb.mha",
               mha("BinaryDataByteOrderMSB = big\n"),
               {"msb.mha", "BinaryDataByteOrderMSB = 'big'"}});
  c.push_back({"msb2.mha",
               mha("BinaryDataByteOrderMSB = True\nElementByteOrderMSB = False\n"),
               {"msb2.mha", "BinaryDataByteOrderMSB and ElementByteOrderMSB disagree"}});
  c.push_back(
      {"compressed.mha", mha("CompressedData = yes\n"), {"compressed.mha", "CompressedData"}});
  c.push_back(
      {"corrupt.mha",
       mha("CompressedData = True\n", "2 3 4", "MET_UCHAR", "LOCAL", "not a zlib stream at all"),
       {"corrupt.mha", "corrupt"}});
  c.push_back({"zshort.mha",
               mha("CompressedData = True\n", "2 3 4", "MET_UCHAR", "LOCAL",
                   test::zlibBytes(std::string(10, '\1'))),
               {"zshort.mha", "ends after 10 of 24"}});
  c.push_back({"zsize.mha",
               mha("CompressedData = True\nCompressedDataSize = 100000\n"),
               {"zsize.mha", "CompressedDataSize = 100000 but zsize.mha holds only"}});
  c.push_back({"zsizeneg.mha",
               mha("CompressedData = True\nCompressedDataSize = -5\n"),
               {"zsizeneg.mha", "CompressedDataSize = -5"}});
  c.push_back({"zsmall.mha",
               mha("CompressedData = True\nCompressedDataSize = 0001\n", "200 300 400"),
               {"zsmall.mha", "more than CompressedDataSize = 1 can hold"}});
  c.push_back({"bomb.mha",
               mha("CompressedData = True\n", "1000 1000 1000", "MET_UCHAR", "LOCAL",
                   std::string(100, '\1')),
               {"bomb.mha", "can hold"}});
  c.push_back({"headersize.mha", mha("HeaderSize = -2\n"), {"headersize.mha", "HeaderSize = -2"}});
  c.push_back({"hsz.mha",
               mha("HeaderSize = -1\nCompressedData = True\n"),
               {"hsz.mha", "HeaderSize = -1", "uncompressed"}});
  c.push_back({"hsbeyond.mha", mha("HeaderSize = 100000\n"), {"hsbeyond.mha", "holds only"}});
  c.push_back({"hsend.mhd",
               mha("HeaderSize = -1\n", "2 3 4", "MET_UCHAR", "end.raw", ""),
               {"hsend.mhd: HeaderSize = -1 but end.raw holds only 5 of the 24 voxel bytes"},
               files({{"end.raw", "12345"}})});
  c.push_back({"short.mha",
               mha("", "2 3 4", "MET_USHORT", "LOCAL", std::string(47, '\1')),
               {"short.mha", "holds only"}});
  c.push_back({"short.mhd",
               mha("", "2 3 4", "MET_FLOAT", "v.raw", ""),
               {"short.mhd", "v.raw holds only 95 bytes"},
               files({{"v.raw", std::string(95, '\0')}})});
  c.push_back({"missing.mhd",
               mha("", "2 3 4", "MET_UCHAR", "missing.raw", ""),
               {"missing.mhd: data file missing.raw: no such file"}});
  c.push_back(
      {"folder.mhd",
       mha("", "2 3 4", "MET_UCHAR", "sub", ""),
       {"folder.mhd: data file sub is not a regular file"},
       [](const test::TempDir& d) { std::filesystem::create_directories(d.path() / "sub"); }});
  c.push_back({"nul.mhd",
               mha("", "2 3 4", "MET_UCHAR", std::string("a\0b", 3), ""),
               {"nul.mhd: data file a\\x00b: no such file"}});
  c.push_back({"emptyfile.mhd", mha("", "2 3 4", "MET_UCHAR", "", ""), {"emptyfile.mhd", "empty"}});
  c.push_back({"gzbad.mhd",
               mha("", "2 3 4", "MET_UCHAR", "g.raw", ""),
               {"gzbad.mhd", "corrupt"},
               files({{"g.raw.gz", "\x1f\x8b not really gzip"}})});
  return c;
}

std::vector<Case> sliceCases() {
  std::vector<Case> c;
  const auto slices = files({{"s1.raw", std::string(6, '\1')}, {"s2.raw", std::string(6, '\1')}});
  c.push_back({"list.mhd",
               mha("", "2 3 4", "MET_UCHAR", "LIST", "s1.raw\ns2.raw\n"),
               {"list.mhd: ElementDataFile = LIST names 2 files, DimSize needs 4"},
               slices});
  c.push_back({"listdim.mhd",
               mha("", "2 3 4", "MET_UCHAR", "LIST xD", "s1.raw\n"),
               {"listdim.mhd", "'xD' is not a number of dimensions"}});
  c.push_back({"listwords.mhd",
               mha("", "2 3 4", "MET_UCHAR", "LIST 2D 3", "s1.raw\n"),
               {"listwords.mhd", "is not LIST [ND]"}});
  c.push_back({"listmissing.mhd",
               mha("", "2 3 4", "MET_UCHAR", "LIST", "s1.raw\ns2.raw\ns3.raw\ns4.raw\n"),
               {"listmissing.mhd: data file s3.raw: no such file"},
               slices});
  c.push_back({"listshort.mhd",
               mha("", "2 3 2", "MET_USHORT", "LIST", "s1.raw\ns2.raw\n"),
               {"listshort.mhd", "s1.raw holds only 6 bytes"},
               slices});
  c.push_back({"listlong.mhd",
               mha("", "2 3 1", "MET_UCHAR", "LIST", std::string(5000, 'n') + "\n"),
               {"listlong.mhd", "longer than 4096"}});
  c.push_back({"conv.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%s.raw", ""),
               {"conv.mhd", "pattern 's%s.raw' must hold one %d"}});
  c.push_back({"conv2.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%d_%d.raw", ""),
               {"conv2.mhd", "must hold one %d"}});
  c.push_back({"convwide.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%0999999d.raw", ""),
               {"convwide.mhd", "must hold one %d"}});
  c.push_back({"convend.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%", ""),
               {"convend.mhd", "must hold one %d"}});
  c.push_back({"step.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%d.raw 1 3 0", ""),
               {"step.mhd", "step = 0, must be > 0"}});
  c.push_back({"few.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%d.raw 1 2 1", ""),
               {"few.mhd: ElementDataFile pattern names 2 files (1 to 2 step 1), DimSize says 4"}});
  c.push_back({"down.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%d.raw 5 1 1", ""),
               {"down.mhd", "runs from 5 down to 1"}});
  c.push_back({"range.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%d.raw 1 99999999999", ""),
               {"range.mhd", "99999999999 is out of range"}});
  c.push_back({"patmissing.mhd",
               mha("", "2 3 4", "MET_UCHAR", "s%d.raw", ""),
               {"patmissing.mhd: data file s3.raw: no such file"},
               slices});
  return c;
}

TEST(MalformedMetaImage, EachFieldIsRefusedWithOneSentenceNamingFileAndField) {
  std::vector<Case> all;
  for (auto part : {headerCases(), geometryCases(), dataCases(), sliceCases()})
    all.insert(all.end(), part.begin(), part.end());
  EXPECT_GE(all.size(), 70u);
  for (const Case& m : all) {
    SCOPED_TRACE(m.name);
    test::TempDir dir;
    if (m.setup) m.setup(dir);
    const std::string path = dir.file(m.name);
    test::writeBytes(path, m.bytes);
    try {
      loadVolume(path);
      ADD_FAILURE() << m.name << " was accepted";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(m.name + ": ", 0), 0u) << msg;
      for (const auto& part : m.mustContain)
        EXPECT_NE(msg.find(part), std::string::npos) << msg << " lacks " << part;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      EXPECT_LT(msg.size(), 300u) << msg;
    }
    // The probe refuses the header's faults with one sentence too, or accepts a header whose
    // voxels are bad.
    try {
      probeVolume(path);
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

TEST(MalformedMetaImage, EveryTruncationOfAValidMhaIsRefused) {
  test::TempDir dir;
  const std::string full =
      mha("ElementSpacing = 1 2 3\nOffset = 4 5 6\n"
          "TransformMatrix = 1 0 0 0 1 0 0 0 1\nBinaryData = True\n"
          "BinaryDataByteOrderMSB = False\nCompressedData = False\n");
  test::writeBytes(dir.file("good.mha"), full);
  EXPECT_EQ(loadVolume(dir.file("good.mha")).dims(), (Dims{2, 3, 4}));
  for (std::size_t keep = 0; keep < full.size(); ++keep) {
    const std::string path = dir.file(std::to_string(keep).append("-good.mha"));
    test::writeBytes(path, full.substr(0, keep));
    EXPECT_THROW(loadVolume(path), Error) << "cut at " << keep;
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace voxplore
