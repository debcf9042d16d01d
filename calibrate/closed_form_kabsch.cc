#include <grasp/calibrate/closed_form_kabsch.h>

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include <grasp/calibrate/rotations.h>

namespace grasp::calibrate {

std::optional<HandEyeEstimate> ClosedFormKabsch(const HandEyeProblem& p,
                                                const std::vector<std::optional<Eigen::Isometry3d>>& cm,
                                                const std::vector<int>& idx) {
  Eigen::Vector3d mb = Eigen::Vector3d::Zero(), mc = Eigen::Vector3d::Zero();
  for (int i : idx) mb += p.arm_poses[i].translation(), mc += cm[i]->translation();
  mb /= idx.size();
  mc /= idx.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  // sum (c_i - mc)(b_i - mb)^T ~ R_Z
  for (int i : idx) cov += (cm[i]->translation() - mc) * (p.arm_poses[i].translation() - mb).transpose();
  if (cov.norm() < 1e-12) cov = cm[idx[0]]->linear() * p.arm_poses[idx[0]].linear().transpose();
  const Eigen::Matrix3d rz = NearestRotation(cov);
  HandEyeEstimate e;
  e.marker_pose.linear() = p.arm_poses[idx[0]].linear().transpose() * rz.transpose() * cm[idx[0]]->linear();
  e.marker_pose.translation() = Eigen::Vector3d(0, 0, FixesMarkerZ(p) ? *p.facts.marker_z_in_flange_m : 0.0);
  Eigen::Vector3d tz = Eigen::Vector3d::Zero();
  for (int i : idx) tz += cm[i]->translation() - rz * (p.arm_poses[i] * e.marker_pose.translation());
  Eigen::Isometry3d z = Eigen::Isometry3d::Identity();
  z.linear() = rz;
  z.translation() = tz / idx.size();
  e.camera_pose = z.inverse();
  if (!e.camera_pose.matrix().allFinite() || !e.marker_pose.matrix().allFinite()) return std::nullopt;
  return e;
}

}  // namespace grasp::calibrate
