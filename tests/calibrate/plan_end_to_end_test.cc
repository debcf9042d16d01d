// End to end: a synthetic scene rendered from a known camera pose over the Dobot's table, a labelled grasp refined
// against the rendered (noisy) depth, mapped through the calibration and planned; the planned grasp point must land
// within 2 mm of the true grasp point (the scene's exact geometry mapped with the true transform).
//
// The glue between the refiner's 3-D grasp and the planner's pose is the one `grasp plan` uses (apps/cmd_plan.cc):
// centre, closing axis, approach, contact separation, and the table grasp_height_mm below the centre.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include <grasp/core/math.h>
#include <grasp/kinematics/grasp_to_joints.h>
#include <grasp/calibrate/hand_eye.h>
#include <grasp/sim/synth_recording.h>
#include <grasp/sim/synth.h>
#include <grasp/refine/refiner.h>
#include "tests/synth_fixtures.h"

namespace grasp {
namespace {

constexpr double kTableZm = -0.050;  // the table's surface in the arm's base frame

// The camera: 0.5 m above the table, over the point (0.24, 0.02) m of the base frame, looking down, turned by 30
// degrees about the vertical and tilted by 4 degrees, as a camera on a stand beside a Dobot would be.
Eigen::Isometry3d TrueBaseFromCamera() {
  Eigen::Matrix3d down;
  down.col(0) = Eigen::Vector3d(1, 0, 0);
  down.col(1) = Eigen::Vector3d(0, -1, 0);
  down.col(2) = Eigen::Vector3d(0, 0, -1);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d(0.6, 0.8, 0)).toRotationMatrix() *
                            Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix() * down;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  // The optical axis meets the table at (0.24, 0.02).
  const Eigen::Vector3d hit(0.24, 0.02, kTableZm), d = R.col(2);
  T.translation() = hit - d * (0.5 / -d.z());
  return T;
}

Eigen::Isometry3d BaseFromTable() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, kTableZm);
  return T;
}

// The scene as the camera at base_from_camera sees the table.
sim::SynthScene SceneSeenFrom(const Eigen::Isometry3d& base_from_camera, const sim::SynthOptions& so) {
  sim::SynthScene s;
  s.id = "pcd5000";
  s.seed = 11;
  s.intrinsics = so.intrinsics;
  s.table_from_camera = BaseFromTable().inverse() * base_from_camera;
  // Objects placed in the table frame (the base frame shifted down to the table), around where the optical axis
  // meets the table: in front of the arm.
  const Eigen::Vector3d o = s.table_from_camera.translation(), d = s.table_from_camera.linear().col(2);
  const Eigen::Vector2d hit = (o + (-o.z() / d.z()) * d).head<2>();
  s.objects.push_back(test::BoxOnTable(0.060, 0.016, 0.030, 25 * kDeg, hit.x() + 0.01, hit.y() + 0.03, 1));
  s.objects.push_back(test::UprightCylinderOnTable(0.008, 0.040, hit.x() - 0.04, hit.y() - 0.05, 2));
  s.objects.push_back(test::BoxOnTable(0.045, 0.012, 0.020, -70 * kDeg, hit.x() + 0.05, hit.y() - 0.06, 3));
  sim::ComputeGraspFamilies(&s.objects, so.gripper);
  return s;
}

struct Labelled {
  GraspRect rect;
  Eigen::Vector3d true_in_table;  // the grasp point: the family's centre at its grasp height
  const sim::GraspFamily* family;
};

std::vector<Labelled> LabelsOf(const sim::SynthScene& s, const sim::SynthOptions& so) {
  std::vector<Labelled> out;
  for (const auto& o : s.objects)
    for (const auto& f : o.families)
      for (double t : {0.2, 0.5, 0.8}) {  // along a face; a revolute family's centre is one point
        if (f.type == sim::GraspFamily::Type::kRevolute && t != 0.5) continue;
        const Eigen::Vector3d c = f.center_from_m + t * (f.center_to_m - f.center_from_m);
        const Eigen::Vector3d axis = f.type == sim::GraspFamily::Type::kRevolute
                                         ? Eigen::Vector3d(std::cos(35 * kDeg), std::sin(35 * kDeg), 0)
                                         : f.closing_axis;
        const Eigen::Vector3d top(c.x(), c.y(), f.top_height_m);
        out.push_back({sim::ProjectGrasp(s, top, axis, f.opening_m, so.gripper.plate_size_m),
                       Eigen::Vector3d(c.x(), c.y(), f.grasp_height_m), &f});
      }
  return out;
}

