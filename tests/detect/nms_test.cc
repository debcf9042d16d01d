#include <grasp/detect/nms.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/math.h>

namespace grasp {
namespace {

GraspRect R(double x, double y, double th, double score) { return {x, y, th, 40, 20, score}; }

TEST(RotatedNms, SuppressesOverlapsAtCloseAnglesOnly) {
  const std::vector<GraspRect> in = {R(100, 100, 0.0, 0.5),   // overlapped by the better one below, same angle: dropped
                                     R(102, 101, 0.05, 0.9),  // best
                                     R(100, 100, kPi / 2, 0.8),      // same spot, a quarter turn: another grasp, kept
                                     R(300, 300, 0.0, 0.1),          // elsewhere: kept
                                     R(101, 100, kPi - 0.05, 0.7)};  // 0.1 rad from the best across the wrap: dropped
  const auto out = RotatedNms(in);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_DOUBLE_EQ(out[0].score, 0.9);
  EXPECT_DOUBLE_EQ(out[1].score, 0.8);
  EXPECT_DOUBLE_EQ(out[2].score, 0.1);
}

TEST(RotatedNms, KeepsAtLeastTheBestAndRespectsTheCap) {
  EXPECT_TRUE(RotatedNms({}).empty());
  EXPECT_EQ(RotatedNms({R(5, 5, 1.0, 0.01)}).size(), 1u);
  std::vector<GraspRect> many;
  for (int i = 0; i < 50; ++i) many.push_back(R(100.0 * i, 0, 0, 1.0 / (i + 1)));
  NmsOptions opt;
  opt.max_keep = 7;
  const auto out = RotatedNms(many, opt);
  ASSERT_EQ(out.size(), 7u);
  EXPECT_DOUBLE_EQ(out[0].score, 1.0);
}

}  // namespace
}  // namespace grasp
