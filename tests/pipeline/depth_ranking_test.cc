// The ranking with the depth (pipeline/depth_ranking.h) and the one detection chain without a camera file
// (pipeline/detect_frame.h): an object's extent along a detection's closing line, the centre's offset in it, its
// narrowest extent through the centre, the penalties and the order they give; DetectFrame with a camera (the depth
// reorders, the ablation keeps the detector's order), with a dataset's camera (no resize), without a camera (the
// detector's ranking) and on a frame without depth.
#include <gtest/gtest.h>

#include <grasp/core/math.h>
#include <grasp/pipeline/depth_ranking.h>
#include <grasp/pipeline/detect_frame.h>

namespace grasp::pipeline {
namespace {

GraspRect Rect(double x, double y, double theta, double w, double score) {
  GraspRect r;
  r.x = x, r.y = y, r.theta = theta, r.w = w, r.h = 10, r.score = score;
  return r;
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
