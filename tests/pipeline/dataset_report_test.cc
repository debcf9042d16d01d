// The dataset report on synthetic scenes written for the test: every sample counted with its rectangles, the depth
// checked, and a sample whose depth is gone reported as an image error while the others go on.
#include <grasp/pipeline/dataset_report.h>

#include <filesystem>

#include <gtest/gtest.h>

#include <grasp/pipeline/dataset_report_io.h>
#include <grasp/sim/synth.h>
#include "tests/test_util.h"

namespace grasp::pipeline {
namespace {

TEST(DatasetReport, CountsEverySampleAndChecksItsDepth) {
  test::TempDir dir;
  sim::SynthOptions so;
  sim::WriteSynthDataset(dir.path(), 3, 7, so);
  Dataset ds = LoadDataset(dir.path());
  ASSERT_EQ(ds.samples.size(), 3u);
  const DatasetReport unchecked = ReportDataset(ds, false);
  ASSERT_EQ(unchecked.samples.size(), 3u);
  EXPECT_FALSE(unchecked.samples[0].valid_depth_fraction);
  int total = 0;
  for (const auto& [object, n] : unchecked.samples_per_object) total += n;
  EXPECT_EQ(total, 3);

  std::filesystem::remove(ds.samples[1].depth_path);
  const DatasetReport r = ReportDataset(ds, true);
  ASSERT_EQ(r.samples.size(), 3u);
  EXPECT_EQ(r.image_errors.size(), 1u);
  ASSERT_TRUE(r.samples[0].valid_depth_fraction);
  EXPECT_GT(*r.samples[0].valid_depth_fraction, 0.5);
  EXPECT_FALSE(r.samples[1].valid_depth_fraction);
  EXPECT_EQ(r.samples[0].positives, ds.samples[0].positives.size());
  const nlohmann::json j = ToJson(ds, r);
  EXPECT_EQ(j.at("samples").size(), 3u);
  EXPECT_FALSE(j.at("samples")[1].contains("valid_depth_fraction"));
  EXPECT_EQ(j.at("format"), ds.format);
}

}  // namespace
}  // namespace grasp::pipeline
