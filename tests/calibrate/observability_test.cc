#include <grasp/calibrate/observability.h>

#include <random>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>

namespace grasp::calibrate {
namespace {

std::vector<ParameterName> Names() {
  return {
      {"camera z in the base", true}, {"marker z on the flange", true}, {"camera rotation about the base's z", false}};
}

TEST(Observability, FullRankIsObservable) {
  std::mt19937 rng(0);
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd j(20, 3);
  for (int r = 0; r < 20; ++r)
    for (int c = 0; c < 3; ++c) j(r, c) = n(rng);
  const InformationAnalysis a = AnalyseInformation(1000 * j, Names());
  EXPECT_TRUE(a.observability.observable);
  EXPECT_TRUE(a.observability.unobservable.empty());
  ASSERT_EQ(a.observability.eigenvalues.size(), 3u);
  EXPECT_LE(a.observability.eigenvalues[0], a.observability.eigenvalues[2]);
}

TEST(Observability, ExactNullDirectionIsNamedInWords) {
  // Columns 0 and 1 always appear as their difference: moving both by the same amount changes nothing.
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  Eigen::MatrixXd j(30, 3);
  for (int r = 0; r < 30; ++r) {
    const double a = n(rng);
    j(r, 0) = a;
    j(r, 1) = -a;
    j(r, 2) = n(rng);
  }
  const InformationAnalysis an = AnalyseInformation(1000 * j, Names());
  EXPECT_FALSE(an.observability.observable);
  ASSERT_EQ(an.null_directions.size(), 1u);
  EXPECT_EQ(an.observability.unobservable[0],
            "camera z in the base and marker z on the flange are not separately observable (they move together)");
}

TEST(Observability, AMissingParameterIsNotObservable) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(10, 3);
  for (int r = 0; r < 10; ++r) j(r, 0) = r + 1, j(r, 1) = (r % 3) - 1.0;
  const InformationAnalysis an = AnalyseInformation(1000 * j, Names());
  ASSERT_EQ(an.observability.unobservable.size(), 1u);
  EXPECT_EQ(an.observability.unobservable[0], "camera rotation about the base's z is not observable");
}

TEST(Observability, WordsAndOptions) {
  EXPECT_EQ(DescribeNullDirection({"a", "b"}, {1, -1}),
            "a and b are not separately observable (they move in opposite directions)");
  EXPECT_EQ(DescribeNullDirection({"a", "b", "c"}, {1, 1, 1}), "a, b and c are not separately observable");
  ObservabilityOptions o;
  o.null_ratio = 0;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace grasp::calibrate
