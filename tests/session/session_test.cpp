#include "session/session.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "test_util.h"

namespace voxplore {
namespace {

// The example of docs/session-format.md.
const char* kExample = R"({
  "format": "voxplore-session",
  "version": 1,
  "volume": {
    "path": "brain.nii.gz",
    "raw": { "dims": [256, 256, 108], "type": "int16le", "spacing": [0.957, 0.957, 1.5] },
    "dataset": "/group/name"
  },
  "transferFunction": {
    "opacity": [[-1024, 0.0], [350, 0.4], [3033, 0.95]],
    "color":   [[-1024, [0, 0, 0]], [350, [1, 1, 0.9]]],
    "referenceLength": 0.957
  },
  "camera": {
    "projection": "perspective",
    "eye": [122, -613, 80], "center": [122, 122, 80], "up": [0, 0, 1],
    "fovY": 30
  },
  "lighting": { "mode": "phong", "ka": 0.2, "kd": 0.7, "ks": 0.3, "shininess": 16 },
  "render": {
    "width": 512, "height": 512,
    "renderer": "fast",
    "step": 0.5,
    "earlyTermination": 0.001953125,
    "background": [0, 0, 0, 0]
  }
})";

TEST(Session, ReadsTheSpecExample) {
  const Session s = sessionFromJson(nlohmann::json::parse(kExample), "example.voxplore");
  EXPECT_EQ(s.volume.path, "brain.nii.gz");
  ASSERT_TRUE(s.volume.raw.has_value());
  EXPECT_EQ(s.volume.raw->dims, (Dims{256, 256, 108}));
  EXPECT_EQ(s.volume.raw->type, FileType::Int16);
  EXPECT_EQ(s.volume.dataset, "/group/name");
  EXPECT_EQ(s.frame.tf.opacity.size(), 3u);
  EXPECT_EQ(s.frame.tf.referenceLength, 0.957);
  EXPECT_EQ(s.frame.camera.eye, glm::dvec3(122, -613, 80));
  EXPECT_EQ(s.frame.lighting.mode, LightingMode::Phong);
  EXPECT_EQ(s.renderer, RendererKind::Fast);
  EXPECT_EQ(s.frame.sampling.earlyTermination, 1.0 / 512);
  EXPECT_TRUE(s.warnings.empty());
}

TEST(Session, SaveThenLoadGivesTheSameSession) {
  test::TempDir dir;
  Session s = sessionFromJson(nlohmann::json::parse(kExample), "example");
  s.frame.lighting.headlight = false;
  s.frame.lighting.azimuth = 30;
  s.frame.lighting.elevation = -10;
  s.volume.origin = glm::dvec3(1, 2, 3);
  s.frame.camera.projection = Projection::Orthographic;
  s.frame.camera.height = 300;
  saveSession(s, dir.file("s.voxplore"));
  const Session back = loadSession(dir.file("s.voxplore"));
  EXPECT_EQ(toJson(back), toJson(s));
  EXPECT_EQ(back.resolvedVolumePath(dir.file("s.voxplore")), dir.file("brain.nii.gz"));
}

