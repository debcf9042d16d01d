// The grasp calibrate verbs as library calls: their requests refuse what the command refuses, with the same
// messages naming the option.
#include <grasp/calibrate/calibrate_request.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/markers_io.h>
#include <grasp/core/io_util.h>

namespace grasp::calibrate {
namespace {

std::string Refusal(const std::function<void()>& f) {
  try {
    f();
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(CalibrateRequest, BothFilesRequired) {
  CalibrateRequest r;
  r.recording = "r.json";
  EXPECT_EQ(Refusal([&] { r.Check(); }),
            "grasp calibrate: --recording and --out are required (or a subcommand: verify, plan, import)");
  r.out = "c.json";
  EXPECT_NO_THROW(r.Check());
}

TEST(ImportRequest, RefusalsNameTheOption) {
  ImportRequest r;
  r.format = "koide";
  r.dir = ".";
  r.marker = "{\"kind\": \"charuco\"}";
  EXPECT_EQ(Refusal([&] { ImportRecordingFiles(r); }),
            "grasp calibrate import: --camera is required for --format koide");
  r.format = "colmap";
  EXPECT_EQ(Refusal([&] { ImportRecordingFiles(r); }).rfind("--format: ", 0), 0u);
  r.format = "open3dv";
  r.marker = "{\"kind\": 1}";
  EXPECT_EQ(Refusal([&] { ImportRecordingFiles(r); }), "--marker: /kind: must be a string, got a number");
}

TEST(MarkerSpecFromText, TheOptionsJson) {
  const MarkerSpec m = MarkerSpecFromText("{\"kind\": \"chessboard\", \"cols\": 7}", "--marker");
  EXPECT_EQ(m.kind, MarkerKind::kChessboard);
  EXPECT_EQ(m.cols, 7);
  EXPECT_EQ(Refusal([] { MarkerSpecFromText("{", "--marker"); }).rfind("--marker: ", 0), 0u);
}

}  // namespace
}  // namespace grasp::calibrate
