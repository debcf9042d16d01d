#include "detect/depth_blob_detector.h"

#include <cmath>

#include <gtest/gtest.h>

#include "detect/io_util.h"
#include "detect/synth.h"
#include "tests/test_util.h"

namespace grasp {
namespace {

using Eigen::Vector3d;

TEST(DepthBlob, FindsABoxAndClosesAcrossItsNarrowSide) {
  SynthScene s;
  s.id = "pcd5000";
  s.intrinsics = Intrinsics::RealSenseD435();
  Eigen::Matrix3d R;
  R.col(0) = Vector3d(1, 0, 0);
  R.col(1) = Vector3d(0, -1, 0);
  R.col(2) = Vector3d(0, 0, -1);
  s.table_from_camera.linear() = Eigen::AngleAxisd(0.1, Vector3d::UnitX()).toRotationMatrix() * R;  // tilted
  s.table_from_camera.translation() = Vector3d(0, 0, 0.5);
  SynthObject o;
  o.kind = "box";
  Primitive p;
  p.size_m = Vector3d(0.07, 0.018, 0.025);
  const double yaw = 0.6;
  p.table_from_primitive.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  p.table_from_primitive.translation() = Vector3d(0.01, -0.02, 0.0125);
  o.primitives.push_back(p);
  s.objects.push_back(o);
  SynthOptions opt;
  s.seed = 3;
  const RenderedScene r = RenderScene(s, opt);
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
  EXPECT_LT(AngleDiffModPi(g.theta, WrapAngle(std::atan2(-a.y(), a.x()))), 8 * M_PI / 180);
}

TEST(DepthBlob, RefusesAnEmptyDepth) {
  EXPECT_THROW(DetectDepthBlobs(cv::Mat::zeros(480, 640, CV_32F)), InputError);
}

}  // namespace
}  // namespace grasp