TEST(Session, ACropBoxAndClipPlanesAreKeptAndAnOldSessionHasNone) {
  test::TempDir dir;
  Session old = sessionFromJson(nlohmann::json::parse(kExample), "example");
  EXPECT_FALSE(old.frame.clip.active());
  EXPECT_FALSE(toJson(old).contains("clip"));  // an unclipped session writes no clip key
  auto j = nlohmann::json::parse(kExample);
  j["clip"] = {{"box", {{10, 20.5, -3}, {200, 180, 90}}},
               {"planes", {{0, 0, 1, 80}, {0.5, -0.5, 0, 1e-3}}}};
  const Session s = sessionFromJson(j, "clipped");
  EXPECT_TRUE(s.warnings.empty());
  ASSERT_TRUE(s.frame.clip.box.has_value());
  EXPECT_EQ(s.frame.clip.box->lo, glm::dvec3(10, 20.5, -3));
  EXPECT_EQ(s.frame.clip.box->hi, glm::dvec3(200, 180, 90));
  ASSERT_EQ(s.frame.clip.planes.size(), 2u);
  EXPECT_EQ(s.frame.clip.planes[1], glm::dvec4(0.5, -0.5, 0, 1e-3));
  saveSession(s, dir.file("c.voxplore"));
  const Session back = loadSession(dir.file("c.voxplore"));
  EXPECT_EQ(back.frame.clip, s.frame.clip);
  EXPECT_FALSE(back.frame.clip.capped);
  // Capped cuts, and a bad value for it.
  j["clip"]["capped"] = true;
  EXPECT_TRUE(sessionFromJson(j, "capped").frame.clip.capped);
  EXPECT_TRUE(toJson(sessionFromJson(j, "capped"))["clip"]["capped"].get<bool>());
  j["clip"]["capped"] = "yes";
  test::expectErrorContaining([&] { sessionFromJson(j, "s"); }, {"clip.capped"});
  j["clip"].erase("capped");
  // Planes alone, and a box alone.
  j["clip"].erase("box");
  EXPECT_FALSE(sessionFromJson(j, "planes").frame.clip.box.has_value());
  j["clip"] = {{"box", {{0, 0, 0}, {1, 1, 1}}}};
  EXPECT_TRUE(sessionFromJson(j, "box").frame.clip.planes.empty());
}

TEST(Session, DisabledClipPlanesAreKeptApartFromTheRenderedOnes) {
  test::TempDir dir;
  Session s = sessionFromJson(nlohmann::json::parse(kExample), "example");
  EXPECT_TRUE(s.disabledPlanes.empty());
  s.frame.clip.planes = {{0, 0, 1, 80}};
  s.disabledPlanes = {{1, 0, 0, 12.5}, {0, -0.5, 0.5, -3}};
  const nlohmann::json j = toJson(s);
  ASSERT_TRUE(j["clip"].contains("disabledPlanes"));
  EXPECT_EQ(j["clip"]["disabledPlanes"], nlohmann::json({{1, 0, 0, 12.5}, {0, -0.5, 0.5, -3}}));
  saveSession(s, dir.file("d.voxplore"));
  const Session back = loadSession(dir.file("d.voxplore"));
  EXPECT_TRUE(back.warnings.empty());
  EXPECT_EQ(back.frame.clip.planes, s.frame.clip.planes);  // only the enabled one renders
  EXPECT_EQ(back.disabledPlanes, s.disabledPlanes);
  // Disabled planes alone still write a clip key, which renders nothing.
  s.frame.clip.planes.clear();
  const Session alone = sessionFromJson(toJson(s), "alone");
  EXPECT_FALSE(alone.frame.clip.active());
  EXPECT_EQ(alone.disabledPlanes, s.disabledPlanes);
  // None: no key.
  s.disabledPlanes.clear();
  EXPECT_FALSE(toJson(s).contains("clip"));
}

TEST(Session, BadDisabledClipPlanesAreRefusedNamingTheKey) {
  auto refuse = [](auto edit, std::initializer_list<std::string> parts) {
    auto j = nlohmann::json::parse(kExample);
    edit(j);
    test::expectErrorContaining([&] { sessionFromJson(j, "s.voxplore"); }, parts);
  };
  using J = nlohmann::json;
  refuse([](J& j) { j["clip"] = {{"disabledPlanes", 3}}; }, {"clip.disabledPlanes"});
  refuse(
      [](J& j) {
        j["clip"] = {{"disabledPlanes", {{1, 0, 0}}}};
      },
      {"clip.disabledPlanes[0]", "[nx, ny, nz, d]"});
  refuse(
      [](J& j) {
        j["clip"] = {{"disabledPlanes", {{1, 0, 0, 1}, {0, 0, 0, 1}}}};
      },
      {"clip.disabledPlanes[1]", "zero normal"});
  refuse(
      [](J& j) {
        j["clip"] = {{"planes", {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {-1, 0, 0, 1}}},
                     {"disabledPlanes", {{0, -1, 0, 1}, {0, 0, -1, 1}, {1, 1, 0, 1}}}};
      },
      {"7 clip planes", "at most 6"});
}

