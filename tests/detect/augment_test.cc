#include <grasp/detect/augment.h>

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/core/plot.h>
#include <grasp/detect/polygon.h>

namespace grasp {
namespace {

// A frame with one bright rotated rectangle drawn where its label says: after any augmentation the label must
// still sit on the bright pixels.
cv::Mat FrameWithRect(const GraspRect& r) {
  cv::Mat f(480, 640, CV_32FC3, cv::Scalar(0.2, 0.2, 0.5));
  const Corners c = ToCorners(r);
  std::vector<cv::Point> pts;
  for (const Vec2& p : c) pts.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
  cv::fillConvexPoly(f, pts, cv::Scalar(1, 1, 1));
  return f;
}

double MeanInside(const cv::Mat& img, const GraspRect& r) {
  cv::Mat mask = cv::Mat::zeros(img.size(), CV_8U);
  std::vector<cv::Point> pts;
  GraspRect shrunk = r;
  shrunk.w *= 0.7, shrunk.h *= 0.7;
  for (const Vec2& p : ToCorners(shrunk))
    pts.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
  cv::fillConvexPoly(mask, pts, 255);
  return cv::mean(img, mask)[0];
}

TEST(Augment, LabelsFollowTheImageUnderEveryTransform) {
  const GraspRect r{330, 250, 0.4, 60, 24, 1};
  const cv::Mat frame = FrameWithRect(r);
  AugmentOptions opt;
  opt.depth_noise = 0;
  std::mt19937_64 rng(7);
  int kept = 0;
  for (int i = 0; i < 40; ++i) {
    const TrainingView v = MakeTrainingView(frame, {r}, opt, &rng);
    ASSERT_EQ(v.image.rows, opt.input_px);
    ASSERT_EQ(v.image.type(), CV_32FC3);
    if (v.rects.empty()) continue;
    ++kept;
    const GraspRect& t = v.rects[0];
    EXPECT_GT(MeanInside(v.image, t), 0.95) << "view " << i;
    // Size scales with input_px / crop_px times the random scale.
    const double s = t.w / r.w;
    EXPECT_NEAR(t.h / r.h, s, 1e-6);
    EXPECT_GE(s, opt.scale_min * opt.input_px / opt.crop_px - 1e-9);
    EXPECT_LE(s, opt.scale_max * opt.input_px / opt.crop_px + 1e-9);
  }
  EXPECT_GT(kept, 30);
}

// Skipping a view takes exactly the draws making it would, with every option that changes them (flip, depth
// dropout, dropped or not, depth noise), so a data-parallel process's generator stays in step.
TEST(Augment, SkippingAViewDrawsWhatMakingItDraws) {
  const cv::Mat f = FrameWithRect({320, 240, 0.3, 80, 30, 1});
  for (const bool flip : {false, true})
    for (const double dropout : {0.0, 0.5})
      for (const double noise : {0.0, 0.01}) {
        AugmentOptions opt;
        opt.crop_px = 360, opt.input_px = 96, opt.flip = flip, opt.depth_dropout = dropout, opt.depth_noise = noise;
        for (uint64_t seed = 0; seed < 6; ++seed) {
          std::mt19937_64 made(seed), skipped(seed);
          MakeTrainingView(f, {}, opt, &made);
          SkipTrainingView(opt, &skipped);
          EXPECT_EQ(made(), skipped()) << flip << " " << dropout << " " << noise << " seed " << seed;
        }
      }
}

TEST(Augment, CropPlacementIgnoresTheLabels) {
  // The same random stream with labels far apart gives the same views: where the crop goes does not depend on
  // where the ground truth is.
  AugmentOptions opt;
  const cv::Mat frame(480, 640, CV_32FC3, cv::Scalar(0.3, 0.3, 0.5));
  std::mt19937_64 a(3), b(3);
  const TrainingView va = MakeTrainingView(frame, {{100, 100, 0, 30, 10, 1}}, opt, &a);
  const TrainingView vb = MakeTrainingView(frame, {{500, 400, 1, 30, 10, 1}}, opt, &b);
  EXPECT_EQ(cv::norm(va.image, vb.image, cv::NORM_INF), 0.0);
}

TEST(Augment, FlipMirrorsTheAngle) {
  AugmentOptions opt;
  opt.rotate_deg = 0, opt.scale_min = opt.scale_max = 1, opt.max_shift_px = 0, opt.depth_noise = 0;
  const GraspRect r{320, 240, 0.3, 40, 20, 1};
  const cv::Mat frame = FrameWithRect(r);
  std::mt19937_64 rng(0);
  bool saw_flip = false, saw_plain = false;
  for (int i = 0; i < 20; ++i) {
    const TrainingView v = MakeTrainingView(frame, {r}, opt, &rng);
    ASSERT_EQ(v.rects.size(), 1u);
    const double th = v.rects[0].theta;
    if (AngleDiffModPi(th, 0.3) < 1e-6)
      saw_plain = true;
    else if (AngleDiffModPi(th, kPi - 0.3) < 1e-6)
      saw_flip = true;
    else
      ADD_FAILURE() << "unexpected angle " << th;
  }
  EXPECT_TRUE(saw_flip && saw_plain);
}

TEST(Augment, WholeFrameInputKeepsTheTrainingScaleAndPadsToTheStride) {
  AugmentOptions opt;  // 360 -> 320
  const FrameInput in = FrameToInput(cv::Mat(480, 640, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5)), opt, 32);
  EXPECT_NEAR(in.scale, 320.0 / 360.0, 1e-12);
  EXPECT_EQ(in.image.cols, 576);  // 569 padded
  EXPECT_EQ(in.image.rows, 448);  // 427 padded
}

// A pre-cut view (the supplement): what falls outside it is "no image" (R = G = 0, D = 0.5), not its replicated
// border, and the crop centre moves at most the view source's shift.
TEST(Augment, PreCutViewsFillOutsideWithNoImage) {
  cv::Mat view(100, 100, CV_32FC3, cv::Scalar(0.9, 0.8, 0.5));
  AugmentOptions o;
  o.crop_px = 200, o.input_px = 200, o.rotate_deg = 0, o.scale_min = o.scale_max = 1, o.flip = false;
  o.depth_noise = 0;
  std::mt19937_64 rng(1);
  ViewSource src;
  src.fill_no_image = true, src.max_shift_px = 0;
  const TrainingView v = MakeTrainingView(view, {}, o, &rng, src);
  const cv::Vec3f corner = v.image.at<cv::Vec3f>(5, 5), centre = v.image.at<cv::Vec3f>(100, 100);
  EXPECT_FLOAT_EQ(corner[0], 0.f);
  EXPECT_FLOAT_EQ(corner[1], 0.f);
  EXPECT_FLOAT_EQ(corner[2], kNoImageDepth);
  EXPECT_NEAR(centre[0], 0.9f, 1e-6);
  // A whole frame (the default) replicates its border instead.
  const TrainingView w = MakeTrainingView(view, {}, o, &rng);
  EXPECT_NEAR(w.image.at<cv::Vec3f>(5, 5)[0], 0.9f, 1e-6);
}

TEST(Augment, DepthDropoutSetsTheWholeDepthChannelToNoDepth) {
  const GraspRect r{320, 240, 0.3, 60, 20};
  const cv::Mat f = FrameWithRect(r);
  AugmentOptions o;
  o.depth_dropout = 1.0;
  std::mt19937_64 rng(2);
  const TrainingView v = MakeTrainingView(f, {r}, o, &rng);
  std::vector<cv::Mat> ch;
  cv::split(v.image, ch);
  double lo, hi;
  cv::minMaxLoc(ch[2], &lo, &hi);
  EXPECT_FLOAT_EQ(static_cast<float>(lo), kNoImageDepth);
  EXPECT_FLOAT_EQ(static_cast<float>(hi), kNoImageDepth);
  cv::minMaxLoc(ch[0], &lo, &hi);
  EXPECT_GT(hi, 0.9);  // colour untouched
  o.depth_dropout = 1.5;
  EXPECT_THROW(o.Check(), InputError);
}

TEST(Augment, OptionsAreChecked) {
  AugmentOptions o;
  o.scale_min = 2, o.scale_max = 1;
  EXPECT_THROW(o.Check(), InputError);
}

TEST(Plot, DrawsSeriesAndRejectsRaggedOnes) {
  const cv::Mat img = DrawLinePlot({{"a", {1, 2, 3}, {10, 50, 90}}, {"b", {1, 2}, {20, 30}}});
  EXPECT_EQ(img.cols, 800);
  EXPECT_LT(cv::mean(img)[0], 255.0);  // something was drawn
  EXPECT_THROW(DrawLinePlot({{"bad", {1, 2}, {1}}}), InputError);
}

}  // namespace
}  // namespace grasp
