#include <grasp/core/math.h>
#include <grasp/detect/metric.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/detect/polygon.h>

namespace grasp {
namespace {

TEST(CornellMetric, TwoToOneRectangleTurnedByTwentyNineDegreesPasses) {
  const GraspRect gt{200, 150, 20 * kDeg, 60, 30};
  const std::vector<LabelledGrasp> truth = {MakeLabelled(gt)};
  MetricOptions opt;
  opt.iou_threshold = 0.25;
  GraspRect p = gt;
  p.theta = gt.theta + 29 * kDeg;
  EXPECT_GT(RectIoU(p, gt), 0.25);  // the IoU criterion holds, so only the angle decides
  EXPECT_TRUE(IsCorrectGrasp(p, truth, opt));
  p.theta = gt.theta + 31 * kDeg;
  EXPECT_GT(RectIoU(p, gt), 0.25);
  EXPECT_FALSE(IsCorrectGrasp(p, truth, opt));
  // Both ways round, and across the 0/180 wrap.
  p.theta = WrapAngle(gt.theta - 29 * kDeg);
  EXPECT_TRUE(IsCorrectGrasp(p, truth, opt));
  p.theta = WrapAngle(gt.theta - 31 * kDeg);
  EXPECT_FALSE(IsCorrectGrasp(p, truth, opt));
}

TEST(CornellMetric, AngleModuloPi) {
  const GraspRect gt{0, 0, 5 * kDeg, 60, 30};
  GraspRect p = gt;
  p.theta = 175 * kDeg;  // 10 degrees from gt across the wrap
  EXPECT_TRUE(IsCorrectGrasp(p, {MakeLabelled(gt)}, {}));
}

TEST(CornellMetric, IoUThresholdIsStrict) {
  // Same angle; shifted along x so that IoU is exactly 1/3: overlap (60 - d) * 30 with d = 30.
  const GraspRect gt{0, 0, 0, 60, 30};
  GraspRect p = gt;
  p.x = 30;
  EXPECT_NEAR(RectIoU(p, gt), 1.0 / 3.0, 1e-12);
  MetricOptions opt;
  opt.iou_threshold = 0.30;
  EXPECT_TRUE(IsCorrectGrasp(p, {MakeLabelled(gt)}, opt));
  opt.iou_threshold = 0.35;
  EXPECT_FALSE(IsCorrectGrasp(p, {MakeLabelled(gt)}, opt));
}

TEST(CornellMetric, MatchesAnyTruthRectangle) {
  const std::vector<LabelledGrasp> truth = {MakeLabelled(GraspRect{0, 0, 0, 60, 30}),
                                            MakeLabelled(GraspRect{300, 300, 1.0, 60, 30})};
  EXPECT_TRUE(IsCorrectGrasp(GraspRect{301, 299, 1.05, 58, 31}, truth, {}));
  EXPECT_FALSE(IsCorrectGrasp(GraspRect{150, 150, 1.0, 60, 30}, truth, {}));
}

TEST(CornellMetric, UsesLabelledPolygonNotRefit) {
  // A slightly skewed labelled quadrilateral: the IoU is against the polygon as labelled.
  Corners c = {Vec2(0, 0), Vec2(60, 0), Vec2(62, 30), Vec2(2, 30)};
  const LabelledGrasp t = MakeLabelled(c);
  const GraspRect p{31, 15, 0, 60, 30};
  EXPECT_NEAR(BestMatchingIoU(p, {t}, {}), ConvexIoU(ToPolygon(ToCorners(p)), ToPolygon(c)), 1e-12);
}

}  // namespace
}  // namespace grasp
