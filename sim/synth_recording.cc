#include <grasp/core/math.h>
#include <grasp/sim/synth_recording.h>

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include <grasp/calibrate/recording_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>

namespace grasp::sim {
using namespace calibrate;
using namespace kinematics;

namespace {

Eigen::Matrix3d Rot(const Eigen::Vector3d& axis_angle) {
  const double a = axis_angle.norm();
  if (a < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, axis_angle / a).toRotationMatrix();
}
}  // namespace

MarkerSpec SynthRecordingOptions::DefaultMarker() {
  MarkerSpec m;
  m.kind = MarkerKind::kCharuco;
  m.cols = 5;
  m.rows = 5;
  m.square_m = 0.010;
  m.marker_m = 0.007;
  m.dictionary = "DICT_4X4_50";
  return m;
}

void SynthRecordingOptions::Check() const {
  if (num_poses < 2 || num_poses > 10000) throw InputError("synth-recording: num_poses must be in [2, 10000]");
  if (!(corner_noise_px >= 0) || !(robot_noise_mm >= 0) || !(robot_noise_deg >= 0))
    throw InputError("synth-recording: noise levels must be non-negative");
  if (!(tilt_deg >= 0 && tilt_deg < 80)) throw InputError("synth-recording: tilt_deg must be in [0, 80)");
  marker.Check("synth-recording: marker");
  intrinsics.Check("synth-recording: intrinsics");
  dobot.Check();
}

cv::Mat RenderMarkerView(const MarkerSpec& spec, const Intrinsics& k, const Eigen::Isometry3d& camera_from_marker,
                         double noise_grey, uint64_t seed) {
  // Pixels per metre of the drawn target: finer than the camera sees it, so that warping only averages.
  return RenderMarkerView(RenderTarget(spec, kTargetPxPerM), k, camera_from_marker, noise_grey, seed);
}

cv::Mat RenderMarkerView(const TargetImage& target, const Intrinsics& k, const Eigen::Isometry3d& camera_from_marker,
                         double noise_grey, uint64_t seed) {
  Eigen::Matrix3d kk;
  kk << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  Eigen::Matrix3d plane;  // marker (x, y, 1) on z = 0 -> camera pixel
  plane.col(0) = camera_from_marker.linear().col(0);
  plane.col(1) = camera_from_marker.linear().col(1);
  plane.col(2) = camera_from_marker.translation();
  const Eigen::Matrix3d h = kk * plane * target.image_from_marker.inverse();
  cv::Mat hm(3, 3, CV_64F);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) hm.at<double>(a, b) = h(a, b);
  // Supersampled warp (area averaging), then the optics' blur.
  const int ss = 4;
  cv::Mat s = (cv::Mat_<double>(3, 3) << ss, 0, (ss - 1) / 2.0, 0, ss, (ss - 1) / 2.0, 0, 0, 1);
  cv::Mat big;
  cv::warpPerspective(target.image, big, s * hm, cv::Size(k.width * ss, k.height * ss), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(110));
  cv::Mat img;
  cv::resize(big, img, cv::Size(k.width, k.height), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
  cv::Mat noisy;
  img.convertTo(noisy, CV_32F);
  cv::Mat noise(noisy.size(), CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, noise_grey);
  noisy += noise;
  noisy.convertTo(img, CV_8U);
  return img;
}

SynthRecording MakeSynthRecording(const SynthRecordingOptions& o) {
  o.Check();
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * uni(rng); };

