// OME-TIFF: multi-page TIFFs written here through OpenImageIO with OME-XML in the first page's
// ImageDescription; physical sizes give the spacing, channels are picked by DimensionOrder or
// from interleaved samples, and malformed OME-XML is refused in one sentence.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/ome_xml.h"
#include "io/spatial_unit.h"
#include "io/volume_io.h"
#include "session/session.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::errorOf;

/// OME-XML for a w x h image of `sizeZ` slices and `sizeC` channels.
std::string omeXml(const std::string& order, int sizeZ, int sizeC, const std::string& extra = "",
                   const std::string& channels = "") {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<OME "
         "xmlns=\"http://www.openmicroscopy.org/Schemas/OME/2016-06\"><Image ID=\"Image:0\">"
         "<Pixels ID=\"Pixels:0\" DimensionOrder=\"" +
         order + "\" Type=\"uint16\" SizeX=\"4\" SizeY=\"3\" SizeZ=\"" + std::to_string(sizeZ) +
         "\" SizeC=\"" + std::to_string(sizeC) + "\" SizeT=\"1\" " + extra + ">" + channels +
         "</Pixels></Image></OME>";
}

/// Writes pages of 4 x 3 x `samples` uint16 pixels; page p's pixels are 1000 p + sample 100 + i.
void writeOme(const std::string& path, int pages, const std::string& xml, int samples = 1) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  for (int p = 0; p < pages; ++p) {
    OIIO::ImageSpec spec(4, 3, samples, OIIO::TypeDesc::UINT16);
    if (p == 0 && !xml.empty()) spec.attribute("ImageDescription", xml);
    std::vector<std::uint16_t> px;
    for (int i = 0; i < 12; ++i)
      for (int s = 0; s < samples; ++s) px.push_back(std::uint16_t(1000 * p + 100 * s + i));
    const auto mode = p == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendSubimage;
    ASSERT_TRUE(out->open(path, spec, mode)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT16, px.data())) << out->geterror();
  }
  ASSERT_TRUE(out->close());
}

TEST(OmeTiff, PhysicalSizesGiveTheSpacingInMicrometres) {
  test::TempDir dir;
  const std::string path = dir.file("cells.ome.tif");
  writeOme(path, 5,
           omeXml("XYZCT", 5, 1,
                  "PhysicalSizeX=\"0.325\" PhysicalSizeY=\"0.325\" PhysicalSizeZ=\"2\" "
                  "PhysicalSizeZUnit=\"mm\""));
  const Volume v = loadVolume(path);
  EXPECT_EQ(v.dims(), (Dims{4, 3, 5}));
  EXPECT_EQ(v.spacing(), glm::dvec3(0.325, 0.325, 2000.0));
  EXPECT_EQ(v.at(1, 0, 4), 4001.0);
  const VolumeHeader h = probeVolume(path);
  EXPECT_EQ(h.format, "OME-TIFF");
  EXPECT_EQ(h.spacing, v.spacing());
  EXPECT_TRUE(h.channels.empty());
  for (const std::string& n : v.notes()) EXPECT_EQ(n.find("spacing"), std::string::npos) << n;
  // The scale bar's unit: micrometres where the file gives physical sizes, none where not.
  EXPECT_EQ(spatialUnit(path), "\u00b5m");
  writeOme(dir.file("plain.ome.tif"), 5, omeXml("XYZCT", 5, 1));
  EXPECT_EQ(spatialUnit(dir.file("plain.ome.tif")), "");
}

TEST(OmeTiff, AChannelIsPickedByTheDimensionOrder) {
  test::TempDir dir;
  const std::string channels =
      "<Channel ID=\"Channel:0:0\" Name=\"DAPI\"/>"
      "<Channel ID=\"Channel:0:1\" Name=\"GFP\"/>";
  // XYCZT: pages c0z0, c1z0, c0z1, c1z1, ...; XYZCT: c0z0, c0z1, c0z2, c1z0, ...
  for (const std::string order : {"XYCZT", "XYZCT"}) {
    const std::string path = dir.file(order + ".tif");
    writeOme(path, 6, omeXml(order, 3, 2, "", channels));
    LoadOptions o;
    o.channel = 1;
    const Volume v = loadVolume(path, o);
    ASSERT_EQ(v.dims(), (Dims{4, 3, 3})) << order;
    for (int z = 0; z < 3; ++z) {
      const int page = order == "XYCZT" ? 1 + 2 * z : 3 + z;
      EXPECT_EQ(v.at(0, 0, z), 1000.0 * page) << order << " z " << z;
    }
    EXPECT_EQ(v.notes().front(), "channel 1 of 2 read (GFP)");
    const VolumeHeader h = probeVolume(path, o);
    EXPECT_EQ(h.channels, (std::vector<std::string>{"DAPI", "GFP"}));
    EXPECT_EQ(h.channel, 1u);
    // Channel 0 by default.
    EXPECT_EQ(loadVolume(path).at(0, 0, 1), order == "XYCZT" ? 2000.0 : 1000.0);
    o.channel = 2;
    EXPECT_EQ(errorOf([&] { loadVolume(path, o); }),
              order + ".tif: channel 2 does not exist (the stack has 2 channels, 0 to 1)");
  }
}

