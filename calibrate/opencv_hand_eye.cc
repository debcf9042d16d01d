#include <grasp/calibrate/opencv_hand_eye.h>

#include <opencv2/calib3d.hpp>

#include <grasp/calibrate/rotations.h>
#include <grasp/core/io_util.h>

namespace grasp::calibrate {

namespace {
constexpr OpenCvMethod kAll[] = {OpenCvMethod::kTsai,    OpenCvMethod::kPark,       OpenCvMethod::kHoraud,
                                 OpenCvMethod::kAndreff, OpenCvMethod::kDaniilidis, OpenCvMethod::kShah,
                                 OpenCvMethod::kLi};
}  // namespace

std::string ToString(OpenCvMethod m) {
  switch (m) {
    case OpenCvMethod::kTsai:
      return "TSAI";
    case OpenCvMethod::kPark:
      return "PARK";
    case OpenCvMethod::kHoraud:
      return "HORAUD";
    case OpenCvMethod::kAndreff:
      return "ANDREFF";
    case OpenCvMethod::kDaniilidis:
      return "DANIILIDIS";
    case OpenCvMethod::kShah:
      return "SHAH";
    case OpenCvMethod::kLi:
      return "LI";
  }
  return "";
}

OpenCvMethod OpenCvMethodFromString(const std::string& s) {
  for (OpenCvMethod m : kAll)
    if (ToString(m) == s) return m;
  throw InputError("unknown OpenCV hand-eye method \"" + s + "\"");
}

std::vector<std::string> OpenCvMethods() {
  std::vector<std::string> out;
  for (OpenCvMethod m : kAll) out.push_back(ToString(m));
  return out;
}

std::optional<HandEyeEstimate> SolveOpenCv(const HandEyeProblem& p, const std::string& method,
                                           const std::vector<std::optional<Eigen::Isometry3d>>& cm) {
  return SolveOpenCv(p, OpenCvMethodFromString(method), cm);
}

std::optional<HandEyeEstimate> SolveOpenCv(const HandEyeProblem& p, OpenCvMethod method,
                                           const std::vector<std::optional<Eigen::Isometry3d>>& cm) {
  auto to_cv = [](const Eigen::Isometry3d& t, std::vector<cv::Mat>* rs, std::vector<cv::Mat>* ts) {
    cv::Mat r(3, 3, CV_64F), v(3, 1, CV_64F);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) r.at<double>(a, b) = t.linear()(a, b);
      v.at<double>(a) = t.translation()[a];
    }
    rs->push_back(r);
    ts->push_back(v);
  };
  auto from_cv = [](const cv::Mat& r, const cv::Mat& v) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) t.linear()(a, b) = r.at<double>(a, b);
      t.translation()[a] = v.at<double>(a);
    }
    return t;
  };
  std::vector<cv::Mat> rb, tb, rbi, tbi, ra, ta;
  std::vector<int> idx;
  for (int i = 0; i < p.NumViews(); ++i) {
    if (!cm[i]) continue;
    idx.push_back(i);
    to_cv(p.arm_poses[i], &rb, &tb);
    to_cv(p.arm_poses[i].inverse(), &rbi, &tbi);
    to_cv(*cm[i], &ra, &ta);
  }
  if (idx.size() < 3) return std::nullopt;
  HandEyeEstimate e;
  try {
    cv::Mat r1, t1, r2, t2;
    if (method == OpenCvMethod::kShah || method == OpenCvMethod::kLi) {
      // A X = Z B with A = camera_from_marker_i, B = B_i: X = inverse(M), Z = inverse(C).
      cv::calibrateRobotWorldHandEye(
          ra, ta, rb, tb, r1, t1, r2, t2,
          method == OpenCvMethod::kShah ? cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH : cv::CALIB_ROBOT_WORLD_HAND_EYE_LI);
      e.marker_pose = from_cv(r1, t1).inverse();
      e.camera_pose = from_cv(r2, t2).inverse();
    } else {
      cv::HandEyeCalibrationMethod m = cv::CALIB_HAND_EYE_TSAI;
      if (method == OpenCvMethod::kPark)
        m = cv::CALIB_HAND_EYE_PARK;
      else if (method == OpenCvMethod::kHoraud)
        m = cv::CALIB_HAND_EYE_HORAUD;
      else if (method == OpenCvMethod::kAndreff)
        m = cv::CALIB_HAND_EYE_ANDREFF;
      else if (method == OpenCvMethod::kDaniilidis)
        m = cv::CALIB_HAND_EYE_DANIILIDIS;
      // calibrateHandEye's "gripper2base" is inverse(B_i) in our notation; its answer is C.
      cv::calibrateHandEye(rbi, tbi, ra, ta, r1, t1, m);
      e.camera_pose = from_cv(r1, t1);
      if (!e.camera_pose.matrix().allFinite()) return std::nullopt;
      std::vector<Eigen::Matrix3d> rs;
      Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
      for (int i : idx) {
        const Eigen::Isometry3d mi = p.arm_poses[i].inverse() * e.camera_pose * *cm[i];
        rs.push_back(mi.linear());
        tsum += mi.translation();
      }
      const auto rm = RobustRotationMean(rs, 180);
      if (!rm) return std::nullopt;
      e.marker_pose.linear() = *rm;
      e.marker_pose.translation() = tsum / static_cast<double>(idx.size());
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (!e.camera_pose.matrix().allFinite() || !e.marker_pose.matrix().allFinite()) return std::nullopt;
  // Rotation matrices from OpenCV can be slightly off SO(3); project.
  e.camera_pose.linear() = NearestRotation(e.camera_pose.linear());
  e.marker_pose.linear() = NearestRotation(e.marker_pose.linear());
  return e;
}

}  // namespace grasp::calibrate
