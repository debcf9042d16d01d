#include <grasp/refine/depth_geometry.h>

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/sim/synth.h>
#include "tests/synth_fixtures.h"

namespace grasp::refine {
namespace {

using Eigen::Vector3d;

struct BoxScene {
  sim::SynthScene scene;
  sim::RenderedScene r;
  double box_height = 0.03;
};

// A 60 x 18 x 30 mm box under a camera 0.5 m up, tilted by 8 degrees, with the sensor model's noise and holes.
BoxScene MakeBoxScene() {
  BoxScene b;
  b.scene = test::CameraAboveTable(0.5, 8 * kPi / 180, Vector3d(1, 1, 0), 0.02, -0.01);
  b.scene.seed = 9;
  b.scene.objects.push_back(test::BoxOnTable(0.06, 0.018, b.box_height, 0.7, 0.03, -0.04));
  const sim::SynthScene& s = b.scene;
  b.r = sim::RenderScene(s, sim::SynthOptions{});
  return b;
}

double Deg(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / kPi;
}

TEST(DepthGeometry, TablePlaneAndHeights) {
  const BoxScene b = MakeBoxScene();
  const Intrinsics& K = b.scene.intrinsics;
  const TablePlaneResult t = FitTablePlane(b.r.depth_m, K);
  const Vector3d up_in_camera = b.scene.table_from_camera.linear().transpose() * Vector3d::UnitZ();
  EXPECT_LT(Deg(t.plane.normal, up_in_camera), 0.2);
  // The camera is 0.5 m above the table: the plane passes 0.5 m from the camera centre.
  EXPECT_NEAR(t.plane.offset_m, 0.5, 0.001);
  EXPECT_GT(t.inlier_fraction, 0.8);
  EXPECT_LT(t.rms_m, 0.0015);
  const cv::Mat h = HeightAboveTable(b.r.depth_m, K, t.plane);
  std::vector<float> top;
  for (int v = 0; v < h.rows; ++v)
    for (int u = 0; u < h.cols; ++u)
      if (b.r.object_index.at<int>(v, u) == 0 && b.r.depth_m.at<float>(v, u) > 0 &&
          std::fabs(b.r.depth_true_m.at<float>(v, u) - b.r.depth_true_m.at<float>(240, 320)) < 1 &&
          h.at<float>(v, u) > 0.02)
        top.push_back(h.at<float>(v, u));
  ASSERT_GT(top.size(), 300u);
  std::nth_element(top.begin(), top.begin() + top.size() / 2, top.end());
  EXPECT_NEAR(top[top.size() / 2], b.box_height, 0.001);
}

TEST(DepthGeometry, NoTableIsAnError) {
  cv::Mat z(120, 160, CV_32F);
  cv::randu(z, 0.3, 1.5);  // no plane holds 20 % of these points
  EXPECT_THROW(FitTablePlane(z, Intrinsics{150, 150, 80, 60, 160, 120}), InputError);
}

TEST(DepthGeometry, HoleFillingNeitherCrashesNorBiases) {
  const BoxScene b = MakeBoxScene();
  cv::Mat holes;
  const cv::Mat filled = FillHoles(b.r.depth_m, &holes);
  EXPECT_EQ(cv::countNonZero(filled <= 0), 0);
  const int n_holes = cv::countNonZero(holes);
  ASSERT_GT(n_holes, 500);  // the sensor model leaves shadows and dropouts
  // Filled values are near the truth: the median error stays at the noise level.
  std::vector<float> err;
  for (int v = 0; v < holes.rows; ++v)
    for (int u = 0; u < holes.cols; ++u)
      if (holes.at<uchar>(v, u)) err.push_back(filled.at<float>(v, u) - b.r.depth_true_m.at<float>(v, u));
  std::vector<float> abs_err(err.size());
  std::transform(err.begin(), err.end(), abs_err.begin(), [](float e) { return std::fabs(e); });
  std::nth_element(abs_err.begin(), abs_err.begin() + abs_err.size() / 2, abs_err.end());
  EXPECT_LT(abs_err[abs_err.size() / 2], 0.002);
  double mean = 0;
  for (float e : err) mean += e;
  mean /= err.size();
  EXPECT_LT(std::fabs(mean), 0.003);  // no systematic bias
  // An image without any valid pixel is refused, not filled with zeros.
  EXPECT_THROW(FillHoles(cv::Mat::zeros(10, 10, CV_32F)), InputError);
}

TEST(DepthGeometry, NormalsOfTableAndBoxTop) {
  const BoxScene b = MakeBoxScene();
  const Intrinsics& K = b.scene.intrinsics;
  const cv::Mat z = SmoothDepth(FillHoles(b.r.depth_m), 2.0, 0.004);
  const cv::Mat n = ComputeNormals(z, K);
  const Vector3d up = b.scene.table_from_camera.linear().transpose() * Vector3d::UnitZ();
  std::vector<double> table_err, top_err;
  for (int v = 5; v < n.rows - 5; v += 3)
    for (int u = 5; u < n.cols - 5; u += 3) {
      const cv::Vec3f c = n.at<cv::Vec3f>(v, u);
      const Vector3d nn(c[0], c[1], c[2]);
      if (nn.norm() < 0.5) continue;
      // Away from the box's outline by a few pixels on both sides.
      bool interior = true;
      for (int dv = -4; dv <= 4 && interior; dv += 4)
        for (int du = -4; du <= 4 && interior; du += 4)
          interior = b.r.object_index.at<int>(v + dv, u + du) == b.r.object_index.at<int>(v, u);
      if (!interior) continue;
      (b.r.object_index.at<int>(v, u) < 0 ? table_err : top_err).push_back(Deg(nn, up));
    }
  ASSERT_GT(top_err.size(), 20u);
  std::nth_element(table_err.begin(), table_err.begin() + table_err.size() / 2, table_err.end());
  std::nth_element(top_err.begin(), top_err.begin() + top_err.size() / 2, top_err.end());
  // Noise-limited: 1 mm depth noise over a 7 x 7 window (about 6 mm across) leaves a few degrees.
  EXPECT_LT(table_err[table_err.size() / 2], 3.5);
  EXPECT_LT(top_err[top_err.size() / 2], 4.5);
}

TEST(DepthGeometry, EdgesOutlineTheBoxAndDistanceIsExact) {
  const BoxScene b = MakeBoxScene();
  const cv::Mat e = DepthEdges(b.r.depth_true_m);
  int on_box = 0, total = 0;
  for (int v = 0; v < e.rows; ++v)
    for (int u = 0; u < e.cols; ++u)
      if (e.at<uchar>(v, u)) {
        ++total;
        on_box += b.r.object_index.at<int>(v, u) == 0;
      }
  EXPECT_GT(total, 80);      // the box's outline against the table is about 150 px long
  EXPECT_EQ(on_box, total);  // every edge pixel is on the nearer side: the box
  cv::Mat one = cv::Mat::zeros(50, 50, CV_8U);
  one.at<uchar>(20, 10) = 255;
  const cv::Mat d = EdgeDistance(one);
  EXPECT_FLOAT_EQ(d.at<float>(20, 10), 0.f);
  EXPECT_NEAR(d.at<float>(20, 30), 20.f, 1e-3);
  EXPECT_NEAR(d.at<float>(24, 13), 5.f, 1e-3);
}

TEST(DepthGeometry, RangeToZ) {
  const Intrinsics K = Intrinsics::NominalKinect();
  cv::Mat z(K.height, K.width, CV_32F, cv::Scalar(0.8f)), range(z.size(), CV_32F);
  for (int v = 0; v < z.rows; ++v)
    for (int u = 0; u < z.cols; ++u) range.at<float>(v, u) = static_cast<float>(K.BackProject(u, v, 0.8).norm());
  range.at<float>(3, 3) = 0;
  const cv::Mat back = ToZDepth(range, DepthKind::kRange, K);
  EXPECT_NEAR(back.at<float>(0, 0), 0.8f, 1e-6);
  EXPECT_NEAR(back.at<float>(479, 639), 0.8f, 1e-6);
  EXPECT_EQ(back.at<float>(3, 3), 0.f);
  EXPECT_THROW(ToZDepth(range, DepthKind::kUnknown, K), InputError);
}

// A range image of a tilted table with objects, rendered through intrinsics that differ from the starting ones by
// 15 % in focal length and 30 px in principal point: the fit finds the intrinsics that flatten the table.
cv::Mat RangeImage(const sim::SynthScene& s, const cv::Mat& z) {
  cv::Mat r(z.size(), CV_32F, cv::Scalar(0));
  for (int v = 0; v < z.rows; ++v)
    for (int u = 0; u < z.cols; ++u)
      if (z.at<float>(v, u) > 0)
        r.at<float>(v, u) = static_cast<float>(s.intrinsics.BackProject(u, v, z.at<float>(v, u)).norm());
  return r;
}

TEST(DepthGeometry, RangeIntrinsicsFlattenTheTable) {
  std::vector<cv::Mat> images;
  sim::SynthScene s;
  for (int k = 0; k < 3; ++k) {
    s = test::CameraAboveTable(0.7, (25 + 5 * k) * kPi / 180, Vector3d(1, 0.2 * k, 0));
    s.intrinsics = Intrinsics{520, 520, 350, 220, 640, 480};
    s.seed = 30 + k;
    s.objects.push_back(test::BoxOnTable(0.06, 0.03, 0.04, 0.3 * k, 0.0, 0.25));
    images.push_back(RangeImage(s, sim::RenderScene(s, sim::SynthOptions{}).depth_m));
  }
  const Intrinsics start{600, 600, 320, 240, 640, 480};
  const RangeIntrinsicsFit one = FitRangeIntrinsics(images[0], start);
  EXPECT_TRUE(one.Improved());
  EXPECT_GT(one.within_after, 0.9);
  EXPECT_LT(one.median_residual_after_m, 0.002);
  EXPECT_GT(one.median_residual_before_m, 2 * one.median_residual_after_m);
  EXPECT_NEAR(one.intrinsics.fx, 520, 10);
  EXPECT_NEAR(one.intrinsics.cx, 350, 10);
  EXPECT_NEAR(one.intrinsics.cy, 220, 10);
  // The table the fit returns is the scene's: 0.7 m from the camera along its up direction.
  const Vector3d up_in_camera = s.table_from_camera.linear().transpose() * Vector3d::UnitZ();
  const DatasetRangeIntrinsics all = EstimateDatasetRangeIntrinsics(images, start);
  EXPECT_EQ(all.used, 3);
  EXPECT_NEAR(all.intrinsics.fx, 520, 8);
  EXPECT_NEAR(all.intrinsics.cx, 350, 8);
  EXPECT_NEAR(all.intrinsics.cy, 220, 8);
  EXPECT_LT(Deg(all.fits[2].table.normal, up_in_camera), 1.0);
  EXPECT_NEAR(all.fits[2].table.offset_m, 0.7, 0.01);
}

TEST(DepthGeometry, RangeIntrinsicsWithoutATableAreAnError) {
  cv::Mat noise(480, 640, CV_32F);
  cv::randu(noise, 0.5, 2.0);
  EXPECT_THROW(FitRangeIntrinsics(noise, Intrinsics::NominalKinect()), InputError);
  EXPECT_THROW(EstimateDatasetRangeIntrinsics({}, Intrinsics::NominalKinect()), InputError);
}

}  // namespace
}  // namespace grasp::refine