TEST(OmeTiff, InterleavedSamplesAreChannelsToo) {
  test::TempDir dir;
  const std::string path = dir.file("rgb.tif");
  writeOme(path, 2, "", 3);
  EXPECT_EQ(errorOf([&] { loadVolume(path); }),
            "rgb.tif page 1: 3 channels; choose one with --channel (0 to 2)");
  LoadOptions o;
  o.channel = 2;
  const Volume v = loadVolume(path, o);
  EXPECT_EQ(v.at(1, 0, 1), 1000.0 + 200 + 1);
  const std::string ome = dir.file("rgb.ome.tif");
  writeOme(ome, 2, omeXml("XYCZT", 2, 3), 3);
  EXPECT_EQ(loadVolume(ome).at(1, 0, 1), 1001.0);  // channel 0
  EXPECT_EQ(probeVolume(ome).channels.size(), 3u);
}

TEST(OmeTiff, MalformedOmeXmlIsRefusedInOneSentence) {
  test::TempDir dir;
  const std::string path = dir.file("bad.tif");
  const std::pair<std::string, std::string> cases[] = {
      {omeXml("XYQZT", 2, 1), "bad.tif: OME-XML Pixels DimensionOrder = 'XYQZT' is not one of"},
      {omeXml("XYZCT", 0, 1), "bad.tif: OME-XML Pixels SizeZ = '0', must be a positive integer"},
      {omeXml("XYZCT", 2, 1, "PhysicalSizeX=\"-1\""),
       "bad.tif: OME-XML Pixels PhysicalSizeX = '-1', must be a finite number > 0"},
      {omeXml("XYZCT", 2, 1, "PhysicalSizeX=\"1\" PhysicalSizeXUnit=\"furlong\""),
       "bad.tif: OME-XML Pixels PhysicalSizeXUnit = 'furlong' is not a length unit"},
      {omeXml("XYZCT", 2, 3),
       "bad.tif: the OME-XML declares 6 planes (SizeZ 2, SizeC 3, SizeT "
       "1), but the file has 2 pages"},
      {"<OME><Image><Pixels SizeX=\"4\"", "bad.tif: the OME-XML is not well-formed at line 1"},
      {"<OME><Image/></OME>", "bad.tif: the OME-XML has no Image with a Pixels element"},
      {"<OME><Image><Pixels SizeY=\"3\"/></Image></OME>",
       "bad.tif: the OME-XML Pixels element has no SizeX"}};
  for (const auto& [xml, sentence] : cases) {
    writeOme(path, 2, xml);
    test::expectErrorContaining([&] { loadVolume(path); }, {sentence});
  }
}

TEST(OmeTiff, PagesFollowTheDimensionOrder) {
  OmePixels p;
  p.sizeZ = 3;
  p.sizeC = 2;
  p.sizeT = 4;
  p.dimensionOrder = "XYZCT";
  EXPECT_EQ(p.page(2, 1, 3), 2u + 3 * (1 + 2 * 3));
  p.dimensionOrder = "XYCZT";
  EXPECT_EQ(p.page(2, 1, 3), 1u + 2 * (2 + 3 * 3));
  p.dimensionOrder = "XYTCZ";
  EXPECT_EQ(p.page(2, 1, 3), 3u + 4 * (1 + 2 * 2));
}

TEST(OmeTiff, TheChannelIsKeptInTheSession) {
  Session s;
  s.volume.path = "cells.ome.tif";
  EXPECT_FALSE(toJson(s)["volume"].contains("channel"));
  s.volume.channel = 1;
  nlohmann::json j = toJson(s);
  EXPECT_EQ(j["volume"]["channel"], 1);
  EXPECT_EQ(sessionFromJson(j, "s.voxplore").volume.channel, std::optional<std::size_t>(1));
  EXPECT_EQ(sessionFromJson(j, "s.voxplore").volume.loadOptions().channel,
            std::optional<std::size_t>(1));
  j["volume"]["channel"] = 1.5;
  EXPECT_EQ(errorOf([&] { sessionFromJson(j, "s.voxplore"); }),
            "s.voxplore: volume.channel must be a whole number from 0 to 4095");
}

}  // namespace
}  // namespace voxplore
