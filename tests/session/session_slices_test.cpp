// Opaque slices in sessions (docs/session-format.md, `slices`): kept, round-tripped, absent from
// old sessions, refused in one sentence naming the key.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "session/session.h"
#include "test_util.h"

namespace voxplore {
namespace {

const char* kSession = R"({
  "format": "voxplore-session",
  "version": 1,
  "volume": { "path": "brain.nii.gz" },
  "transferFunction": { "opacity": [[0, 0.0], [100, 0.4]] },
  "camera": { "eye": [0, -300, 0], "center": [0, 0, 0], "up": [0, 0, 1] }
})";

TEST(SessionSlices, AreKeptRoundTrippedAndAnOldSessionHasNone) {
  test::TempDir dir;
  const Session old = sessionFromJson(nlohmann::json::parse(kSession), "old");
  EXPECT_FALSE(old.frame.slices.active());
  EXPECT_FALSE(toJson(old).contains("slices"));  // none, no key: old files stay as they were
  auto j = nlohmann::json::parse(kSession);
  j["slices"] = nlohmann::json::parse(R"({"planes": [
      {"axis": "x", "index": 40, "color": "gray", "window": 100, "level": 50},
      {"axis": "z", "index": 12.5, "color": "tf"},
      {"axis": "y", "index": 3, "window": 2.5, "level": -1}]})");
  const Session s = sessionFromJson(j, "slices");
  EXPECT_TRUE(s.warnings.empty());
  const auto& p = s.frame.slices.planes;
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], (OpaqueSlice{0, 40.0, SliceColoring::Gray, 100.0, 50.0}));
  EXPECT_EQ(p[1].axis, 2);
  EXPECT_EQ(p[1].index, 12.5);
  EXPECT_EQ(p[1].coloring, SliceColoring::TransferFunction);
  EXPECT_EQ(p[2], (OpaqueSlice{1, 3.0, SliceColoring::Gray, 2.5, -1.0}));  // grey by default
  saveSession(s, dir.file("s.voxplore"));
  const Session back = loadSession(dir.file("s.voxplore"));
  EXPECT_EQ(back.frame.slices, s.frame.slices);
  EXPECT_EQ(back.frame, s.frame);
  EXPECT_EQ(toJson(back), toJson(s));
  // An empty list reads as none, and is not written.
  j["slices"] = {{"planes", nlohmann::json::array()}};
  const Session none = sessionFromJson(j, "empty");
  EXPECT_FALSE(none.frame.slices.active());
  EXPECT_FALSE(toJson(none).contains("slices"));
}

TEST(SessionSlices, BadSlicesAreRefusedInOneSentenceNamingTheKey) {
  auto refuse = [](const char* slices, std::initializer_list<std::string> parts) {
    auto j = nlohmann::json::parse(kSession);
    j["slices"] = nlohmann::json::parse(slices);
    test::expectErrorContaining([&] { sessionFromJson(j, "s.voxplore"); }, parts);
  };
  refuse("3", {"s.voxplore: 'slices' must be an object"});
  refuse(R"({"planes": 3})", {"s.voxplore: slices.planes must be a list of slice objects"});
  refuse(R"({"planes": [{"index": 3, "color": "tf"}]})",
         {"s.voxplore: slices.planes[0].axis must be \"x\", \"y\" or \"z\""});
  refuse(R"({"planes": [{"axis": "w", "index": 3, "color": "tf"}]})",
         {"slices.planes[0].axis must be"});
  refuse(R"({"planes": [{"axis": "x", "color": "tf"}]})", {"slices.planes[0].index is missing"});
  refuse(R"({"planes": [{"axis": "x", "index": "3", "color": "tf"}]})",
         {"slices.planes[0].index must be a number"});
  refuse(R"({"planes": [{"axis": "x", "index": 3, "color": "red"}]})",
         {"slices.planes[0].color = 'red', must be gray or tf"});
  refuse(R"({"planes": [{"axis": "x", "index": 3, "color": "tf"}, {"axis": "y", "index": 1}]})",
         {"slices.planes[1] is grey and needs a window and a level"});
  refuse(R"({"planes": [{"axis": "x", "index": 3, "window": 0, "level": 1}]})",
         {"slices.planes[0].window = 0, must be > 0"});
  refuse(R"({"planes": [{"axis": "x", "index": 1, "color": "tf"}, {"axis": "x", "index": 2,
         "color": "tf"}, {"axis": "x", "index": 3, "color": "tf"}, {"axis": "x", "index": 4,
         "color": "tf"}]})",
         {"slices.planes holds 4 slices, at most 3"});
}

TEST(SessionSlices, UnknownKeysOfASliceAreWarnings) {
  auto j = nlohmann::json::parse(kSession);
  j["slices"] = nlohmann::json::parse(
      R"({"planes": [{"axis": "x", "index": 3, "color": "tf", "thickness": 2}], "opacity": 1})");
  const Session s = sessionFromJson(j, "s");
  EXPECT_EQ(s.frame.slices.planes.size(), 1u);
  EXPECT_EQ(s.warnings.size(), 2u);
}

}  // namespace
}  // namespace voxplore
