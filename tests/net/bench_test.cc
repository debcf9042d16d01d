#include <grasp/detect/net/bench.h>
#include <grasp/detect/net/bench_io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>

namespace grasp::net {
namespace {

TEST(BenchDetect, ReportsEveryKeyAndSaysWhyTheShippedModelIsMissing) {
  BenchDetectOptions o;
  o.runs = 3, o.warmup = 1, o.size = 64, o.threads = 1, o.rem_channels = 16;
  o.model = "/nonexistent/model.pt";
  o.sweep_widths = {0.0625};
  o.sweep_sizes = {64, 96};
  const nlohmann::json j = BenchDetect(o);
  for (const char* k : {"input", "threads", "runs", "full_rem", "full_plain", "rem_over_plain_paired", "shipped",
                        "sweep", "rem_over_plain"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["runs"], 3);
  EXPECT_EQ(j["input"]["size"], 64);
  EXPECT_TRUE(j["full_rem"]["rem"].get<bool>());
  EXPECT_FALSE(j["full_plain"]["rem"].get<bool>());
  EXPECT_EQ(j["full_plain"]["rem_channels"], 0);
  EXPECT_GT(j["full_rem"]["latency_ms_median"].get<double>(), 0);
  EXPECT_GT(j["full_rem"]["gflop"].get<double>(), 0);
  EXPECT_EQ(j["rem_over_plain_paired"]["pairs"], 3);
  EXPECT_TRUE(j["shipped"]["latency_ms_median"].is_null());
  EXPECT_NE(j["shipped"]["note"].get<std::string>().find("/nonexistent/model.pt"), std::string::npos);
  ASSERT_EQ(j["sweep"].size(), 2u);
  EXPECT_EQ(j["sweep"][1]["size"], 96);
  EXPECT_EQ(j["sweep"][0]["width"], 0.0625);
  EXPECT_FALSE(j.contains("shipped_rem_over_plain_paired"));
}

TEST(BenchDetect, ChecksItsOptionsByName) {
  BenchDetectOptions o;
  o.sweep_sizes = {100};
  try {
    BenchDetect(o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep_sizes"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
  }
  o.sweep_sizes = {};
  o.runs = 0;
  EXPECT_THROW(BenchDetect(o), InputError);
}

}  // namespace
}  // namespace grasp::net
