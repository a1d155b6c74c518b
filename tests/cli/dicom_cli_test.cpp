// DICOM on the command line: `info` lists a folder's series (text and JSON) and describes one
// with --series; `render --series` by index keeps the series' UID in the session, which renders
// the same image; the patient's name reaches neither the session nor the image's metadata.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/run_cli.h"
#include "dicom_writer.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::run;

/// Two series in one folder: a CT (series 2) and an MR (series 1, listed first).
void writeTwoSeries(const std::string& dir) {
  test::DicomSpec ct;
  ct.isSigned = false;
  ct.bitsStored = 12;
  ct.intercept = -1024.0;
  ct.slope = 1.0;
  ct.seriesNumber = 2;
  ct.seriesDescription = "soft tissue";
  test::writeDicomSeries(dir, ct, 4, 1.0, {0, 0, 0}, 0, "CT");
  test::DicomSpec mr;
  mr.seriesUid = "1.2.826.0.1.3680043.2.1125.1.2";
  mr.seriesNumber = 1;
  mr.modality = "MR";
  mr.seriesDescription = "T1 sagittal";
  mr.orientation = std::array<double, 6>{0, 1, 0, 0, 0, -1};
  test::writeDicomSeries(dir, mr, 6, 2.0, {0, 0, 0}, 5, "MR");
}

TEST(DicomCli, InfoListsTheSeriesAndDescribesTheOneChosen) {
  test::TempDir dir;
  writeTwoSeries(dir.path().string());
  const std::string d = dir.path().string();
  auto r = run({"info", d});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* part : {"DICOM with 2 series", "Doe^Jane", "T1 sagittal", "soft tissue", "MR",
                           "6 in 6 files, 5 x 4", "orientation sagittal", "orientation axial"})
    EXPECT_NE(r.out.find(part), std::string::npos) << r.out << " lacks " << part;
  r = run({"info", d, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["series"].size(), 2u);
  EXPECT_EQ(j["series"][0]["modality"], "MR");
  EXPECT_EQ(j["series"][0]["orientation"], "sagittal");
  EXPECT_EQ(j["series"][1]["slices"], 4);
  r = run({"info", d, "--series", "1.2.826.0.1.3680043.2.1125.1.1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto one = nlohmann::json::parse(r.out);
  EXPECT_EQ(one["format"], "DICOM");
  EXPECT_EQ(one["dims"], nlohmann::json({5, 4, 4}));
  EXPECT_EQ(one["type"], "int16");
  EXPECT_EQ(one["min"], -1024.0);
  EXPECT_EQ(one["dicom"]["description"], "soft tissue");
  r = run({"info", d, "--series", "1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(DICOM)"), std::string::npos) << r.out;
  // Sagittal: the permuted axes are a rotation of the volume, labelled by the patient's sides.
  EXPECT_NE(r.out.find("axes      i→P  j→S  k→L  (LPS); rotated"), std::string::npos) << r.out;
  r = run({"info", d, "--series", "9"});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("not an index in [1, 2]"), std::string::npos) << r.err;
}

TEST(DicomCli, RenderBySeriesIndexKeepsTheUidInTheSessionAndNoPatientName) {
  test::TempDir dir;
  std::filesystem::create_directories(dir.file("exam"));
  writeTwoSeries(dir.file("exam"));
  const std::string session = dir.file("s.voxplore"), a = dir.file("a.png"), b = dir.file("b.png");
  auto r = run({"render", dir.file("exam"), "--series", "2", "--size", "24x24", "--save-session",
                session, "-o", a});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = test::readBytes(session);
  EXPECT_NE(text.find("\"series\": \"1.2.826.0.1.3680043.2.1125.1.1\""), std::string::npos) << text;
  EXPECT_EQ(text.find("Doe"), std::string::npos) << text;
  EXPECT_EQ(text.find("PID-0042"), std::string::npos) << text;
  const std::string png = test::readBytes(a);
  EXPECT_EQ(png.find("Doe"), std::string::npos);
  EXPECT_EQ(png.find("PID-0042"), std::string::npos);
  EXPECT_EQ(r.out.find("Doe") + r.err.find("Doe"), 2 * std::string::npos);
  r = run({"render", "--session", session, "-o", b});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run({"compare", a, b, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["max_abs"].get<double>(), 0.0);
  // Without --series, a folder of two series says how to choose.
  r = run({"render", dir.file("exam"), "-o", b});
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("holds 2 DICOM series; choose one with --series"), std::string::npos)
      << r.err;
}

TEST(DicomCli, ANameThatIsNotUtf8PrintsAndGoesIntoJson) {
  test::TempDir dir;
  test::DicomSpec s;
  s.patientName = "M\xfcller^Hans";  // Latin-1, as older scanners write it
  test::writeDicomSeries(dir.path().string(), s, 2, 1.0, {0, 0, 0});
  auto r = run({"info", dir.path().string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["dicom"]["patient"], "M?ller^Hans");
}

}  // namespace
}  // namespace voxplore
