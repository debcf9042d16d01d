#include <grasp/bench/bench_calibrate.h>
#include <grasp/bench/bench_calibrate_io.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>

namespace grasp::bench {
namespace {

TEST(BenchCalibrate, SummaryCountsFailuresAsInfinitelyWrong) {
  ErrorStats s;
  s.rot_deg = {1, 2, 3, 4};
  s.trans_mm = {10, 20, 30, 40};
  s.failures = 1;
  ErrorSummary m = Summarise(s, 5);
  EXPECT_DOUBLE_EQ(m.rot_deg_median, 3.0);  // of {1, 2, 3, 4, inf}
  EXPECT_DOUBLE_EQ(m.trans_mm_median, 30.0);
  EXPECT_FALSE(std::isfinite(m.rot_deg_p90));  // between 4 and inf
  EXPECT_EQ(m.failures, 1);
  nlohmann::json j = ToJson(m);
  EXPECT_EQ(j.at("rot_err_deg_median"), 3.0);
  EXPECT_TRUE(j.at("rot_err_deg_p90").is_null());
  EXPECT_EQ(j.at("failures"), 1);
  // Without failures: linear interpolation between order statistics.
  s.failures = 0;
  m = Summarise(s, 4);
  EXPECT_DOUBLE_EQ(m.rot_deg_median, 2.5);
  EXPECT_DOUBLE_EQ(m.trans_mm_p90, 37.0);
  // More than half failed: no meaningful statistic.
  s.rot_deg = {1};
  s.trans_mm = {1};
  s.failures = 2;
  m = Summarise(s, 3);
  EXPECT_TRUE(std::isnan(m.rot_deg_median));
  j = ToJson(m);
  EXPECT_TRUE(j.at("trans_err_mm_median").is_null());
  EXPECT_EQ(j.at("failures"), 2);
}

TEST(BenchCalibrate, OneTrialOfTheFourAxisSettings) {
  BenchCalibrateOptions o;
  o.trials = 1;
  o.dof6 = false;
  std::vector<std::string> done;
  const BenchCalibrateResult r = RunBenchCalibrate(o, [&](const std::string& n) { done.push_back(n); });
  ASSERT_EQ(r.settings.size(), 6u);
  EXPECT_EQ(done.front(), "dof4-n10-px0.3");
  EXPECT_EQ(done.back(), "dof4-n40-px1.0");
  for (const auto& s : r.settings) {
    EXPECT_TRUE(s.height_given);
    EXPECT_EQ(s.ours.failures, 0) << s.name;
    EXPECT_LT(s.ours.trans_mm_median, 5.0) << s.name;
    EXPECT_EQ(s.opencv.size(), 7u);
  }
  const nlohmann::json j = ToJson(r);
  EXPECT_EQ(j.at("bench"), "calibrate");
  EXPECT_EQ(j.at("settings").size(), 6u);
  EXPECT_TRUE(j.at("settings")[0].at("ours").contains("ms_per_solve"));
  EXPECT_TRUE(j.at("settings")[0].at("opencv").contains("TSAI"));
  o.trials = 0;
  EXPECT_THROW(RunBenchCalibrate(o), InputError);
}

}  // namespace
}  // namespace grasp::bench