kinematics::GraspPoseInCamera PoseOf(const refine::Grasp3D& g) {
  kinematics::GraspPoseInCamera p;
  p.center_m = g.center_m;
  p.closing_axis = g.closing_axis;
  p.approach = g.approach;
  p.opening_mm = g.opening_mm;
  const Eigen::Vector3d n = -g.approach.normalized();
  const Eigen::Vector3d on_table = g.center_m - g.grasp_height_mm / 1000 * n;
  p.table_in_camera = calibrate::Plane{n, -n.dot(on_table)};
  return p;
}

// Distance from p to the segment [a, b].
double ToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm();
}

// The scene seen from `truth`, its labelled grasps refined and planned through `calibrated`; every planned grasp
// point within 2 mm of the true grasp. Returns the worst distance from the true grasp and from the labelled point.
void CheckChain(const Eigen::Isometry3d& truth, const Eigen::Isometry3d& calibrated, double* worst_out,
                double* worst_from_label_out) {
  const sim::SynthOptions so;
  const Eigen::Isometry3d& base_from_camera = calibrated;
  const sim::SynthScene s = SceneSeenFrom(truth, so);
  const sim::RenderedScene r = sim::RenderScene(s, so);
  refine::RefineOptions ro;
  ro.gripper = so.gripper;
  const refine::PreparedScene ps = refine::PrepareScene(r.depth_m, DepthKind::kZ, s.intrinsics, ro);
  const auto labels = LabelsOf(s, so);
  ASSERT_EQ(labels.size(), 7u);  // every object graspable, the boxes across their width

  kinematics::PlanOptions measured;  // the table each grasp was refined on
  kinematics::PlanOptions given;     // the table as the calibration states it
  given.table_in_base = kinematics::TableAtHeight(kTableZm * 1000);
  int planned = 0;
  double worst = 0, worst_from_label = 0;
  for (const auto& l : labels) {
    const refine::RefinedGrasp g = refine::Refine(ps, l.rect, ro);
    EXPECT_TRUE(g.quality.force_closure) << "label at " << l.rect.x << ", " << l.rect.y;
    const Eigen::Vector3d truth_mm = (BaseFromTable() * l.true_in_table) * 1000;
    for (const kinematics::PlanOptions* opt : {&measured, &given}) {
      const kinematics::GraspPlan p = kinematics::PlanGrasp(PoseOf(g.grasp3d), base_from_camera, *opt);
      ASSERT_TRUE(p.executable) << (p.rejections.empty() ? "" : p.rejections[0].message);
      ASSERT_EQ(p.waypoints.size(), 3u);
      const kinematics::Waypoint& w = p.waypoints[1];
      const Eigen::Vector3d at(w.pose.x_mm, w.pose.y_mm, w.pose.z_mm);
      // The true grasp: the family's points at its grasp height (for a box, the centre may slide along the face
      // and it is the same grasp; an upright cylinder's centre is one point).
      const Eigen::Vector3d a =
          (BaseFromTable() *
           Eigen::Vector3d(l.family->center_from_m.x(), l.family->center_from_m.y(), l.family->grasp_height_m)) *
          1000;
      const Eigen::Vector3d b = (BaseFromTable() * Eigen::Vector3d(l.family->center_to_m.x(), l.family->center_to_m.y(),
                                                                   l.family->grasp_height_m)) *
                                1000;
      const double err = ToSegment(at, a, b);
      EXPECT_LT(err, 2.0) << "planned " << at.transpose() << " true " << truth_mm.transpose();
      // Along the face the refiner moves a grasp in force closure to the face's middle (the grasp set's centring, or
      // the centring along the face after a local solve), else it stays near the label: within its prior's sigma
      // (6 px, about 5 mm here).
      const double from_label = (at - truth_mm).norm();
      if (g.report.centred_along_face || g.report.grasp_set) {
        EXPECT_LT((at - 0.5 * (a + b)).norm(), 3.0) << "centred: the middle of the face";
      } else {
        EXPECT_LT(from_label, l.family->type == sim::GraspFamily::Type::kRevolute ? 2.0 : 5.0);
      }
      worst = std::max(worst, err);
      worst_from_label = std::max(worst_from_label, from_label);
      // The joints reach that point.
      const kinematics::DobotPose fk = kinematics::ForwardKinematics(w.joints, opt->arm);
      EXPECT_NEAR(fk.x_mm, at.x(), 1e-9);
      EXPECT_NEAR(fk.z_mm, at.z(), 1e-9);
      // The tool closes along the true closing axis (mod 180 degrees); revolute families close along any.
      if (l.family->type == sim::GraspFamily::Type::kParallel) {
        const double psi = std::atan2(l.family->closing_axis.y(), l.family->closing_axis.x()) / kDeg;
        double d = std::fmod(std::fabs(kinematics::WrapDeg(w.pose.r_deg - psi)), 180.0);
        d = std::min(d, 180.0 - d);
        EXPECT_LT(d, 3.0);
      }
      if (opt == &measured) {
        // The measured table agrees with the true one: the fingers' height above it is the grasp height.
        EXPECT_NEAR(*p.fingers_above_table_mm, l.true_in_table.z() * 1000, 1.5);
        ++planned;
      }
    }
  }
  EXPECT_EQ(planned, static_cast<int>(labels.size()));
  *worst_out = worst;
  *worst_from_label_out = worst_from_label;
}

