// `voxplore render --slice AXIS,INDEX --slice-color gray:W,L|tf`: opaque slices from the command
// line (docs/rendering-model.md, section 12), kept in the saved session, one sentence for bad
// values.
#include <gtest/gtest.h>

#include <algorithm>

#include "cli/run_cli.h"
#include "core/image.h"
#include "io/image_io.h"
#include "session/session.h"
#include "test_util.h"

namespace voxplore {
namespace {

using test::Result;
using test::run;

TEST(CliSlices, RepeatedSlicesRenderAsTheSessionsSlicesDo) {
  test::TempDir dir;
  const std::string vol = dir.file("ml.nrrd");
  ASSERT_EQ(run({"generate", "marschner-lobb", "--size", "24", "-o", vol}).code, 0);
  const std::string whole = dir.file("whole.exr"), sliced = dir.file("sliced.exr"),
                    again = dir.file("again.exr"), sess = dir.file("s.voxplore");
  const std::vector<std::string> common = {"--size", "32x32", "--orbit", "30,20", "--step", "1"};
  auto render = [&](std::vector<std::string> args) {
    args.insert(args.end(), common.begin(), common.end());
    return run(args);
  };
  ASSERT_EQ(render({"render", vol, "-o", whole}).code, 0);
  Result r = render({"render", vol, "--slice", "x,12", "--slice=z,7.5", "--slice-color",
                     "gray:200,100", "--save-session", sess, "-o", sliced});
  ASSERT_EQ(r.code, 0) << r.err;
  const Session s = loadSession(sess);
  ASSERT_EQ(s.frame.slices.planes.size(), 2u);  // both, in order
  EXPECT_EQ(s.frame.slices.planes[0], (OpaqueSlice{0, 12.0, SliceColoring::Gray, 200, 100}));
  EXPECT_EQ(s.frame.slices.planes[1].axis, 2);
  EXPECT_EQ(s.frame.slices.planes[1].index, 7.5);
  EXPECT_GT(compareImages(readImage(whole), readImage(sliced)).maxAbs, 0.05);
  ASSERT_EQ(run({"render", "--session", sess, "-o", again}).code, 0);
  EXPECT_EQ(compareImages(readImage(sliced), readImage(again)).maxAbs, 0.0);
  // The reference renderer agrees; --slice-color alone recolours the session's slices.
  r = run({"render", "--session", sess, "--renderer", "reference", "-o", again});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_LE(compareImages(readImage(sliced), readImage(again)).maxAbs, 1.0 / 255);
  r = run(
      {"render", "--session", sess, "--slice-color", "tf", "--save-session", sess, "-o", again});
  ASSERT_EQ(r.code, 0) << r.err;
  const Session tf = loadSession(sess);
  ASSERT_EQ(tf.frame.slices.planes.size(), 2u);
  EXPECT_EQ(tf.frame.slices.planes[1].coloring, SliceColoring::TransferFunction);
  EXPECT_GT(compareImages(readImage(sliced), readImage(again)).maxAbs, 0.01);
  // Without --slice-color a slice is grey over the volume's value range.
  r = render({"render", vol, "--slice", "y,3", "--save-session", sess, "-o", again});
  ASSERT_EQ(r.code, 0) << r.err;
  const OpaqueSlice d = loadSession(sess).frame.slices.planes.at(0);
  EXPECT_EQ(d.coloring, SliceColoring::Gray);
  EXPECT_GT(d.window, 0.0);
}

TEST(CliSlices, BadSlicesAreOneSentenceAndNonZero) {
  test::TempDir dir;
  const std::string vol = dir.file("v.nrrd");
  ASSERT_EQ(run({"generate", "shells", "--size", "8", "-o", vol}).code, 0);
  const std::string out = dir.file("x.png");
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--slice", "w,3"}, "--slice = 'w,3' must be AXIS,INDEX with AXIS x, y or z, e.g. z,40"},
      {{"--slice", "x"}, "--slice = 'x' must be AXIS,INDEX"},
      {{"--slice", "x,abc"}, "'abc' is not a finite number"},
      {{"--slice", "x,1,2"}, "must have 1 numbers"},
      {{"--slice", "x,1", "--slice-color", "red"},
       "--slice-color = 'red' must be gray:WINDOW,LEVEL or tf"},
      {{"--slice", "x,1", "--slice-color", "gray:0,1"}, "the window must be > 0"},
      {{"--slice", "x,1", "--slice", "y,1", "--slice", "z,1", "--slice", "x,2"},
       "--slice: 4 opaque slices, at most 3"},
  };
  for (const auto& [extra, message] : bad) {
    std::vector<std::string> args = {"render", vol, "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const Result r = run(args);
    EXPECT_NE(r.code, 0) << message;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
}  // namespace voxplore
