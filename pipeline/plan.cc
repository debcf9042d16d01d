#include <grasp/pipeline/plan.h>

#include <algorithm>
#include <cmath>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/io_util.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/pipeline/targets_io.h>

namespace grasp::pipeline {

kinematics::GraspPoseInCamera ToCameraGrasp(const Grasp3D& g) {
  kinematics::GraspPoseInCamera pose;
  pose.center_m = g.center_m;
  pose.closing_axis = g.closing_axis;
  pose.approach = g.approach;
  pose.opening_mm = g.opening_mm;
  if (std::isfinite(g.grasp_height_mm)) {
    const double h = g.grasp_height_mm / 1000;
    const Eigen::Vector3d n = -pose.approach.normalized();
    const Eigen::Vector3d on_table = pose.center_m - h * n;
    pose.table_in_camera = calibrate::Plane{n, -n.dot(on_table)};
  }
  return pose;
}

GripperModel GripperForPlan(const Predictions& refined, const std::optional<GripperModel>& given,
                            const std::string& refined_where, const std::string& given_where) {
  if (!refined.gripper) return given ? *given : GripperModel{};
  if (given && *given != *refined.gripper)
    throw InputError(given_where + ": not the gripper the grasps of " + refined_where + " were refined for (" +
                     GripperDifferences(*refined.gripper, *given) + ", refined for / given): refine them for this " +
                     "gripper, or plan without --gripper");
  return *refined.gripper;
}

kinematics::PlanOptions PlanOptionsFor(const calibrate::HandEyeCalibration& cal) {
  kinematics::PlanOptions o;
  if (cal.arm.dobot) o.arm = *cal.arm.dobot;
  if (cal.table_plane_in_base) o.table_in_base = *cal.table_plane_in_base;
  return o;
}

void SeeFromCalibration(const std::filesystem::path& calibration, double table_z_mm, sim::SynthOptions* o) {
  const calibrate::HandEyeCalibration cal = calibrate::LoadCalibration(calibration);
  o->intrinsics = cal.intrinsics;
  o->table_from_camera = TableFromCamera(cal, table_z_mm);
}

Eigen::Isometry3d TableFromCamera(const calibrate::HandEyeCalibration& cal, double table_z_mm) {
  if (cal.setup != calibrate::HandEyeSetup::kEyeToHand)
    throw InputError("a scene seen from a calibrated camera needs an eye-to-hand calibration (this one is " +
                     calibrate::ToString(cal.setup) + ")");
  calibrate::Plane plane = cal.table_plane_in_base ? *cal.table_plane_in_base : kinematics::TableAtHeight(table_z_mm);
  if (plane.normal.z() < 0) plane = calibrate::Plane{-plane.normal, -plane.offset_m};
  // The table frame: z along the plane's normal, origin where the base's vertical axis meets the plane, x as close
  // to the base's x as the plane allows.
  Eigen::Isometry3d base_from_table = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z = plane.normal;
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - z.x() * z).normalized();
  base_from_table.linear().col(0) = x;
  base_from_table.linear().col(1) = z.cross(x);
  base_from_table.linear().col(2) = z;
  base_from_table.translation() = Eigen::Vector3d(0, 0, -plane.offset_m / z.z());
  return base_from_table.inverse() * cal.BaseFromCamera();
}

namespace {

// The reasons the refiner's record gives for not moving the arm to this grasp.
void RefinerReasons(const Grasp3DRecord& g, bool require_force_closure, std::vector<kinematics::Rejection>* out) {
  if (!g.feasible)
    out->push_back({"refiner_infeasible",
                    "the refiner: " + (g.infeasible_reason.empty() ? std::string("infeasible") : g.infeasible_reason)});
  else if (require_force_closure && !g.force_closure)
    out->push_back({"not_force_closure", "the refiner found no force closure for this grasp"});
  if (g.approximate)
    out->push_back({"approximate_geometry",
                    "refined on nominal intrinsics (range depth without its own): its "
                    "metric position is not trustworthy enough to move an arm"});
}

}  // namespace

