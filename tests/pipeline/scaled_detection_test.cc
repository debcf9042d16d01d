// Detections on the objects found on the table (pipeline/scaled_detection.h, OnObjects): those that span their
// object first (SpansObject: the closing line's ends off it, with room for the fingers' tips, and no wider than the
// gripper opens), every object's best before any object's second, detections off the objects left out.
#include <gtest/gtest.h>

#include <grasp/core/math.h>
#include <grasp/pipeline/scaled_detection.h>

namespace grasp::pipeline {
namespace {

GraspRect Rect(double x, double y, double theta, double w, double score) {
  GraspRect r;
  r.x = x, r.y = y, r.theta = theta, r.w = w, r.h = 10, r.score = score;
  return r;
}

// Two objects: label 1 a 40 px wide bar (x 20..59, y 20..79), label 2 a 20 px square (x 100..119, y 20..39).
refine::TabletopSegmentation TwoObjects() {
  refine::TabletopSegmentation seg;
  seg.labels = cv::Mat(100, 160, CV_32S, cv::Scalar(0));
  seg.labels(cv::Rect(20, 20, 40, 60)).setTo(1);
  seg.labels(cv::Rect(100, 20, 20, 20)).setTo(2);
  return seg;
}

TEST(OnObjects, SpanningFirstRoundRobinAndOffObjectsLeftOut) {
  const refine::TabletopSegmentation seg = TwoObjects();
  // Closing along x (theta 0): 60 px spans the bar (ends at x 10 and 70), 20 px does not (30 and 50).
  const GraspRect bar_short = Rect(40, 50, 0, 20, 0.9), bar_wide = Rect(40, 50, 0, 60, 0.5),
                  bar_wide2 = Rect(40, 60, 0, 70, 0.4), square = Rect(110, 30, 0, 40, 0.6),
                  off = Rect(140, 80, 0, 30, 0.95);
  const SpanRule rule;  // 3 px beyond w/2, no width limit
  EXPECT_FALSE(SpansObject(bar_short, seg, 1, rule));
  EXPECT_TRUE(SpansObject(bar_wide, seg, 1, rule));
  // Turned a quarter (closing along the image's y): the bar's 60 px height is not spanned by 60 px from y 50.
  EXPECT_FALSE(SpansObject(Rect(40, 50, kPi / 2, 58, 0.5), seg, 1, rule));
  const std::vector<GraspRect> out = OnObjects({off, bar_short, square, bar_wide, bar_wide2}, seg, rule);
  ASSERT_EQ(out.size(), 4u);     // `off` left out
  EXPECT_EQ(out[0].score, 0.6);  // the first spanning detection (the square's),
  EXPECT_EQ(out[1].score, 0.5);  // the bar's first spanning one,
  EXPECT_EQ(out[2].score, 0.4);  // the bar's second (every object's first before any object's second),
  EXPECT_EQ(out[3].score, 0.9);  // and last the one that does not span its object, whatever its score.
  EXPECT_TRUE(OnObjects({off}, seg, rule).empty());
  // No wider than the gripper opens: 50 px at most, and the bar's two spanning detections come after the square's
  // and after the short one, with the others that do not span.
  const SpanRule narrow = SpanRuleFor(0.05, 1000);  // a 50 mm opening at 1000 px/m
  EXPECT_DOUBLE_EQ(narrow.max_width_px, 50);
  EXPECT_FALSE(SpansObject(bar_wide, seg, 1, narrow));
  EXPECT_TRUE(SpansObject(square, seg, 2, narrow));
  const std::vector<GraspRect> capped = OnObjects({bar_short, square, bar_wide}, seg, narrow);
  ASSERT_EQ(capped.size(), 3u);
  EXPECT_EQ(capped[0].score, 0.6);
  EXPECT_EQ(capped[1].score, 0.9);  // the bar's: round-robin over the detections that do not span, in score order
  EXPECT_EQ(capped[2].score, 0.5);
  EXPECT_DOUBLE_EQ(SpanRuleFor(0, 1000).max_width_px, 0);  // no opening given: no limit
}

// The fingers' tips need room: a handle 2 px beyond the line's end makes a detection that clears the object at
// exactly w/2 not span it once the tips' 3 px are checked.
TEST(SpansObject, TheFingersTipsNeedRoomBeyondHalfTheWidth) {
  refine::TabletopSegmentation seg = TwoObjects();
  seg.labels(cv::Rect(62, 45, 2, 11)).setTo(1);  // the bar's handle, x 62..63
  const GraspRect g = Rect(40, 50, 0, 42, 0.5);  // ends at x 19 and 61
  EXPECT_TRUE(SpansObject(g, seg, 1, SpanRule{0, 0}));
  EXPECT_FALSE(SpansObject(g, seg, 1, SpanRule{3, 0}));
}

}  // namespace
}  // namespace grasp::pipeline

// A frame that a caller fitted the table of once (grasp detect --camera): the scale and the objects from that plane
// are those that fitting it again inside gives.
namespace grasp::pipeline {
namespace {

TEST(SegmentFrame, AKnownPlaneGivesWhatFittingItAgainGives) {
  Intrinsics K;
  K.width = 320, K.height = 240, K.fx = K.fy = 400, K.cx = 159.5, K.cy = 119.5;
  cv::Mat depth(240, 320, CV_32F, cv::Scalar(0.6f));  // the table 0.6 m away, facing the camera
  depth(cv::Rect(140, 100, 40, 30)).setTo(0.55f);     // a 5 cm box on it
  depth(cv::Rect(60, 160, 16, 16)).setTo(0.57f);      // a 3 cm one
  depth(cv::Rect(250, 20, 6, 6)).setTo(0.0f);         // a hole
  const refine::TablePlaneResult table = refine::FitTablePlane(depth, K);
  const refine::TabletopSegmentation fitted = SegmentFrame(depth, DepthKind::kZ, K);
  const refine::TabletopSegmentation known = SegmentFrame(depth, DepthKind::kZ, K, {}, &table);
  ASSERT_EQ(fitted.objects.size(), 2u) << fitted.Summary();
  EXPECT_EQ(known.Summary(), fitted.Summary());
  EXPECT_EQ(cv::countNonZero(known.labels != fitted.labels), 0);
  EXPECT_EQ(known.LabelAt(160, 115), fitted.LabelAt(160, 115));
  EXPECT_NE(known.LabelAt(160, 115), 0);
  const DetectionScale a = ScaleForFrame(depth, K, 487, &table), b = ScaleForFrame(depth, K, 487);
  EXPECT_NEAR(*a.table_distance_m, 0.6, 1e-3);
  EXPECT_DOUBLE_EQ(a.factor, b.factor);
  EXPECT_EQ(a.how, b.how);
}

}  // namespace
}  // namespace grasp::pipeline