TEST(Session, RulersAreKeptAndAnOldSessionHasNone) {
  test::TempDir dir;
  const Session old = sessionFromJson(nlohmann::json::parse(kExample), "example");
  EXPECT_TRUE(old.rulers.empty());
  EXPECT_FALSE(toJson(old).contains("rulers"));  // no rulers, no key: old files stay as they were
  auto j = nlohmann::json::parse(kExample);
  j["rulers"] = {{{1, 2.5, -3}, {40, 50, 60}}, {{0, 0, 0}, {0, 0, 1e-3}}};
  const Session s = sessionFromJson(j, "rulers");
  EXPECT_TRUE(s.warnings.empty());
  ASSERT_EQ(s.rulers.size(), 2u);
  EXPECT_EQ(s.rulers[0], (Ruler{{1, 2.5, -3}, {40, 50, 60}}));
  EXPECT_EQ(s.rulers[1].b, glm::dvec3(0, 0, 1e-3));
  // Rulers are annotations: the frame is the one without them.
  EXPECT_EQ(toJson(s.frame.tf), toJson(old.frame.tf));
  EXPECT_EQ(s.frame.camera, old.frame.camera);
  saveSession(s, dir.file("r.voxplore"));
  const Session back = loadSession(dir.file("r.voxplore"));
  EXPECT_EQ(back.rulers, s.rulers);
  EXPECT_EQ(toJson(back), toJson(s));
  EXPECT_EQ(toJson(back)["rulers"], j["rulers"]);
  // An empty list reads as none.
  j["rulers"] = nlohmann::json::array();
  EXPECT_TRUE(sessionFromJson(j, "empty").rulers.empty());
}

TEST(Session, BadRulersAreRefusedInOneSentenceNamingTheKey) {
  auto refuse = [](auto edit, std::initializer_list<std::string> parts) {
    auto j = nlohmann::json::parse(kExample);
    edit(j);
    test::expectErrorContaining([&] { sessionFromJson(j, "s.voxplore"); }, parts);
  };
  using J = nlohmann::json;
  refuse([](J& j) { j["rulers"] = 3; },
         {"s.voxplore: rulers must be a list of [[x0, y0, z0], [x1, y1, z1]]"});
  refuse(
      [](J& j) {
        j["rulers"] = {{1, 2, 3}};
      },
      {"rulers[0] must be [[x0, y0, z0], [x1, y1, z1]]"});
  refuse([](J& j) { j["rulers"] = {{{0, 0, 0}, {1, 1, 1}}, {{0, 0, 0}}}; }, {"rulers[1] must be"});
  refuse([](J& j) { j["rulers"] = {{{0, 0, 0}, {1, 1}}}; }, {"rulers[0][1] must be [x1, y1, z1]"});
  refuse(
      [](J& j) {
        j["rulers"] = {{{0, "a", 0}, {1, 1, 1}}};
      },
      {"rulers[0][0] must hold 3 finite numbers"});
  refuse(
      [](J& j) {
        j["rulers"] = {{{0, 0, 0}, {1, 1, 1}}, {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}};
      },
      {"rulers[1]"});
}

TEST(Session, UnknownKeysAreWarningsNotFailures) {
  auto j = nlohmann::json::parse(kExample);
  j["window"] = {{"width", 800}};
  j["render"]["futureSetting"] = 3;
  const Session s = sessionFromJson(j, "s");
  ASSERT_EQ(s.warnings.size(), 2u);
  EXPECT_EQ(s.warnings[0], "render.futureSetting");
  EXPECT_EQ(s.warnings[1], "window");
}

