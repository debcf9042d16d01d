// study.h: the hold-out, the train log read by column name, the study's report and the summary over studies.
#include <grasp/detect/net/study.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>
#include <grasp/detect/eval_io.h>
#include "tests/test_util.h"

namespace grasp::net {
namespace {

Dataset FakeDataset(int n, int objects) {
  Dataset ds;
  ds.root = "fake";
  for (int i = 0; i < n; ++i) {
    Sample s;
    s.id = "pcd" + std::to_string(1000 + i);
    s.object_id = objects > 0 ? i % objects : -1;
    ds.samples.push_back(s);
  }
  return ds;
}

TEST(HoldOut, ImageWiseIsSeededSortedAndComplete) {
  const Dataset ds = FakeDataset(20, 0);
  const HoldOut a = HoldOutForValidation(ds, 0.2, 3, false), b = HoldOutForValidation(ds, 0.2, 3, false);
  EXPECT_EQ(a.val.size(), 4u);
  EXPECT_EQ(a.train.size(), 16u);
  EXPECT_EQ(a.val, b.val);
  EXPECT_TRUE(std::is_sorted(a.val.begin(), a.val.end()));
  EXPECT_NE(HoldOutForValidation(ds, 0.2, 4, false).val, a.val);
  EXPECT_TRUE(HoldOutForValidation(ds, 0.0, 3, false).val.empty());
}

TEST(HoldOut, ObjectWiseNeverSplitsAnObject) {
  const Dataset ds = FakeDataset(30, 10);
  const HoldOut h = HoldOutForValidation(ds, 0.2, 1, true);
  EXPECT_EQ(h.val.size(), 6u);  // two of ten objects, three images each
  std::set<int> val_objects, train_objects;
  for (const Sample& s : ds.samples) {
    const bool in_val = std::find(h.val.begin(), h.val.end(), s.id) != h.val.end();
    (in_val ? val_objects : train_objects).insert(s.object_id);
  }
  for (int o : val_objects) EXPECT_EQ(train_objects.count(o), 0u) << o;
  try {
    HoldOutForValidation(FakeDataset(5, 0), 0.2, 1, true);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pcd1000"), std::string::npos) << e.what();
  }
}

TEST(TrainLog, ColumnsAreFoundByName) {
  test::TempDir tmp;
  // Columns in another order, one more column, and an epoch without validation.
  WriteFileAtomic(tmp.path() / "log.csv",
                  "val_acc_025,epoch,extra,loss,coord,confidence,no_object,angle,intermediate,lr,seconds,"
                  "val_acc_030,val_acc_035\n"
                  "0.500000,1,x,2.5,0.1,0.2,0.3,0.4,0.5,0.001,12,0.25,0.125\n"
                  ",2,y,2.0,0,0,0,0,0,0.0005,11,,\n");
  const std::vector<EpochLog> log = ReadTrainLog(tmp.path() / "log.csv");
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].epoch, 1);
  EXPECT_EQ(log[0].loss, 2.5);
  EXPECT_EQ(log[0].seconds, 12);
  EXPECT_EQ(log[0].val_accuracy[0], 0.5);
  EXPECT_EQ(log[0].val_accuracy[2], 0.125);
  EXPECT_EQ(log[1].val_accuracy[0], -1);
  EXPECT_EQ(log[1].val_accuracy[2], -1);
  const PlotSeries c = ValidationCurve(tmp.path() / "log.csv", "f");
  ASSERT_EQ(c.x.size(), 1u);  // the epoch without validation is left out
  EXPECT_EQ(c.x[0], 1);
  EXPECT_EQ(c.y[0], 50);
  WriteFileAtomic(tmp.path() / "short.csv", "epoch,loss\n1,2\n");
  try {
    ReadTrainLog(tmp.path() / "short.csv");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("short.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("coord"), std::string::npos) << e.what();
  }
}

TEST(Study, TitlePredictionsAndTables) {
  TrainConfig cfg;
  cfg.net.width = 0.25;
  EXPECT_EQ(StudyTitle(cfg, SplitKind::kObject), "cls + REM, 1 anchor(s), width 0.25, object-wise");
  EXPECT_EQ(SynthDatasetDir(cfg, "out"), std::filesystem::path("out/synth_0_seed1"));
  Detection d;
  d.ranked = {{1, 2, 0.1, 10, 5, 0.9}, {3, 4, 0.2, 10, 5, 0.1}};
  const ImagePredictions ip = ToImagePredictions("pcd1", d, 0.25);
  ASSERT_EQ(ip.grasps.size(), 2u);
  EXPECT_TRUE(ip.grasps[0].candidate.value_or(false));
  EXPECT_FALSE(ip.grasps[1].candidate.value_or(true));
  EvalReport r;
  r.thresholds = {0.25};
  FoldScore f;
  f.fold = 0, f.n = 4, f.correct = {3};
  r.folds = {f};
  r.Summarize();
  const std::string md = StudyMarkdown("T", r, {7});
  EXPECT_NE(md.find("### T"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0 | 4 | 75.0 | 7 |"), std::string::npos) << md;
}

TEST(Study, SummaryReadsReportsAndNotesMissingLogs) {
  test::TempDir tmp;
  EvalReport r;
  r.thresholds = {0.25, 0.30, 0.35};
  for (int k = 0; k < 2; ++k) {
    FoldScore f;
    f.fold = k, f.n = 10, f.correct = {8, 7, 6};
    r.folds.push_back(f);
  }
  r.Summarize();
  nlohmann::json j = ToJson(r);
  j["title"] = "my study";
  WriteFileAtomic(tmp.path() / "s" / "report.json", j.dump());
  WriteFileAtomic(tmp.path() / "s" / "fold_0" / "log.csv",
                  "epoch,loss,coord,confidence,no_object,angle,intermediate,lr,seconds,val_acc_025,val_acc_030,"
                  "val_acc_035\n1,1,0,0,0,0,0,0,0,0.400000,,\n2,1,0,0,0,0,0,0,0,0.600000,,\n");
  const StudySummary s = SummarizeStudies({tmp.path() / "s"});
  EXPECT_NE(s.markdown.find("| my study | 2 | 80.0"), std::string::npos) << s.markdown;
  ASSERT_EQ(s.curves.size(), 1u);
  EXPECT_EQ(s.curves[0].y, (std::vector<double>{40, 60}));
  ASSERT_EQ(s.notes.size(), 1u);  // fold 1 has no log
  EXPECT_NE(s.notes[0].find("fold 1"), std::string::npos) << s.notes[0];
}

}  // namespace
}  // namespace grasp::net