  SynthRecording out;
  // Camera above the workspace, looking down (base_from_camera near a half turn about x), tilted up to 10 degrees.
  out.base_from_camera.linear() = Eigen::AngleAxisd(u(-kPi, kPi), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                  Rot(Eigen::Vector3d(u(-10, 10), u(-10, 10), 0) * kDeg) *
                                  Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  out.base_from_camera.translation() = Eigen::Vector3d(u(0.19, 0.25), u(-0.03, 0.03), u(0.40, 0.50));
  // Marker on the tool, printed face up (its z, into the board, points down), a few millimetres off the flange.
  out.flange_from_marker.linear() = Eigen::AngleAxisd(u(-kPi, kPi), Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                                    Rot(Eigen::Vector3d(u(-2, 2), u(-2, 2), 0) * kDeg) *
                                    Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  out.flange_from_marker.translation() = Eigen::Vector3d(u(-0.01, 0.01), u(-0.01, 0.01), u(0.005, 0.03));
  // Centre the board on its frame's origin neighbourhood: the ChArUco frame starts at a board corner.
  const CameraFile cam = CameraFile::Of(o.intrinsics);
  const Eigen::Isometry3d camera_from_base = out.base_from_camera.inverse();

  Recording& rec = out.recording;
  rec.setup = HandEyeSetup::kEyeToHand;
  rec.marker = o.marker;
  rec.camera = cam;
  if (o.motion == SynthMotion::kSixDof) {
    rec.arm.kind = ArmKind::kGeneric6Dof;
  } else {
    rec.arm.kind = ArmKind::kDobotMagician;
    rec.arm.dobot = o.dobot;
  }
  if (o.give_marker_height) rec.facts.marker_z_in_flange_m = out.flange_from_marker.translation().z();

  // Line for the degenerate case.
  const Eigen::Vector3d line_start(0.17, -0.06, 0.0), line_dir = Eigen::Vector3d(0.08, 0.12, 0.02).normalized();
  const double line_r = u(-90, 90);
  const int margin_px = 8;
  const std::vector<int> ids = o.marker.CornerIds();
  std::optional<TargetImage> target;
  if (!o.image_dir.empty()) target = RenderTarget(o.marker, kTargetPxPerM);
  int attempts = 0;
  while (static_cast<int>(out.true_base_from_flange.size()) < o.num_poses) {
    if (++attempts > 200000)
      throw InputError("synth-recording: could not find " + std::to_string(o.num_poses) +
                       " poses where the camera sees the whole marker");
    Eigen::Isometry3d base_from_flange = Eigen::Isometry3d::Identity();
    std::optional<DobotJoints> joints;
    if (o.motion == SynthMotion::kDobot) {
      const auto& l = o.dobot.limits;
      DobotJoints q{u(-60, 60), u(std::max(l.j2_min, 0.0), std::min(l.j2_max, 70.0)),
                    u(std::max(l.j3_min, -10.0), std::min(l.j3_max, 60.0)), u(l.j4_min, l.j4_max)};
      try {
        CheckJointLimits(q, o.dobot);
      } catch (const InputError&) {
        continue;
      }
      const DobotPose fk = ForwardKinematics(q, o.dobot);
      base_from_flange = BaseFromFlange(fk);
      joints = q;
    } else if (o.motion == SynthMotion::kSixDof) {
      base_from_flange.linear() = Rot(Eigen::Vector3d(u(-1, 1), u(-1, 1), 0) * o.tilt_deg * kDeg) *
                                  Eigen::AngleAxisd(u(-kPi, kPi), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      base_from_flange.translation() = Eigen::Vector3d(u(0.12, 0.32), u(-0.12, 0.12), u(-0.08, 0.12));
    } else {
      base_from_flange.linear() = Eigen::AngleAxisd(line_r * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      base_from_flange.translation() = line_start + u(0, 0.15) * line_dir;
    }
    const Eigen::Isometry3d camera_from_marker = camera_from_base * base_from_flange * out.flange_from_marker;
    // The printed face must look at the camera: the marker's z (into the board) points away from it.
    const Eigen::Vector3d centre = camera_from_marker * Eigen::Vector3d(o.marker.cols * o.marker.square_m / 2,
                                                                        o.marker.rows * o.marker.square_m / 2, 0);
    if (camera_from_marker.linear().col(2).dot(centre.normalized()) < 0.5) continue;
    bool inside = true;
    for (int id : ids) {
      const Eigen::Vector3d pc = camera_from_marker * o.marker.CornerInMarker(id);
      const Eigen::Vector2d px = cam.Project(pc);
      if (pc.z() < 0.1 || px.x() < margin_px || px.y() < margin_px || px.x() > o.intrinsics.width - margin_px ||
          px.y() > o.intrinsics.height - margin_px) {
        inside = false;
        break;
      }
    }
    if (!inside) continue;
    out.true_base_from_flange.push_back(base_from_flange);
    const int idx = static_cast<int>(out.true_base_from_flange.size()) - 1;

    RecordingView v;
    char name[16];
    std::snprintf(name, sizeof(name), "%03d", idx);
    v.name = name;
    // What the arm reports: the true pose off by its repeatability.
    Eigen::Isometry3d reported = base_from_flange;
    reported.translation() += Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) * o.robot_noise_mm * 1e-3;
    if (o.motion == SynthMotion::kSixDof) {
      reported.linear() =
          Rot(Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)) * o.robot_noise_deg * kDeg) * reported.linear();
      v.base_from_flange = reported;
    } else {
      const double r = std::atan2(base_from_flange.linear()(1, 0), base_from_flange.linear()(0, 0)) / kDeg +
                       gauss(rng) * o.robot_noise_deg;
      DobotPose dp{reported.translation().x() * 1e3, reported.translation().y() * 1e3, reported.translation().z() * 1e3,
                   r};
      v.dobot = dp;
      v.base_from_flange = BaseFromFlange(dp);
      v.joints = joints;
    }
    if (!o.image_dir.empty()) {
      const cv::Mat img =
          RenderMarkerView(*target, o.intrinsics, camera_from_marker, o.image_noise_grey, o.seed * 1000003 + idx);
      const std::filesystem::path p = o.image_dir / (v.name + ".png");
      WriteImageAtomic(p, img);  // creates the folder; OutputError naming the image when it cannot be written
      v.image = p.filename().string();
    } else {
      CornerObservation obs;
      for (int id : ids) {
        const Eigen::Vector2d px = cam.Project(camera_from_marker * o.marker.CornerInMarker(id));
        obs.ids.push_back(id);
        obs.pixels.push_back(px + Eigen::Vector2d(gauss(rng), gauss(rng)) * o.corner_noise_px);
      }
      v.corners = obs;
    }
    rec.views.push_back(v);
  }
  if (!o.image_dir.empty()) rec.folder = o.image_dir;
  rec.truth = {{"base_from_camera", MatrixToJson(out.base_from_camera)},
               {"flange_from_marker", MatrixToJson(out.flange_from_marker)},
               {"corner_noise_px", o.corner_noise_px},
               {"robot_noise_mm", o.robot_noise_mm},
               {"robot_noise_deg", o.robot_noise_deg},
               {"seed", o.seed}};
  return out;
}

std::string ToString(SynthMotion m) {
  switch (m) {
    case SynthMotion::kDobot:
      return "dobot";
    case SynthMotion::kSixDof:
      return "6dof";
    case SynthMotion::kCollinear:
      return "collinear";
  }
  return "";
}

SynthMotion SynthMotionFromString(const std::string& s, const std::string& where) {
  for (SynthMotion m : {SynthMotion::kDobot, SynthMotion::kSixDof, SynthMotion::kCollinear})
    if (ToString(m) == s) return m;
  throw InputError(where + ": the motion must be dobot, 6dof or collinear, got \"" + s + "\"");
}

void SaveSynthRecording(SynthRecording s, const SynthRecordingOptions& options, const std::filesystem::path& path) {
  if (!options.image_dir.empty()) {
    const auto rel = std::filesystem::relative(std::filesystem::absolute(options.image_dir),
                                               std::filesystem::absolute(path).parent_path());
    for (auto& v : s.recording.views) v.image = (rel / v.image).string();
  }
  SaveRecording(s.recording, path);
}

}  // namespace grasp::sim
