// Detections on the objects found on the table (pipeline/scaled_detection.h, OnObjects): those that span their
// object first (SpansObject: the closing line's ends off it, with room for the fingers' tips, and no wider than the
// gripper opens), every object's best before any object's second, detections off the objects left out. The ranking
// with the depth (pipeline/depth_ranking.h): an object's extent along a detection's closing line, the centre's
// offset in it, its narrowest extent through the centre, the penalties and the order they give. The one detection
// chain (pipeline/detect_frame.h): with a camera (the depth reorders, the ablation keeps the detector's order), with
// a dataset's camera (no resize), without a camera (the detector's ranking, the pyramid, a given scale) and on a
// frame without depth.
#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/pipeline/depth_ranking.h>
#include <grasp/pipeline/detect_frame.h>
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

// One bar, 60 px along x (x 70..129) and 20 px along y (y 90..109), label 1.
refine::TabletopSegmentation Bar() {
  refine::TabletopSegmentation seg;
  seg.labels = cv::Mat(200, 200, CV_32S, cv::Scalar(0));
  seg.labels(cv::Rect(70, 90, 60, 20)).setTo(1);
  return seg;
}

TEST(DepthRanking, MeasuresTheObjectAlongTheClosingLineAndThroughTheCentre) {
  const refine::TabletopSegmentation seg = Bar();
  DepthRankOptions opt;
  opt.w_loose = opt.w_centre = opt.w_wide = 1;
  // Across the bar (closing along y, theta 90 degrees), centred: it fills 20 of 40 px, narrowest there.
  const DepthFeatures across = MeasureOnObject(Rect(99.5, 99.5, kPi / 2, 40, 0.6), seg, opt);
  EXPECT_EQ(across.label, 1);
  EXPECT_NEAR(across.extent_px, 20, 1.01);
  EXPECT_NEAR(across.offset_px, 0, 0.51);
  EXPECT_NEAR(across.narrowest_px, 20, 1.01);
  EXPECT_DOUBLE_EQ(across.loose, 0);  // 0.5 of the opening, more than loose_below
  EXPECT_LT(across.off_centre, 0.06);
  EXPECT_DOUBLE_EQ(across.wide, 0);
  EXPECT_NEAR(across.score, 0.6, 0.06);
  // Along the bar (theta 0), 80 px wide: 60 px of object, three times its narrowest extent: wide is 1.
  const DepthFeatures along = MeasureOnObject(Rect(99.5, 99.5, 0, 80, 0.9), seg, opt);
  EXPECT_NEAR(along.extent_px, 60, 1.01);
  EXPECT_DOUBLE_EQ(along.wide, 1);
  EXPECT_NEAR(along.score, 0.9 - 1, 0.06);
  // Across, 10 px off the middle of the bar's length: still centred across it. Off-centre along the closing line
  // (5 px of the 10 px half-extent): off_centre 0.5.
  EXPECT_LT(MeasureOnObject(Rect(89.5, 99.5, kPi / 2, 40, 0.6), seg, opt).off_centre, 0.06);
  EXPECT_NEAR(MeasureOnObject(Rect(99.5, 104.5, kPi / 2, 40, 0.6), seg, opt).off_centre, 0.5, 0.06);
  // A wide opening across the 20 px: fill 20 / 100 = 0.2, loose (0.45 - 0.2) / 0.45.
  EXPECT_NEAR(MeasureOnObject(Rect(99.5, 99.5, kPi / 2, 100, 0.6), seg, opt).loose, (0.45 - 0.2) / 0.45, 0.03);
  // Off every object: label 0 and the weights' whole sum off the score.
  const DepthFeatures off = MeasureOnObject(Rect(20, 20, 0, 40, 0.7), seg, opt);
  EXPECT_EQ(off.label, 0);
  EXPECT_NEAR(off.score, 0.7 - 3, 1e-12);
}

TEST(DepthRanking, TheDepthReordersAndZeroWeightsKeepTheDetectorsOrder) {
  const refine::TabletopSegmentation seg = Bar();
  const std::vector<GraspRect> ranked = {Rect(99.5, 99.5, 0, 80, 0.9), Rect(99.5, 99.5, kPi / 2, 40, 0.6)};
  std::vector<DepthFeatures> f;
  const std::vector<GraspRect> sorted = SortByDepth(ranked, seg, DepthRankOptions{}, &f);
  ASSERT_EQ(sorted.size(), 2u);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_DOUBLE_EQ(sorted[0].theta, kPi / 2);  // 0.6 against 0.9 - 0.5 (wide)
  EXPECT_GT(f[0].score, f[1].score);
  DepthRankOptions zero;
  zero.w_loose = zero.w_centre = zero.w_wide = 0;
  const std::vector<GraspRect> same = SortByDepth(ranked, seg, zero);
  EXPECT_DOUBLE_EQ(same[0].theta, 0);
  // A gap of two pixels of missing object does not end it; three do.
  refine::TabletopSegmentation cut = Bar();
  cut.labels(cv::Rect(110, 90, 2, 20)).setTo(0);
  EXPECT_NEAR(MeasureOnObject(Rect(99.5, 99.5, 0, 80, 1), cut, zero).extent_px, 60, 1.01);
  cut.labels(cv::Rect(110, 90, 3, 20)).setTo(0);
  EXPECT_NEAR(MeasureOnObject(Rect(99.5, 99.5, 0, 80, 1), cut, zero).extent_px, 40.5, 1.51);
}

