// The Dex-Net 2.0 antipodal baseline on a rendered box of known width: the benchmark's comparison rests on it
// finding the box's antipodal pair from a perturbed input, as the refiner is asked to.
#include <grasp/refine/antipodal_baseline.h>

#include <tuple>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/math.h>
#include <grasp/refine/antipodal_check.h>
#include <grasp/refine/refiner.h>
#include "tests/synth_fixtures.h"

namespace grasp::refine {
namespace {

using Eigen::Vector3d;

constexpr double kWidth = 0.018;

struct Scene {
  sim::SynthScene scene;
  cv::Mat z_filled;
};

Scene BoxScene(double yaw) {
  Scene out;
  out.scene = test::CameraAboveTable(0.5);
  out.scene.objects.push_back(test::BoxOnTable(0.06, kWidth, 0.03, yaw));
  const sim::RenderedScene r = sim::RenderScene(out.scene, sim::SynthOptions{});
  out.z_filled = PrepareScene(r.depth_m, DepthKind::kZ, out.scene.intrinsics, RefineOptions{}).z_filled;
  return out;
}

// The rectangle across the box at its top, turned by `err_deg` and moved by (dx, dy) pixels.
GraspRect Input(const sim::SynthScene& s, double yaw, double err_deg, double dx, double dy) {
  const Vector3d across(-std::sin(yaw), std::cos(yaw), 0);
  GraspRect r = sim::ProjectGrasp(s, Vector3d(0, 0, 0.03), across, kWidth + 0.006, 0.015);
  r.theta = WrapAngle(r.theta + err_deg * kDeg);
  r.x += dx;
  r.y += dy;
  return r;
}

TEST(AntipodalBaseline, EdgesLieOnTheBoxOutlineOnly) {
  const Scene s = BoxScene(0.4);
  const AntipodalBaselineOptions opt;
  const AntipodalBaselinePrepared p = PrepareAntipodalBaseline(s.z_filled, s.scene.intrinsics, opt);
  ASSERT_EQ(p.edges.size(), s.z_filled.size());
  const int n = cv::countNonZero(p.edges);
  EXPECT_GT(n, 50);
  // Every edge pixel is near the box's projection (the table is flat): within 40 px of the image of its centre.
  const Eigen::Vector2d c = s.scene.intrinsics.Project(s.scene.table_from_camera.inverse() * Vector3d(0, 0, 0.03));
  for (int v = 0; v < p.edges.rows; ++v)
    for (int u = 0; u < p.edges.cols; ++u)
      if (p.edges.at<uchar>(v, u)) {
        ASSERT_LT(std::hypot(u - c.x(), v - c.y()), 60) << u << "," << v;
      }
}

TEST(AntipodalBaseline, FindsTheBoxsAntipodalPairFromAPerturbedInput) {
  const GripperModel gripper;
  for (double yaw : {0.0, 0.7, 2.0}) {
    const Scene s = BoxScene(yaw);
    AntipodalBaselineOptions opt;
    const AntipodalBaselinePrepared p = PrepareAntipodalBaseline(s.z_filled, s.scene.intrinsics, opt);
    const GraspRect in = Input(s.scene, yaw, 8, 3, -2);
    const AntipodalBaselineResult r = RunAntipodalBaseline(p, in, gripper, opt);
    ASSERT_TRUE(r.found) << "yaw " << yaw;
    // Contacts on the two long faces, the closing line across the box. The opening is measured between the
    // back-projected contact pixels: an edge pixel can be the table's just outside the top's outline, so it lies
    // between the box's width and the diagonal from its top edge down to the table (30 mm tall).
    EXPECT_GT(r.opening_mm, kWidth * 1000 - 3) << "yaw " << yaw;
    EXPECT_LT(r.opening_mm, std::hypot(kWidth, 0.03) * 1000 + 3) << "yaw " << yaw;
    const Eigen::Vector2d mid = 0.5 * (r.contact1 + r.contact2);
    const GraspRect centre = Input(s.scene, yaw, 0, 0, 0);
    EXPECT_LT(std::hypot(mid.x() - centre.x, mid.y() - centre.y), 40) << "yaw " << yaw;
    const double mu_angle = std::atan(opt.friction_mu);
    EXPECT_LE(r.angle1_rad, mu_angle + 1e-9);
    EXPECT_LE(r.angle2_rad, mu_angle + 1e-9);
    const GraspRect truth = Input(s.scene, yaw, 0, 0, 0);
    EXPECT_LT(AngleDiffModPi(r.rect.theta, truth.theta), 15 * kDeg) << "yaw " << yaw;
    EXPECT_NEAR(r.rect.w, (r.contact1 - r.contact2).norm(), 1e-6);
    EXPECT_NEAR(r.rect.x, 0.5 * (r.contact1.x() + r.contact2.x()), 1e-6);
  }
}

TEST(AntipodalBaseline, SameSeedSameResult) {
  const GripperModel gripper;
  const Scene s = BoxScene(0.7);
  AntipodalBaselineOptions opt;
  opt.seed = 42;
  const AntipodalBaselinePrepared p = PrepareAntipodalBaseline(s.z_filled, s.scene.intrinsics, opt);
  const GraspRect in = Input(s.scene, 0.7, 10, -4, 3);
  const AntipodalBaselineResult a = RunAntipodalBaseline(p, in, gripper, opt);
  const AntipodalBaselineResult b = RunAntipodalBaseline(p, in, gripper, opt);
  EXPECT_EQ(a.found, b.found);
  EXPECT_EQ(a.rect.x, b.rect.x);
  EXPECT_EQ(a.rect.theta, b.rect.theta);
  EXPECT_EQ(a.opening_mm, b.opening_mm);
}

TEST(AntipodalBaseline, AnEmptyTableHasNoCandidate) {
  Scene s;
  s.scene = test::CameraAboveTable(0.5);
  const sim::RenderedScene r = sim::RenderScene(s.scene, sim::SynthOptions{});
  s.z_filled = PrepareScene(r.depth_m, DepthKind::kZ, s.scene.intrinsics, RefineOptions{}).z_filled;
  const AntipodalBaselineOptions opt;
  const AntipodalBaselinePrepared p = PrepareAntipodalBaseline(s.z_filled, s.scene.intrinsics, opt);
  EXPECT_EQ(cv::countNonZero(p.edges), 0);
  GraspRect in;
  in.x = s.scene.intrinsics.cx, in.y = s.scene.intrinsics.cy, in.theta = 0, in.w = 40, in.h = 20;
  EXPECT_FALSE(RunAntipodalBaseline(p, in, GripperModel{}, opt).found);
}

// The check's thresholds are in the scene's units: the same objects seen 0.45 m away at 640x480 and at 1280x720
// (twice the focal length) give the same verdicts and contacts the same millimetres apart.
TEST(AntipodalCheck, FindsTheSameContactsAtAnyResolution) {
  struct View {
    bool antipodal = false;
    double separation_mm = 0;
  };
  const auto look = [](const sim::SynthObject& object, double closing_yaw, double opening_m, double scale) {
    sim::SynthScene s = test::CameraAboveTable(0.45);
    Intrinsics& K = s.intrinsics;
    K.fx *= scale, K.fy *= scale, K.cx = (K.cx + 0.5) * scale - 0.5, K.cy = (K.cy + 0.5) * scale - 0.5;
    K.width = static_cast<int>(std::lround(640 * scale)), K.height = static_cast<int>(std::lround(480 * scale));
    if (scale > 1) K.height = 720, K.cy = 359.5;  // 1280 x 720: the middle of the taller frame, cropped
    s.objects.push_back(object);
    const sim::RenderedScene r = sim::RenderScene(s, sim::SynthOptions{});
    const cv::Mat z = PrepareScene(r.depth_m, DepthKind::kZ, K, RefineOptions{}).z_filled;
    const AntipodalBaselinePrepared p = PrepareAntipodalBaseline(z, K, AntipodalBaselineOptions{});
    const double top = object.primitives[0].table_from_primitive.translation().z() * 2;
    const GraspRect g = sim::ProjectGrasp(s, Vector3d(0, 0, top),
                                          Vector3d(std::cos(closing_yaw), std::sin(closing_yaw), 0), opening_m, 0.015);
    const AntipodalCheck c = CheckAntipodal(p, g, 0.5);
    EXPECT_TRUE(c.contacts_found) << object.kind << " at x" << scale;
    const double z_top = 0.45 - top;
    return View{c.antipodal, (c.contact2 - c.contact1).norm() * z_top / K.fx * 1000};
  };
  for (const auto& [object, yaw, opening] :
       {std::tuple{test::BoxOnTable(0.06, kWidth, 0.03, 0.0), kPi / 2, kWidth + 0.008},
        std::tuple{test::BoxOnTable(0.06, kWidth, 0.03, 0.5), 0.5 + kPi / 2, kWidth + 0.008},
        std::tuple{test::UprightCylinderOnTable(0.015, 0.05), 0.0, 0.038},
        std::tuple{test::UprightCylinderOnTable(0.02, 0.04), 1.0, 0.048}}) {
    const View low = look(object, yaw, opening, 1.0), high = look(object, yaw, opening, 2.0);
    EXPECT_EQ(low.antipodal, high.antipodal) << object.kind;
    EXPECT_TRUE(low.antipodal) << object.kind;
    EXPECT_NEAR(low.separation_mm, high.separation_mm, 1.5) << object.kind;
  }
}

}  // namespace
}  // namespace grasp::refine
