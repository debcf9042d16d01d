#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>

#include <gtest/gtest.h>

#include <grasp/core/camera_file_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

using test::TempDir;

// What reading `json` as the file `name` throws ("accepted" when it reads).
std::string ReadError(const nlohmann::json& json, const std::string& name) {
  try {
    PredictionsFromJson(json, name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(Predictions, RoundTripKeepsExtraFields) {
  TempDir t;
  const std::string text = R"({"images": [{"id": "pcd0100", "camera": "k1", "grasps": [
      {"x": 1.5, "y": 2, "theta": 3.5, "w": 40, "h": 20, "score": 0.9, "gripper_note": {"opening_mm": 21.5}},
      {"x": 5, "y": 6, "theta": 0.1, "w": 30, "h": 15}]}, {"id": "pcd0101", "grasps": []}]})";
  const Predictions p = PredictionsFromJson(nlohmann::json::parse(text), "p.json");
  ASSERT_EQ(p.images.size(), 2u);
  EXPECT_NEAR(p.images[0].grasps[0].rect.theta, 3.5 - kPi, 1e-12);  // wrapped into [0, pi)
  EXPECT_EQ(p.images[0].grasps[1].rect.score, 1.0);                 // default score
  SavePredictions(t / "out.json", p);
  const Predictions q = LoadPredictions(t / "out.json");
  EXPECT_EQ(nlohmann::json::parse(q.images[0].grasps[0].extra_json)["gripper_note"]["opening_mm"], 21.5);
  EXPECT_EQ(nlohmann::json::parse(q.images[0].extra_json)["camera"], "k1");
  EXPECT_TRUE(q.images[0].grasps[1].extra_json.empty()) << q.images[0].grasps[1].extra_json;
  EXPECT_TRUE(q.images[1].grasps.empty());
}

// The stages' own keys are read typed, and a malformed one is named by its pointer from the file's name.
TEST(Predictions, TheRefinersKeysAreCheckedWhereTheyAre) {
  nlohmann::json j = nlohmann::json::parse(R"({"images": [{"id": "a", "grasps": [
      {"x": 1, "y": 2, "theta": 0.5, "w": 40, "h": 20, "candidate": false,
       "grasp3d": {"center_m": [0, 0, 0.5], "closing_axis": [1, 0, 0], "approach": [0, 0, 1], "opening_mm": 30,
                   "feasible": true, "force_closure": true}}]}]})");
  const Predictions p = PredictionsFromJson(j, "r.json");
  const PredictedGrasp& g = p.images.at(0).grasps.at(0);
  ASSERT_TRUE(g.candidate && g.grasp3d && g.grasp3d->pose);
  EXPECT_FALSE(*g.candidate);
  EXPECT_EQ(g.grasp3d->pose->opening_mm, 30);
  EXPECT_TRUE(g.extra_json.empty()) << g.extra_json;
  const auto message = [](const nlohmann::json& bad) { return ReadError(bad, "r.json"); };
  nlohmann::json bad = j;
  bad["images"][0]["grasps"][0]["grasp3d"]["approach"] = {0, 1};
  EXPECT_EQ(message(bad).rfind("r.json: /images/0/grasps/0/grasp3d/approach: ", 0), 0u) << message(bad);
  bad = j;
  bad["images"][0]["grasps"][0]["candidate"] = "yes";
  EXPECT_EQ(message(bad).rfind("r.json: /images/0/grasps/0/candidate: ", 0), 0u) << message(bad);
  bad = j;
  bad["images"][0]["grasps"][0]["input"] = {{"x", 1}};
  EXPECT_EQ(message(bad).rfind("r.json: /images/0/grasps/0/input/y: ", 0), 0u) << message(bad);
  bad = j;
  bad["images"][0]["grasps"][0]["refine_report"] = {{"iterations", -1}};
  EXPECT_EQ(message(bad).rfind("r.json: /images/0/grasps/0/refine_report/iterations: ", 0), 0u) << message(bad);
}

// The record of what the grasps were refined for round-trips; a bad one is named by its pointer.
// The depth ranking's record (pipeline/depth_ranking.h) round-trips, typed and checked.
TEST(Predictions, TheDepthRankRecordRoundTripsAndIsChecked) {
  TempDir t;
  nlohmann::json j = nlohmann::json::parse(R"({"images": [{"id": "a", "grasps": [
      {"x": 1, "y": 2, "theta": 0.5, "w": 40, "h": 20, "score": 0.7, "candidate": true,
       "depth_rank": {"object": 3, "spans": true, "extent_px": 21.5, "offset_px": 1.25, "narrowest_px": 20,
                      "score": 0.45}}]}]})");
  const Predictions p = PredictionsFromJson(j, "d.json");
  const PredictedGrasp& g = p.images.at(0).grasps.at(0);
  ASSERT_TRUE(g.depth_rank);
  EXPECT_EQ(g.depth_rank->object, 3);
  EXPECT_TRUE(g.depth_rank->spans);
  EXPECT_EQ(g.depth_rank->extent_px, 21.5);
  EXPECT_EQ(g.depth_rank->offset_px, 1.25);
  EXPECT_EQ(g.depth_rank->narrowest_px, 20);
  EXPECT_EQ(g.depth_rank->score, 0.45);
  EXPECT_TRUE(g.extra_json.empty()) << g.extra_json;
  SavePredictions(t / "d.json", p);
  EXPECT_EQ(ToJson(LoadPredictions(t / "d.json")), ToJson(p));
  EXPECT_EQ(ToJson(p)["images"][0]["grasps"][0]["depth_rank"], j["images"][0]["grasps"][0]["depth_rank"]);
  const auto message = [](const nlohmann::json& bad) { return ReadError(bad, "d.json"); };
  nlohmann::json bad = j;
  bad["images"][0]["grasps"][0]["depth_rank"]["extent_px"] = -1;
  EXPECT_EQ(message(bad).rfind("d.json: /images/0/grasps/0/depth_rank/extent_px: ", 0), 0u) << message(bad);
  bad = j;
  bad["images"][0]["grasps"][0]["depth_rank"].erase("spans");
  EXPECT_EQ(message(bad).rfind("d.json: /images/0/grasps/0/depth_rank/spans: ", 0), 0u) << message(bad);
  bad = j;
  bad["images"][0]["grasps"][0]["depth_rank"]["why"] = 1;
  EXPECT_NE(message(bad).find("why"), std::string::npos) << message(bad);
}

