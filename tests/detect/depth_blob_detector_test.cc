#include <grasp/detect/depth_blob_detector.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/sim/synth.h>
#include "tests/synth_fixtures.h"
#include "tests/test_util.h"

namespace grasp {
namespace {

using Eigen::Vector3d;

TEST(DepthBlob, FindsABoxAndClosesAcrossItsNarrowSide) {
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.1);  // tilted
  const double yaw = 0.6;
  s.objects.push_back(test::BoxOnTable(0.07, 0.018, 0.025, yaw, 0.01, -0.02));
  sim::SynthOptions opt;
  s.seed = 3;
  const sim::RenderedScene r = sim::RenderScene(s, opt);
  const DepthBlobResult res = DetectDepthBlobs(r.depth_m);
  ASSERT_FALSE(res.grasps.empty());
  EXPECT_LT(res.surface_rms_m, 0.003);
  const GraspRect& g = res.grasps[0];
  // The top face's centre, seen through the camera.
  const Vector3d top(0.01, -0.02, 0.025);
  const Eigen::Vector2d c = s.intrinsics.Project(s.table_from_camera.inverse() * top);
  EXPECT_LT((Eigen::Vector2d(g.x, g.y) - c).norm(), 4.0);  // the blob includes the box's visible side
  // Closing across the 18 mm width: in the image, the across direction of the box.
  const Vector3d across(-std::sin(yaw), std::cos(yaw), 0);
  const Eigen::Vector2d a = s.intrinsics.Project(s.table_from_camera.inverse() * (top + 0.01 * across)) - c;
  EXPECT_LT(AngleDiffModPi(g.theta, WrapAngle(std::atan2(-a.y(), a.x()))), 8 * kPi / 180);
}

TEST(DepthBlob, RefusesAnEmptyDepth) { EXPECT_THROW(DetectDepthBlobs(cv::Mat::zeros(480, 640, CV_32F)), InputError); }

}  // namespace
}  // namespace grasp