// A 320 x 240 frame of a table 0.7 m away and a 30 x 90 px box 4 cm tall on it; the detector proposes a rectangle
// along the box (the higher score) and one across it.
struct BoxFrame {
  cv::Mat bgr = cv::Mat(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::Mat depth = cv::Mat(240, 320, CV_32F, cv::Scalar(0.7f));
  BoxFrame() { depth(cv::Rect(145, 75, 30, 90)).setTo(0.66f); }
};
FrameDetector TwoProposals() {
  return [](const cv::Mat&, const cv::Mat&) {
    return std::vector<GraspRect>{Rect(159.5, 119.5, kPi / 2, 130, 0.9), Rect(159.5, 119.5, 0, 50, 0.7)};
  };
}

TEST(DetectFrame, TheDepthRanksTheDetectionsOnTheObjects) {
  const BoxFrame f;
  FrameDetectOptions opt;
  opt.max_opening_m = 0.4;  // both rectangles within the opening (171 px at 428 px per metre)
  opt.depth_ranking = true;
  FrameCamera camera;
  camera.K.width = 320, camera.K.height = 240, camera.K.fx = camera.K.fy = 300, camera.K.cx = 159.5,
  camera.K.cy = 119.5;
  const FrameDetection d = DetectFrame(TwoProposals(), f.bgr, f.depth, &camera, opt);
  ASSERT_TRUE(d.objects) << d.no_objects;
  EXPECT_EQ(d.objects->objects.size(), 1u) << d.objects->Summary();
  ASSERT_EQ(d.ranked.size(), 2u);
  EXPECT_DOUBLE_EQ(d.ranked[0].theta, 0);  // across the box, although the detector scored it lower
  ASSERT_EQ(d.ranked_depth.size(), 2u);
  EXPECT_TRUE(d.ranked_depth[0].spans);
  EXPECT_NEAR(d.ranked_depth[0].extent_px, 30, 2.01);
  const ImagePredictions p = FramePredictions("box", d, 0.25);
  ASSERT_EQ(p.grasps.size(), 2u);
  ASSERT_TRUE(p.grasps[0].depth_rank);
  EXPECT_TRUE(p.grasps[0].depth_rank->spans);
  EXPECT_EQ(p.grasps[0].depth_rank->object, d.ranked_depth[0].label);
  // The ablation: the detector's order on the object, no depth record.
  opt.depth_ranking = false;
  const FrameDetection plain = DetectFrame(TwoProposals(), f.bgr, f.depth, &camera, opt);
  ASSERT_EQ(plain.ranked.size(), 2u);
  EXPECT_DOUBLE_EQ(plain.ranked[0].theta, kPi / 2);
  EXPECT_TRUE(plain.ranked_depth.empty());
  EXPECT_FALSE(FramePredictions("box", plain, 0.25).grasps[0].depth_rank);
  // A dataset's camera (its intrinsics.json) finds the objects too, but searches the frame as it comes.
  FrameDetectOptions scaled = opt;
  scaled.depth_ranking = true;
  scaled.model_px_per_m = 2000;  // would resize a camera file's frame by about 2000 / (300 / 0.7)
  const FrameDetection as_dataset = DetectFrame(TwoProposals(), f.bgr, f.depth, nullptr, scaled, nullptr, &camera);
  EXPECT_DOUBLE_EQ(as_dataset.scale.factor, 1);
  ASSERT_TRUE(as_dataset.objects);
  EXPECT_DOUBLE_EQ(as_dataset.ranked[0].theta, 0);
  EXPECT_GT(DetectFrame(TwoProposals(), f.bgr, f.depth, &camera, scaled).scale.factor, 1.5);
  // ... and only for frames of its size.
  FrameCamera other = camera;
  other.K.width = 640;
  EXPECT_FALSE(DetectFrame(TwoProposals(), f.bgr, f.depth, nullptr, opt, nullptr, &other).objects);
}

TEST(DetectFrame, WithoutACameraTheDetectorsRankingIsKeptAndSaidSo) {
  const BoxFrame f;
  FrameDetectOptions opt;
  EXPECT_EQ(opt.pyramid, (std::vector<double>{0.5, 0.71, 1, 1.41}));  // the default: a pyramid
  opt.pyramid = {1};                                                  // one level: the frame as it comes
  opt.keep = 1;
  const FrameDetection d = DetectFrame(TwoProposals(), f.bgr, f.depth, nullptr, opt);
  EXPECT_FALSE(d.objects);
  EXPECT_EQ(d.no_objects, "no camera file");
  EXPECT_DOUBLE_EQ(d.scale.factor, 1);
  EXPECT_DOUBLE_EQ(d.span.max_width_px, 0);
  ASSERT_EQ(d.ranked.size(), 1u);  // --keep
  EXPECT_DOUBLE_EQ(d.ranked[0].score, 0.9);
  EXPECT_EQ(d.detected.size(), 2u);
}

// A detector that knows objects at one size only: it finds a 20 px rectangle at the frame's middle, most confident
// when the frame is 160 px wide (the scale it was "trained" at).
FrameDetector TrainedAt160() {
  return [](const cv::Mat&, const cv::Mat& depth) {
    const double score = 0.9 - 0.3 * std::abs(std::log2(depth.cols / 160.0));
    return std::vector<GraspRect>{Rect(0.5 * depth.cols - 0.5, 0.5 * depth.rows - 0.5, 0.3, 20, score)};
  };
}

TEST(DetectFrame, WithoutACameraAPyramidFindsTheScaleAndTheGivenScaleWins) {
  const BoxFrame f;  // 320 px wide
  FrameDetectOptions opt;
  opt.pyramid = {0.5, 1, 2};
  opt.pyramid_prior = 0.05;
  const FrameDetection d = DetectFrame(TrainedAt160(), f.bgr, f.depth, nullptr, opt);
  EXPECT_DOUBLE_EQ(d.scale.factor, 0.5);
  ASSERT_FALSE(d.ranked.empty());
  // The half-size level's rectangle in the frame's pixels: twice as wide, at the frame's middle; its score the
  // confidence less the prior of one octave.
  EXPECT_NEAR(d.ranked[0].w, 40, 1e-9);
  EXPECT_NEAR(d.ranked[0].x, 159.5, 1e-9);
  EXPECT_NEAR(d.ranked[0].score, 0.9 - 0.05, 1e-9);
  // The other levels' rectangles (a quarter of its area or less: not duplicates) follow, by their scores.
  ASSERT_EQ(d.ranked.size(), 3u);
  EXPECT_NEAR(d.ranked[1].score, 0.9 - 0.3, 1e-9);  // the frame's own level
  EXPECT_NEAR(d.ranked[2].score, 0.9 - 0.6 - 0.05, 1e-9);
  // Levels past the largest side are left out (the 320 px frame at 2: 640 px), said.
  opt.pyramid_max_side_px = 400;
  const FrameDetection capped = DetectFrame(TrainedAt160(), f.bgr, f.depth, nullptr, opt);
  EXPECT_EQ(capped.ranked.size(), 2u);
  EXPECT_NE(capped.scale.how.find("1 level(s) past 400 px left out"), std::string::npos) << capped.scale.how;
  opt.pyramid_max_side_px = 2048;
  // A prior strong enough keeps the frame's own scale.
  opt.pyramid_prior = 0.5;
  EXPECT_DOUBLE_EQ(DetectFrame(TrainedAt160(), f.bgr, f.depth, nullptr, opt).scale.factor, 1);
  // --scale and --px-per-m override the pyramid; they exclude each other; --px-per-m needs the model's scale.
  opt.scale = 2;
  const FrameDetection given = DetectFrame(TrainedAt160(), f.bgr, f.depth, nullptr, opt);
  EXPECT_DOUBLE_EQ(given.scale.factor, 2);
  EXPECT_EQ(given.scale.how, "--scale 2");
  EXPECT_NEAR(given.ranked[0].w, 10, 1e-9);
  opt.frame_px_per_m = 1000;
  EXPECT_THROW(DetectFrame(TrainedAt160(), f.bgr, f.depth, nullptr, opt), InputError);
  opt.scale = 0;
  EXPECT_THROW(DetectFrame(TrainedAt160(), f.bgr, f.depth, nullptr, opt), InputError);  // no model scale
  opt.model_px_per_m = 500;
  EXPECT_DOUBLE_EQ(DetectFrame(TrainedAt160(), f.bgr, f.depth, nullptr, opt).scale.factor, 0.5);
}

TEST(DetectFrame, AFrameWithoutDepthKeepsTheDetectorsRankingAndSaysWhy) {
  const BoxFrame f;
  const cv::Mat none(240, 320, CV_32F, cv::Scalar(0));
  FrameCamera camera;
  camera.K.width = 320, camera.K.height = 240, camera.K.fx = camera.K.fy = 300, camera.K.cx = 159.5,
  camera.K.cy = 119.5;
  const FrameDetection d = DetectFrame(TwoProposals(), f.bgr, none, &camera, FrameDetectOptions{});
  EXPECT_FALSE(d.objects);
  EXPECT_EQ(d.no_objects, "the frame has no depth");
  ASSERT_EQ(d.ranked.size(), 2u);
  EXPECT_DOUBLE_EQ(d.ranked[0].score, 0.9);
}

}  // namespace
}  // namespace grasp::pipeline