TEST(PlanEndToEnd, RefinedAndPlannedGraspsLandWithinTwoMillimetresOfTheTruth) {
  double worst = 0, from_label = 0;
  CheckChain(TrueBaseFromCamera(), TrueBaseFromCamera(), &worst, &from_label);
  RecordProperty("worst_error_mm", std::to_string(worst));
  RecordProperty("worst_from_label_mm", std::to_string(from_label));
}

// The calibration solved from a synthetic Dobot recording (20 poses, 0.3 px corners, 0.2 mm / 0.05 deg arm noise,
// the marker's height given) of a camera; the scene seen from that camera's true pose, planned with the solution.
TEST(PlanEndToEnd, WithTheCalibrationSolvedFromASyntheticRecordingOfTheSameCamera) {
  sim::SynthRecordingOptions ro;
  ro.seed = 13;  // the shipped example calibration's recording
  const sim::SynthRecording sr = sim::MakeSynthRecording(ro);
  const calibrate::HandEyeReport rep = calibrate::SolveHandEye(calibrate::ProblemFromRecording(sr.recording));
  ASSERT_TRUE(rep.success) << rep.message;
  const double cal_mm = calibrate::TranslationErrorMm(rep.estimate.camera_pose, sr.base_from_camera);
  const double cal_deg = calibrate::RotationErrorDeg(rep.estimate.camera_pose, sr.base_from_camera);
  EXPECT_LT(cal_mm, 1.0);
  EXPECT_LT(cal_deg, 0.1);
  double worst = 0, from_label = 0;
  CheckChain(sr.base_from_camera, rep.estimate.camera_pose, &worst, &from_label);
  RecordProperty("calibration_error_mm", std::to_string(cal_mm));
  RecordProperty("calibration_error_deg", std::to_string(cal_deg));
  RecordProperty("worst_error_mm", std::to_string(worst));
  RecordProperty("worst_from_label_mm", std::to_string(from_label));
}

// The same chain with a calibration that is off by a known amount moves the planned point by that amount: the
// error budget is the calibration's (here 1 mm and 0.1 degree, what the hand-eye solver reaches), not the chain's.
TEST(PlanEndToEnd, ACalibrationErrorMovesThePlanByTheSameAmount) {
  const sim::SynthOptions so;
  const Eigen::Isometry3d truth = TrueBaseFromCamera();
  const sim::SynthScene s = SceneSeenFrom(truth, so);
  const sim::RenderedScene r = sim::RenderScene(s, so);
  refine::RefineOptions ro;
  ro.gripper = so.gripper;
  const refine::PreparedScene ps = refine::PrepareScene(r.depth_m, DepthKind::kZ, s.intrinsics, ro);
  Eigen::Isometry3d off = truth;
  off.translation() += Eigen::Vector3d(0.0006, -0.0006, 0.0005);
  off.linear() = Eigen::AngleAxisd(0.1 * kDeg, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix() * off.linear();
  for (const auto& l : LabelsOf(s, so)) {
    const refine::RefinedGrasp g = refine::Refine(ps, l.rect, ro);
    const kinematics::GraspPoseInCamera pose = PoseOf(g.grasp3d);
    const kinematics::GraspPlan a = kinematics::PlanGrasp(pose, truth, kinematics::PlanOptions{});
    const kinematics::GraspPlan b = kinematics::PlanGrasp(pose, off, kinematics::PlanOptions{});
    ASSERT_TRUE(a.executable && b.executable);
    const Eigen::Vector3d expect = (off * g.grasp3d.center_m - truth * g.grasp3d.center_m) * 1000;
    EXPECT_LT((b.center_in_base_mm - a.center_in_base_mm - expect).norm(), 1e-9);
    // Chain error (under 2 mm, the test above) plus the calibration's own.
    const auto in_base = [&](const Eigen::Vector3d& c) {
      return Eigen::Vector3d((BaseFromTable() * Eigen::Vector3d(c.x(), c.y(), l.family->grasp_height_m)) * 1000);
    };
    EXPECT_LT(ToSegment(b.center_in_base_mm, in_base(l.family->center_from_m), in_base(l.family->center_to_m)),
              2.0 + expect.norm());
  }
}

}  // namespace
}  // namespace grasp
