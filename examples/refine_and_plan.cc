// Load an RGB-D frame, refine a grasp rectangle on its depth, and plan it through a hand-eye calibration into the
// arm's joint targets.   refine_and_plan FRAME_PREFIX INTRINSICS.json CALIBRATION.json
// FRAME_PREFIX names a Cornell-layout frame (PREFIXd.png depth in mm, PREFIXcpos.txt labels); its first labelled
// rectangle stands in for a detector's candidate.
#include <cstdio>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/core/camera_io.h>
#include <grasp/kinematics/grasp_to_joints.h>
#include <grasp/core/camera.h>
#include <grasp/core/image_io.h>
#include <grasp/core/math.h>
#include <grasp/detect/dataset.h>
#include <grasp/pipeline/plan.h>
#include <grasp/refine/refiner.h>

int main(int argc, char** argv) try {
  if (argc != 4) return std::fprintf(stderr, "usage: %s FRAME_PREFIX INTRINSICS.json CALIBRATION.json\n", argv[0]), 2;
  const std::string frame = argv[1];
  const grasp::Intrinsics K = grasp::LoadIntrinsics(argv[2]);
  const grasp::calibrate::HandEyeCalibration cal = grasp::calibrate::LoadCalibration(argv[3]);
  const grasp::GraspRect candidate = grasp::ReadCornellRectFile(frame + "cpos.txt").rects.at(0).rect;

  grasp::refine::RefineOptions opt;  // the Dobot's gripper
  const auto scene = grasp::refine::PrepareScene(grasp::ReadDepth(frame + "d.png"), grasp::DepthKind::kZ, K, opt);
  const grasp::refine::RefinedGrasp g = grasp::refine::Refine(scene, candidate, opt);
  std::printf("refined: centre (%.1f, %.1f) px, %.1f deg, opening %.1f mm, force closure %s\n", g.rect.x, g.rect.y,
              g.rect.theta / grasp::kDeg, g.grasp3d.opening_mm, g.quality.force_closure ? "yes" : "no");

  // The refined grasp as the planner's camera-frame grasp, planned with the calibration's arm and table.
  const grasp::kinematics::GraspPlan plan = grasp::kinematics::PlanGrasp(
      grasp::pipeline::ToCameraGrasp(g.grasp3d), cal.BaseFromCamera(), grasp::pipeline::PlanOptionsFor(cal));
  if (!plan.executable) return std::printf("not executable: %s\n", plan.rejections.at(0).message.c_str()), 1;
  for (const auto& w : plan.waypoints)
    std::printf("%-9s x %.1f y %.1f z %.1f r %.1f | J1..J4 %.2f %.2f %.2f %.2f\n", w.name.c_str(), w.pose.x_mm,
                w.pose.y_mm, w.pose.z_mm, w.pose.r_deg, w.joints.j1_deg, w.joints.j2_deg, w.joints.j3_deg,
                w.joints.j4_deg);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 2;
}
