// config.h (the torch-free network description) and the model file it describes (model_file.h, detector.h).
#include <grasp/detect/net/config.h>
#include <grasp/detect/net/config_io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>
#include <grasp/detect/net/detector.h>
#include <grasp/detect/net/model_file.h>
#include "tests/test_util.h"

namespace grasp::net {
namespace {

TEST(GraspNetConfig, JsonRoundTripAndAngleHeads) {
  for (AngleHead h : {AngleHead::kReg, AngleHead::kCls, AngleHead::kRot})
    EXPECT_EQ(AngleHeadFromString(ToString(h)), h);
  EXPECT_EQ(AngleOutputs(AngleHead::kReg), 1);
  EXPECT_EQ(AngleOutputs(AngleHead::kCls), 18);
  EXPECT_EQ(AngleOutputs(AngleHead::kRot), 6);
  GraspNetConfig c;
  c.width = 0.25, c.anchors = 7, c.angle_head = AngleHead::kRot, c.rem = false, c.rem_channels = 32;
  EXPECT_EQ(ToJson(GraspNetConfigFromJson(ToJson(c), "net")), ToJson(c));
  nlohmann::json bad = ToJson(c);
  bad["anchors"] = 3;
  try {
    GraspNetConfigFromJson(bad, "cfg: net");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("anchors"), std::string::npos) << e.what();
  }
}

TEST(ModelMeta, WritesFormatAndReadsTheOldSchemaKey) {
  ModelMeta m;
  m.net.width = 0.125, m.augment.input_px = 96, m.encoding.depth_span_m = 0.2;
  const nlohmann::json j = ToJson(m);
  EXPECT_EQ(j.at("format"), "grasp-model/1");
  EXPECT_FALSE(j.contains("schema"));
  EXPECT_EQ(ToJson(ModelMetaFromJson(j, "m")), j);
  nlohmann::json old = j;
  old.erase("format");
  old["schema"] = "grasp-model/1";  // model files written before "format"
  EXPECT_EQ(ToJson(ModelMetaFromJson(old, "m")), j);
  nlohmann::json other = j;
  other["format"] = "grasp-model/2";
  EXPECT_THROW(ModelMetaFromJson(other, "m"), InputError);
  old.erase("schema");
  EXPECT_THROW(ModelMetaFromJson(old, "m"), InputError);  // a model file's meta was always tagged
}

TEST(ModelMeta, TheShippedModelStillLoads) {
  const auto path = std::filesystem::path(GRASP_SOURCE_DIR) / "data" / "models" / "rem" / "model.pt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shipped model at " << path;
  Detector det = Detector::Load(path);
  EXPECT_TRUE(det.meta().net.rem);
  EXPECT_GT(det.meta().augment.input_px, 0);
  // It records the scale it was trained at (Cornell's), which detection on frames with a camera file uses.
  const ModelScale scale = ScaleOf(det.meta());
  EXPECT_TRUE(scale.recorded);
  EXPECT_DOUBLE_EQ(scale.px_per_m, kCornellPixelsPerM);
}

TEST(ModelMeta, TheTrainingScaleIsRecordedOrAssumedAndCheckedWhenRead) {
  ModelMeta m;
  EXPECT_FALSE(ToJson(m).contains("scale"));  // none recorded: none written
  EXPECT_FALSE(ScaleOf(m).recorded);
  EXPECT_DOUBLE_EQ(ScaleOf(m).px_per_m, kCornellPixelsPerM);
  EXPECT_NE(ScaleOf(m).Describe().find("assumed"), std::string::npos);
  m.train_px_per_m = 1303.5;
  const nlohmann::json j = ToJson(m);
  EXPECT_EQ(j.at("scale").at("px_per_m"), 1303.5);
  EXPECT_EQ(ModelMetaFromJson(j, "m").train_px_per_m, 1303.5);
  EXPECT_NE(ScaleOf(m).Describe().find("1304 px/m, recorded"), std::string::npos) << ScaleOf(m).Describe();
  for (const nlohmann::json& bad :
       {nlohmann::json(-1), nlohmann::json(0), nlohmann::json("487"), nlohmann::json(2e9)}) {
    nlohmann::json k = j;
    k["scale"]["px_per_m"] = bad;
    try {
      ModelMetaFromJson(k, "m.pt: grasp_config");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("m.pt: grasp_config: /scale/px_per_m"), std::string::npos) << e.what();
    }
  }
  nlohmann::json k = j;
  k["scale"]["px"] = 3;
  EXPECT_THROW(ModelMetaFromJson(k, "m"), InputError);
}

// The description of a tiny untrained network, its model file m.pt written into `dir`.
ModelMeta TinyModelFile(const std::filesystem::path& dir) {
  ModelMeta meta;
  meta.net.width = 0.0625, meta.net.rem_channels = 16;
  meta.augment.crop_px = 128, meta.augment.input_px = 64;
  GraspNet model(meta.net);
  SaveModel(dir / "m.pt", model, meta);
  return meta;
}

TEST(Detector, SaveRecordsANewDescriptionOfTheSameNetworkOnly) {
  test::TempDir tmp;
  const ModelMeta meta = TinyModelFile(tmp.path());
  Detector det = Detector::Load(tmp.path() / "m.pt");
  ModelMeta scaled = meta;
  scaled.train_px_per_m = 900;
  det.Save(tmp.path() / "scaled.pt", scaled);
  EXPECT_EQ(Detector::Load(tmp.path() / "scaled.pt").meta().train_px_per_m, 900);
  ModelMeta other = scaled;
  other.net.width = 0.125;
  EXPECT_THROW(det.Save(tmp.path() / "other.pt", other), InputError);
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "other.pt"));
}

TEST(Detector, LoadsASavedModelAndAlwaysReturnsTheBest) {
  test::TempDir tmp;
  const ModelMeta meta = TinyModelFile(tmp.path());
  Detector det = Detector::Load(tmp.path() / "m.pt");
  EXPECT_EQ(ToJson(det.meta()), ToJson(meta));
  const cv::Mat bgr(96, 128, CV_8UC3, cv::Scalar(90, 120, 150));
  const cv::Mat depth(96, 128, CV_32F, cv::Scalar(0.6f));
  DetectOptions opt;
  opt.candidate_threshold = 2.0;  // no score reaches it: only the best comes back
  const Detection d = det.Detect(bgr, depth, opt);
  ASSERT_EQ(d.ranked.size(), 1u);
  EXPECT_EQ(d.candidates, 0);
  EXPECT_GE(d.ranked[0].x, 0);
  EXPECT_LT(d.ranked[0].x, 128);
  opt.candidate_threshold = 0, opt.max_candidates = 5;
  const Detection all = det.Detect(bgr, depth, opt);
  EXPECT_LE(all.ranked.size(), 5u);
  EXPECT_EQ(all.candidates, static_cast<int>(all.ranked.size()));
  for (size_t i = 1; i < all.ranked.size(); ++i) EXPECT_LE(all.ranked[i].score, all.ranked[i - 1].score);
  // A moved detector runs the same network.
  Detector moved = std::move(det);
  EXPECT_EQ(moved.Detect(bgr, depth, opt).ranked[0].score, all.ranked[0].score);
}

}  // namespace
}  // namespace grasp::net