Targets PlanTargets(const Predictions& refined, const calibrate::HandEyeCalibration& cal,
                    const kinematics::PlanOptions& opt, bool require_force_closure, const std::string& where) {
  if (cal.setup != calibrate::HandEyeSetup::kEyeToHand)
    throw InputError("grasp plan needs an eye-to-hand calibration (the camera fixed above the table); this one is " +
                     calibrate::ToString(cal.setup) + ", whose camera moves with the flange");
  opt.Check();
  const Eigen::Isometry3d base_from_camera = cal.BaseFromCamera();
  Targets t;
  t.options = opt;
  t.require_force_closure = require_force_closure;
  TargetsSummary& sum = t.summary;
  for (size_t i = 0; i < refined.images.size(); ++i) {
    const ImagePredictions& im = refined.images[i];
    TargetImage out_im;
    out_im.id = im.id;
    for (size_t k = 0; k < im.grasps.size(); ++k) {
      const PredictedGrasp& pg = im.grasps[k];
      const JsonPlace grasp_at = JsonPlace(where).Key("images").Index(i).Key("grasps").Index(k);
      const std::string at = grasp_at.Key("grasp3d").ToString();
      TargetGrasp out;
      out.index = static_cast<int>(k);
      out.rect = pg.rect;
      const std::optional<Grasp3DRecord>& g = pg.grasp3d;
      if (!g) {
        out.reasons.push_back({"not_refined", "no grasp3d: run grasp refine first"});
      } else {
        RefinerReasons(*g, require_force_closure, &out.reasons);
        if (g->pose) {
          try {
            out.plan = kinematics::PlanGrasp(ToCameraGrasp(*g->pose), base_from_camera, opt);
          } catch (const InputError& e) {
            throw InputError(at + ": " + e.what());
          }
          out.reasons.insert(out.reasons.end(), out.plan->rejections.begin(), out.plan->rejections.end());
        }
      }
      for (const auto& x : out.reasons) ++sum.rejections[x.code];
      ++sum.grasps;
      if (out.reasons.empty()) {
        ++sum.planned;
        if (!out_im.best) out_im.best = k;
      }
      out_im.grasps.push_back(out);
    }
    sum.images_with_a_plan += out_im.best.has_value();
    t.images.push_back(out_im);
  }
  sum.images = refined.images.size();
  return t;
}

void RankForceClosureFirst(Predictions* refined) {
  for (auto& im : refined->images)
    std::stable_partition(im.grasps.begin(), im.grasps.end(),
                          [&](const PredictedGrasp& g) { return g.grasp3d && g.grasp3d->force_closure; });
}

sim::SynthOptions SceneOptionsForCalibratedCamera(const calibrate::HandEyeCalibration& cal, double table_z_mm,
                                                  bool arm_reach) {
  sim::SynthOptions so;
  so.intrinsics = cal.intrinsics;
  so.table_from_camera = TableFromCamera(cal, table_z_mm);
  if (arm_reach) {
    const Eigen::Isometry3d table_from_base = *so.table_from_camera * cal.BaseFromCamera().inverse();
    sim::SynthOptions::Reach reach;
    reach.centre = table_from_base.translation().head<2>();
    reach.r_min_m = 0.17, reach.r_max_m = 0.29;
    so.reach = reach;
    so.only_graspable_objects = true;
  }
  return so;
}

Targets PlanLoaded(const Predictions& refined, const calibrate::HandEyeCalibration& cal, const PlanRequest& o,
                   const std::optional<GripperModel>& given) {
  kinematics::PlanOptions opt = PlanOptionsFor(cal);
  opt.max_approach_tilt_deg = o.max_approach_tilt_deg;
  opt.max_closing_axis_tilt_deg = o.max_closing_tilt_deg;
  opt.pre_grasp_height_mm = o.pre_mm;
  opt.lift_height_mm = o.lift_mm;
  opt.table_clearance_mm = o.table_clearance_mm;
  opt.gripper_closing_angle_deg = o.closing_angle_deg;
  if (!std::isnan(o.table_z_mm)) opt.table_in_base = kinematics::TableAtHeight(o.table_z_mm);
  if (!std::isnan(o.tool_x)) opt.arm.tool_offset_x_mm = o.tool_x;
  if (!std::isnan(o.tool_y)) opt.arm.tool_offset_y_mm = o.tool_y;
  if (!std::isnan(o.tool_z)) opt.arm.tool_offset_z_mm = o.tool_z;
  opt.gripper = GripperForPlan(refined, given, o.in, o.gripper);
  Targets t = PlanTargets(refined, cal, opt, !o.allow_no_force_closure, o.in);
  t.calibration = o.calibration;
  t.refined = o.in;
  return t;
}

Targets PlanFiles(const PlanRequest& o) {
  const calibrate::HandEyeCalibration cal = calibrate::LoadCalibration(o.calibration);
  const Predictions p = LoadPredictions(o.in);
  std::optional<GripperModel> given;
  if (!o.gripper.empty()) given = LoadGripper(o.gripper);
  Targets t = PlanLoaded(p, cal, o, given);
  SaveTargets(o.out, t);
  return t;
}

}  // namespace grasp::pipeline
