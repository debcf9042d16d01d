#include <grasp/calibrate/markers.h>
#include <grasp/calibrate/markers_io.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <grasp/sim/synth_recording.h>
#include <grasp/core/io_util.h>

namespace grasp::calibrate {
using namespace sim;
namespace {

Eigen::Isometry3d FacingCamera(double distance_m, const Eigen::Vector3d& centre_in_marker) {
  // The board's printed face towards the camera, tilted 20 degrees, its centre on the optical axis.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.01, -0.005, distance_m) - t.linear() * centre_in_marker;
  return t;
}

void RoundTrip(const MarkerSpec& spec, const Eigen::Vector3d& centre, double distance_m, double tol_px,
               double bias_tol_px) {
  const Intrinsics k = Intrinsics::RealSenseD435();
  const CameraFile cam = CameraFile::Of(k);
  const Eigen::Isometry3d cm = FacingCamera(distance_m, centre);
  const cv::Mat img = RenderMarkerView(spec, k, cm, 1.0, 3);
  const CornerObservation obs = DetectMarker(img, spec, cam);
  ASSERT_GE(static_cast<int>(obs.size()), spec.NumCorners() * 3 / 4) << ToString(spec.kind);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < obs.size(); ++i) {
    const Eigen::Vector2d truth = cam.Project(cm * spec.CornerInMarker(obs.ids[i]));
    EXPECT_LT((truth - obs.pixels[i]).norm(), tol_px) << ToString(spec.kind) << " corner " << obs.ids[i];
    mean += (obs.pixels[i] - truth) / static_cast<double>(obs.size());
  }
  EXPECT_LT(mean.norm(), bias_tol_px) << ToString(spec.kind) << ": bias " << mean.transpose();
  const auto pose = EstimateCameraFromMarker(obs, spec, cam);
  ASSERT_TRUE(pose);
  EXPECT_LT((pose->translation() - cm.translation()).norm(), 0.003) << ToString(spec.kind);
}

TEST(Markers, CornerGeometry) {
  MarkerSpec c;  // ChArUco 5x5
  EXPECT_EQ(c.NumCorners(), 16);
  EXPECT_TRUE(c.CornerInMarker(0).isApprox(Eigen::Vector3d(0.01, 0.01, 0)));
  EXPECT_TRUE(c.CornerInMarker(5).isApprox(Eigen::Vector3d(0.02, 0.02, 0)));
  MarkerSpec a;
  a.kind = MarkerKind::kCirclesAsymmetric;
  a.cols = 4;
  a.rows = 11;
  a.square_m = 0.02;
  EXPECT_TRUE(a.CornerInMarker(4).isApprox(Eigen::Vector3d(0.02, 0.02, 0)));
  EXPECT_THROW(a.CornerInMarker(44), InputError);
  MarkerSpec bad;
  bad.marker_m = 0.02;  // larger than the square
  EXPECT_THROW(bad.Check(), InputError);
  bad = MarkerSpec{};
  bad.dictionary = "DICT_NOPE";
  EXPECT_THROW(bad.Check(), InputError);
  const MarkerSpec back = MarkerSpecFromJson(ToJson(a), "t");
  EXPECT_EQ(back.kind, a.kind);
  EXPECT_EQ(back.rows, 11);
  EXPECT_THROW(MarkerSpecFromJson(nlohmann::json{{"kind", "hexagon"}}, "t"), InputError);
}

TEST(Markers, ChArUcoRenderedAndDetected) {
  MarkerSpec s;
  s.cols = 6, s.rows = 5, s.square_m = 0.03, s.marker_m = 0.022;
  // OpenCV 4.6's ChArUco corners come out (+0.49, +0.50) px from the exact saddle points in these renderings (the
  // chessboard's, through the same renderer, do not): a half-pixel convention inside cv::aruco, measured here.
  RoundTrip(s, {0.09, 0.075, 0}, 0.5, 0.9, 0.75);
}

TEST(Markers, ChessboardRenderedAndDetected) {
  MarkerSpec s;
  s.kind = MarkerKind::kChessboard;
  s.cols = 7, s.rows = 5, s.square_m = 0.025;
  RoundTrip(s, {0.075, 0.05, 0}, 0.5, 0.6, 0.2);
}

TEST(Markers, CircleGridRenderedAndDetected) {
  MarkerSpec s;
  s.kind = MarkerKind::kCirclesAsymmetric;
  s.cols = 4, s.rows = 11, s.square_m = 0.015;
  RoundTrip(s, {0.05, 0.075, 0}, 0.5, 0.8, 0.2);
}

TEST(Markers, AprilTagRenderedAndDetected) {
  MarkerSpec s;
  s.kind = MarkerKind::kAprilTag;
  s.dictionary = "DICT_APRILTAG_36h11";
  s.square_m = 0.06;
  s.marker_id = 0;
  RoundTrip(s, {0, 0, 0}, 0.45, 0.8, 0.3);
}

TEST(Markers, CornersFromDepthBackProject) {
  const CameraFile cam = CameraFile::Of(Intrinsics::RealSenseD435());
  cv::Mat depth(480, 640, CV_32F, cv::Scalar(0.5f));
  CornerObservation obs;
  obs.ids = {0, 1};
  obs.pixels = {{100.0, 200.0}, {5000.0, 5.0}};
  const CornerPoints3d p = CornersFromDepth(obs, depth, cam);
  ASSERT_EQ(p.ids.size(), 1u);  // the second corner is off the image
  EXPECT_NEAR(p.p_in_camera[0].z(), 0.5, 1e-6);
  EXPECT_NEAR(cam.Project(p.p_in_camera[0]).x(), 100.0, 1e-6);
  EXPECT_THROW(CornersFromDepth(obs, cv::Mat(4, 4, CV_8U), cam), InputError);
}

TEST(Markers, DistortionRoundTrip) {
  CameraFile cam = CameraFile::Of(Intrinsics::RealSenseD435(), std::array<double, 5>{-0.17, 0.03, 0.001, -0.0005, 0.0});
  const Eigen::Vector3d p(0.12, -0.08, 0.5);
  const Eigen::Vector2d px = cam.Project(p);
  const Eigen::Vector2d n = UndistortPixel(cam, px);
  EXPECT_NEAR(n.x(), p.x() / p.z(), 1e-9);
  EXPECT_NEAR(n.y(), p.y() / p.z(), 1e-9);
}

}  // namespace
}  // namespace grasp::calibrate