TEST(Predictions, TheGripperAndCameraRecordRoundTrips) {
  Predictions p;
  p.images.push_back({"a", {}, ""});
  EXPECT_FALSE(ToJson(p).contains("gripper"));
  EXPECT_FALSE(ToJson(p).contains("camera"));
  GripperModel g;
  g.max_opening_m = 0.085;
  CameraFile c;
  c.intrinsics = Intrinsics::RealSenseD435();
  c.depth_kind = DepthKind::kRange;
  p.gripper = g, p.camera = c;
  const Predictions back = PredictionsFromJson(ToJson(p), "r.json");
  ASSERT_TRUE(back.gripper && back.camera);
  EXPECT_EQ(*back.gripper, g);
  EXPECT_EQ(ToJson(*back.camera), ToJson(c));
  nlohmann::json bad = ToJson(p);
  bad["gripper"]["max_opening_m"] = -1;
  try {
    PredictionsFromJson(bad, "r.json");
    ADD_FAILURE() << "a negative opening was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r.json: /gripper/max_opening_m"), std::string::npos) << e.what();
  }
}

TEST(Predictions, ErrorsNameTheFileAndThePath) {
  const auto expect_error = [](const std::string& text, const std::string& part) {
    try {
      PredictionsFromJson(nlohmann::json::parse(text), "p.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("p.json"), std::string::npos) << e.what();
    }
  };
  expect_error(R"({"imgs": []})", "p.json: /images: missing");
  expect_error(R"({"images": [{"grasps": []}]})", "p.json: /images/0/id: missing");
  expect_error(R"({"images": [{"id": "a", "grasps": [{"x": 1, "y": 2, "w": 3, "h": 4}]}]})",
               "p.json: /images/0/grasps/0/theta: missing");
  expect_error(R"({"images": [{"id": "a", "grasps": [{"x": 1, "y": "2", "theta": 0, "w": 3, "h": 4}]}]})",
               "p.json: /images/0/grasps/0/y: must be a number, got a string");
  expect_error(R"({"images": [{"id": "a", "grasps": [{"x": 1, "y": 2, "theta": 0, "w": -3, "h": 4}]}]})",
               "p.json: /images/0/grasps/0/w: must be in (0, ");
  expect_error(R"({"images": [{"id": "a"}, {"id": "a"}]})", "twice");
  TempDir t;
  WriteFileAtomic(t / "trunc.json", R"({"images": [{"id": "a", "grasps": [{"x": 1,)");
  try {
    LoadPredictions(t / "trunc.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trunc.json"), std::string::npos);
  }
}

TEST(AtomicWrite, LeavesNoTemporaryAndReplacesWhole) {
  TempDir t;
  WriteFileAtomic(t / "sub/a.txt", "first");
  WriteFileAtomic(t / "sub/a.txt", "second");
  EXPECT_EQ(ReadTextFile(t / "sub/a.txt"), "second");
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(t / "sub")) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
  // A target whose folder cannot be created fails loudly and leaves the old file alone.
  WriteFileAtomic(t / "blocker", "x");
  EXPECT_THROW(WriteFileAtomic(t / "blocker/inner.txt", "y"), OutputError);
  EXPECT_EQ(ReadTextFile(t / "blocker"), "x");
}

TEST(Predictions, TaggedWithFormatUntaggedAndOtherFormats) {
  const nlohmann::json untagged = nlohmann::json::parse(R"({"images": [{"id": "pcd0100", "grasps": []}]})");
  const nlohmann::json written = ToJson(PredictionsFromJson(untagged, "p.json"));  // untagged files still read
  EXPECT_EQ(written.at("format"), "grasp-predictions/1");
  EXPECT_EQ(written.at("images"), untagged.at("images"));
  nlohmann::json old = untagged;
  old["schema"] = "grasp-predictions/1";
  EXPECT_EQ(PredictionsFromJson(old, "p.json").images.size(), 1u);
  nlohmann::json other = untagged;
  other["format"] = "grasp-targets/1";
  try {
    PredictionsFromJson(other, "t.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grasp
