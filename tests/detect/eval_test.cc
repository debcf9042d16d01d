#include <grasp/detect/eval.h>
#include <grasp/detect/eval_io.h>

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"

#include <grasp/core/math.h>

namespace grasp {
namespace {

using test::SharedData;
using test::TempDir;

Predictions GroundTruthAsPredictions(const Dataset& ds, double rotate = 0) {
  return GroundTruthPredictions(ds, rotate);
}

Dataset SmallDataset(int n) {
  Dataset ds;
  for (int i = 0; i < n; ++i) {
    Sample s;
    s.id = "pcd" + std::to_string(1000 + i);
    s.object_id = i % 7;
    s.positives.push_back(MakeLabelled(GraspRect{100.0 + i, 100, 0.3, 60, 30}));
    ds.samples.push_back(s);
  }
  return ds;
}

TEST(Eval, GroundTruthScoresFullMarksOnRealCornell) {
  REQUIRE_SHARED_DATA("cornell/01");
  const Dataset ds = LoadCornell(SharedData() / "cornell/01");
  const Predictions p = GroundTruthAsPredictions(ds);
  const EvalReport all = Evaluate(ds, p, {});
  ASSERT_EQ(all.folds.size(), 1u);
  EXPECT_EQ(all.folds[0].n, 80);
  for (size_t t = 0; t < 3; ++t) EXPECT_DOUBLE_EQ(all.mean[t], 1.0);
  EXPECT_FALSE(all.std[0].has_value());  // one set: no spread to report
  for (SplitKind kind : {SplitKind::kImage, SplitKind::kObject}) {
    SplitOptions so;
    so.kind = kind;
    const Split split = MakeSplit(ds, so);
    EvalOptions eo;
    eo.split = &split;
    const EvalReport r = Evaluate(ds, p, eo);
    ASSERT_EQ(r.folds.size(), 5u);
    for (size_t t = 0; t < 3; ++t) {
      EXPECT_DOUBLE_EQ(r.mean[t], 1.0);
      ASSERT_TRUE(r.std[t].has_value());
      EXPECT_DOUBLE_EQ(*r.std[t], 0.0);
    }
  }
  // Turned by 90 degrees, no ground truth matches.
  const EvalReport turned = Evaluate(ds, GroundTruthAsPredictions(ds, kPi / 2), {});
  EXPECT_LT(turned.mean[0], 0.2);
}

TEST(Eval, MissingAndEmptyPredictionsAreMisses) {
  const Dataset ds = SmallDataset(4);
  Predictions p = GroundTruthAsPredictions(ds);
  p.images.erase(p.images.begin());  // no entry for the first image
  p.images[0].grasps.clear();        // an empty list for the second
  // The third image's first prediction is wrong, a correct one follows: only the first counts.
  PredictedGrasp wrong;
  wrong.rect = GraspRect{400, 400, 0.3, 60, 30};
  p.images[1].grasps.insert(p.images[1].grasps.begin(), wrong);
  const EvalReport r = Evaluate(ds, p, {});
  EXPECT_EQ(r.folds[0].n, 4);
  EXPECT_EQ(r.folds[0].missing, 2);
  EXPECT_EQ(r.folds[0].correct[0], 1);
  EXPECT_DOUBLE_EQ(r.mean[0], 0.25);
}

TEST(Eval, MeanAndSampleStdOfFolds) {
  EvalReport r;
  r.thresholds = {0.25};
  for (int f = 0; f < 3; ++f) {
    FoldScore s;
    s.fold = f;
    s.n = 10;
    s.correct = {f == 0 ? 10 : (f == 1 ? 8 : 6)};
    r.folds.push_back(s);
  }
  r.Summarize();
  EXPECT_NEAR(r.mean[0], 0.8, 1e-12);
  EXPECT_NEAR(*r.std[0], 0.2, 1e-12);  // sample std of 1.0, 0.8, 0.6
}

TEST(Eval, PerFoldReportsMergeToTheWholeStudy) {
  TempDir t;
  const Dataset ds = SmallDataset(20);
  Predictions p = GroundTruthAsPredictions(ds);
  for (size_t i = 0; i < p.images.size(); i += 3) p.images[i].grasps[0].rect.theta += 1.0;  // some misses
  SplitOptions so;
  so.seed = 5;
  const Split split = MakeSplit(ds, so);
  EvalOptions eo;
  eo.split = &split;
  const EvalReport whole = Evaluate(ds, p, eo);
  std::vector<std::filesystem::path> parts;
  for (int f = 4; f >= 0; --f) {  // any order
    eo.only_fold = f;
    const EvalReport one = Evaluate(ds, p, eo);
    ASSERT_EQ(one.folds.size(), 1u);
    parts.push_back(t / ("fold" + std::to_string(f) + ".json"));
    WriteFileAtomic(parts.back(), ToJson(one).dump());
  }
  const EvalReport merged = MergeEvalReports(parts);
  EXPECT_EQ(ToJson(merged), ToJson(whole));
  EXPECT_TRUE(merged.warnings.empty());
  // The same fold twice, or a fold of another split, is refused.
  std::vector<std::filesystem::path> twice = {parts[0], parts[0]};
  EXPECT_THROW(MergeEvalReports(twice), InputError);
  so.seed = 6;
  const Split other = MakeSplit(ds, so);
  eo.split = &other;
  eo.only_fold = 0;
  WriteFileAtomic(t / "other.json", ToJson(Evaluate(ds, p, eo)).dump());
  std::vector<std::filesystem::path> mixed = {parts[0], t / "other.json"};
  ASSERT_NE(IdentityOf(other).fingerprint, IdentityOf(split).fingerprint);
  EXPECT_THROW(MergeEvalReports(mixed), InputError);
  // Fold k out of range.
  eo.split = &split;
  eo.only_fold = 9;
  EXPECT_THROW(Evaluate(ds, p, eo), InputError);
}

TEST(Eval, JsonSchema) {
  const Dataset ds = SmallDataset(10);
  SplitOptions so;
  const Split split = MakeSplit(ds, so);
  EvalOptions eo;
  eo.split = &split;
  const nlohmann::json j = ToJson(Evaluate(ds, GroundTruthAsPredictions(ds), eo));
  for (const char* key : {"0.25", "0.30", "0.35"}) {
    EXPECT_DOUBLE_EQ(j["mean"][key].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(j["std"][key].get<double>(), 0.0);
  }
  EXPECT_EQ(j["folds"].size(), 5u);
  EXPECT_EQ(j["split"]["kind"], "image");
  const EvalReport back = EvalReportFromJson(j, "x");
  EXPECT_EQ(ToJson(back), j);
}

TEST(Eval, ReportsWriteFormatAndReadTheOldSchemaKey) {
  const Dataset ds = SmallDataset(4);
  nlohmann::json j = ToJson(Evaluate(ds, GroundTruthAsPredictions(ds), EvalOptions{}));
  EXPECT_EQ(j.at("format"), "grasp-eval/1");
  const nlohmann::json now = j;
  j.erase("format");
  j["schema"] = "grasp-eval/1";  // reports written before "format" (the shipped studies' report.json)
  EXPECT_EQ(ToJson(EvalReportFromJson(j, "r.json")), now);
  j["schema"] = "grasp-split/1";
  EXPECT_THROW(EvalReportFromJson(j, "r.json"), InputError);
}

}  // namespace
}  // namespace grasp