TEST(Session, BadSessionsAreRefusedNamingTheKey) {
  auto refuse = [](auto edit, std::initializer_list<std::string> parts) {
    auto j = nlohmann::json::parse(kExample);
    edit(j);
    test::expectErrorContaining([&] { sessionFromJson(j, "s.voxplore"); }, parts);
  };
  using J = nlohmann::json;
  refuse([](J& j) { j["format"] = "other"; }, {"s.voxplore", "format"});
  refuse([](J& j) { j["version"] = 2; }, {"version 2", "newer"});
  refuse([](J& j) { j.erase("volume"); }, {"volume"});
  refuse([](J& j) { j["volume"]["raw"]["dims"] = {256, -1, 3}; }, {"volume.raw.dims[1]"});
  refuse([](J& j) { j["volume"]["raw"]["type"] = "int12"; }, {"int12"});
  refuse(
      [](J& j) {
        j["transferFunction"]["opacity"] = {{5, 0.1}, {1, 0.2}};
      },
      {"transferFunction", "sorted"});
  refuse([](J& j) { j["camera"]["eye"] = {1, 2}; }, {"camera.eye"});
  refuse([](J& j) { j["camera"]["fovY"] = 200; }, {"fovY"});
  refuse([](J& j) { j["camera"]["projection"] = "fisheye"; }, {"camera.projection"});
  refuse([](J& j) { j["lighting"]["mode"] = "toon"; }, {"lighting.mode"});
  refuse([](J& j) { j["lighting"]["ka"] = -1; }, {"lighting.ka"});
  refuse([](J& j) { j["render"]["width"] = -5; }, {"render.width"});
  refuse([](J& j) { j["render"]["step"] = 0; }, {"step"});
  refuse([](J& j) { j["render"]["renderer"] = "gpu"; }, {"render.renderer"});
  refuse([](J& j) { j["render"]["background"] = {0, 0, 2, 0}; }, {"render.background[2]"});
  refuse([](J& j) { j["render"]["earlyTermination"] = "x"; }, {"render.earlyTermination"});
  refuse([](J& j) { j["clip"] = {{"box", {{0, 0, 0}}}}; }, {"clip.box"});
  refuse([](J& j) { j["clip"] = {{"box", {{0, 0, 0}, {1, "a", 1}}}}; }, {"clip.box[1]"});
  refuse([](J& j) { j["clip"] = {{"box", {{0, 5, 0}, {1, 1, 1}}}}; }, {"clip", "crop box"});
  refuse([](J& j) { j["clip"] = {{"planes", {{1, 0, 0}}}}; }, {"clip.planes[0]"});
  refuse([](J& j) { j["clip"] = {{"planes", {{0, 0, 0, 1}}}}; }, {"clip plane 1", "zero normal"});
  refuse([](J& j) { j["clip"] = {{"planes", 3}}; }, {"clip.planes"});
  refuse([](J& j) { j["clip"] = 3; }, {"clip"});
}

TEST(Session, BrokenFilesAreRefusedAndSavingKeepsTheOldFileOnFailure) {
  test::TempDir dir;
  test::writeBytes(dir.file("broken.voxplore"), "{\"format\": ");
  test::expectErrorContaining([&] { loadSession(dir.file("broken.voxplore")); },
                              {"broken.voxplore", "not a valid session"});
  // Saving into a folder that does not exist fails cleanly.
  const Session s = sessionFromJson(nlohmann::json::parse(kExample), "e");
  EXPECT_THROW(saveSession(s, dir.file("no/such/folder/s.voxplore")), Error);
  // An existing file is replaced whole, never left half-written.
  saveSession(s, dir.file("ok.voxplore"));
  const std::string before = test::readBytes(dir.file("ok.voxplore"));
  Session t = s;
  t.frame.width = 1024;
  saveSession(t, dir.file("ok.voxplore"));
  EXPECT_NE(test::readBytes(dir.file("ok.voxplore")), before);
  EXPECT_EQ(loadSession(dir.file("ok.voxplore")).frame.width, 1024);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    files += e.is_regular_file();
  EXPECT_EQ(files, 2);  // no temporary files left behind
}

}  // namespace
}  // namespace voxplore
