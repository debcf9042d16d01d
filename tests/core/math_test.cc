#include <grasp/core/math.h>

#include <cmath>

#include <gtest/gtest.h>

namespace grasp {
namespace {

TEST(Math, Constants) {
  EXPECT_DOUBLE_EQ(kPi, std::acos(-1.0));
  EXPECT_DOUBLE_EQ(180 * kDeg, kPi);
}

TEST(Math, MedianIsTheUpperMedian) {
  EXPECT_EQ(Median({3, 1, 2}), 2);
  EXPECT_EQ(Median({4, 1, 3, 2}), 3);  // upper of 2 and 3, no averaging
  EXPECT_TRUE(std::isnan(Median({})));
}

TEST(Math, QuantileInterpolatesLinearly) {
  const std::vector<double> v = {10, 0, 30, 20};
  EXPECT_DOUBLE_EQ(Quantile(v, 0), 0);
  EXPECT_DOUBLE_EQ(Quantile(v, 1), 30);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 15);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0 / 6), 5);
  EXPECT_DOUBLE_EQ(Quantile(v, 2), 30);  // clamped
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

}  // namespace
}  // namespace grasp
