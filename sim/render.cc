// Rendering (ray casting against the primitives, shading, the depth sensor model) and the labelled rectangles
// (grasp families projected into the image).
#include <grasp/sim/synth.h>

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include <grasp/core/math.h>
#include <grasp/sim/sampling.h>

namespace grasp::sim {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------------------------
// Rendering

RenderedScene RenderScene(const SynthScene& s, const SynthOptions& opt) {
  const Intrinsics& K = s.intrinsics;
  RenderedScene out;
  out.bgr.create(K.height, K.width, CV_8UC3);
  out.depth_true_m.create(K.height, K.width, CV_32F);
  out.object_index.create(K.height, K.width, CV_32S);
  const Eigen::Matrix3d R = s.table_from_camera.linear();
  const Vector3d o = s.table_from_camera.translation();
  std::mt19937_64 rng(s.seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> gauss(0, 1);
  const Vector3d cam_forward = R.col(2);
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const Vector3d d_cam = Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1).normalized();
      const Vector3d d = R * d_cam;
      double best = d.z() < 0 ? -o.z() / d.z() : 1e9;  // table plane z = 0
      Vector3d n = Vector3d::UnitZ();
      int hit = -1;
      for (size_t i = 0; i < s.objects.size(); ++i)
        for (const auto& prim : s.objects[i].primitives) {
          Vector3d pn;
          const double t = prim.Intersect(o, d, &pn);
          if (t > 0 && t < best) {
            best = t;
            n = pn;
            hit = static_cast<int>(i);
          }
        }
      const Vector3d p = o + best * d;
      out.depth_true_m.at<float>(v, u) = static_cast<float>(best * d.dot(cam_forward));
      out.object_index.at<int>(v, u) = hit;
      Vector3d albedo;
      if (hit >= 0) {
        albedo = s.objects[hit].albedo;
      } else {
        // Table texture: a faint wood-like grain plus fine noise.
        const double grain = 0.06 * std::sin(p.x() * 90 + 3 * std::sin(p.y() * 25)) + 0.03 * std::sin(p.y() * 210);
        albedo = s.table_albedo * (1 + grain);
      }
      const double lambert = std::max(0.0, n.dot(s.light_dir));
      const Vector3d half = (s.light_dir - d).normalized();
      const double spec = hit >= 0 ? 0.25 * std::pow(std::max(0.0, n.dot(half)), 40) : 0.0;
      Vector3d c = albedo * (s.ambient + s.diffuse * lambert) + Vector3d::Constant(spec);
      for (int k = 0; k < 3; ++k) c[k] = std::clamp(c[k] + 0.012 * gauss(rng), 0.0, 1.0);
      out.bgr.at<cv::Vec3b>(v, u) =
          cv::Vec3b(static_cast<uchar>(std::lround(255 * c[2])), static_cast<uchar>(std::lround(255 * c[1])),
                    static_cast<uchar>(std::lround(255 * c[0])));
    }
  }
  // Sensor model.
  out.depth_m = out.depth_true_m.clone();
  for (int v = 0; v < K.height; ++v) {
    float* row = out.depth_m.ptr<float>(v);
    const float* truth = out.depth_true_m.ptr<float>(v);
    for (int u = 0; u < K.width; ++u) {
      const double z = truth[u];
      row[u] = static_cast<float>(z + (opt.depth_noise_a_m + opt.depth_noise_b_per_m * z * z) * gauss(rng));
    }
    // Stereo shadow: pixel u is unseen by the second imager when some nearer pixel q to its right occludes it,
    // i.e. q - u < f B (1/z_q - 1/z_u).
    for (int u = 0; u < K.width; ++u) {
      const double zu = truth[u];
      for (int q = u + 1; q < std::min(K.width, u + 40); ++q) {
        const double zq = truth[q];
        if (zq < zu - 0.005 && (q - u) < K.fx * opt.stereo_baseline_m * (1 / zq - 1 / zu)) {
          row[u] = 0;
          break;
        }
      }
    }
  }
  std::uniform_real_distribution<double> uni(0, 1);
  const int drops = static_cast<int>(opt.dropout_fraction * K.width * K.height / 6);
  for (int i = 0; i < drops; ++i) {  // small blobs of dropout
    const int u = static_cast<int>(uni(rng) * K.width), v = static_cast<int>(uni(rng) * K.height);
    cv::circle(out.depth_m, {u, v}, 1, cv::Scalar(0), -1);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// Labels

GraspRect ProjectGrasp(const SynthScene& s, const Vector3d& center, const Vector3d& axis, double opening,
                       double plate) {
  const Isometry3d camera_from_table = s.table_from_camera.inverse();
  const auto px = [&](const Vector3d& p) { return s.intrinsics.Project(camera_from_table * p); };
  const Vector3d across = Vector3d::UnitZ().cross(axis).normalized();
  const Eigen::Vector2d c = px(center);
  const Eigen::Vector2d a = px(center + axis * opening / 2) - px(center - axis * opening / 2);
  const Eigen::Vector2d b = px(center + across * plate / 2) - px(center - across * plate / 2);
  GraspRect r;
  r.x = c.x();
  r.y = c.y();
  r.theta = WrapAngle(std::atan2(-a.y(), a.x()));
  r.w = a.norm();
  // Plate extent measured across the projected closing axis.
  const Eigen::Vector2d ua = a.normalized();
  r.h = std::fabs(ua.x() * b.y() - ua.y() * b.x());
  return r;
}

std::vector<LabelledGrasp> PositiveRects(const SynthScene& s, const SynthOptions& opt, std::mt19937_64* rng) {
  std::vector<LabelledGrasp> out;
  for (const auto& o : s.objects)
    for (const auto& f : o.families) {
      Vector3d top_c0 = f.center_from_m, top_c1 = f.center_to_m;
      top_c0.z() = top_c1.z() = f.top_height_m;  // rectangles are drawn where the camera sees the jaws close in
      if (f.type == GraspFamily::Type::kRevolute) {
        const double phase = Uniform(*rng, 0, kPi / 4);
        for (int k = 0; k < 4; ++k) {
          const double a = phase + kPi * k / 4;
          const Vector3d axis(std::cos(a), std::sin(a), 0);
          if (!JawsFree(s.objects, f.center_from_m, axis, f.width_m + 2 * opt.gripper.clearance_m, f.grasp_height_m,
                        f.top_height_m, opt.gripper))
            continue;
          out.push_back(MakeLabelled(ProjectGrasp(s, top_c0, axis, f.opening_m, opt.gripper.plate_size_m)));
        }
      } else {
        const double len = (f.center_to_m - f.center_from_m).norm();
        const int n = std::clamp(static_cast<int>(len / 0.02) + 1, 1, 4);
        for (int k = 0; k < n; ++k) {
          const double t = n == 1 ? 0.5 : (k + Uniform(*rng, 0.2, 0.8)) / n;
          const Vector3d c = top_c0 + t * (top_c1 - top_c0);
          out.push_back(MakeLabelled(ProjectGrasp(s, c, f.closing_axis, f.opening_m, opt.gripper.plate_size_m)));
        }
      }
    }
  return out;
}

std::vector<LabelledGrasp> NegativeRects(const SynthScene& s, const SynthOptions& opt, std::mt19937_64* rng) {
  std::vector<LabelledGrasp> out;
  const double plate = opt.gripper.plate_size_m;
  for (const auto& o : s.objects) {
    const Primitive& p = o.primitives.front();
    Vector3d c = p.table_from_primitive.translation();
    c.z() = TopHeight(p);
    const Eigen::Matrix3d R = p.table_from_primitive.linear();
    Vector3d long_axis = (p.type == Primitive::Type::kCylinder && std::fabs(R(2, 2)) < 0.5) ? R.col(2) : R.col(0);
    long_axis.z() = 0;
    if (long_axis.norm() < 1e-6) long_axis = Vector3d::UnitX();
    long_axis.normalize();
    const Vector3d across = Vector3d::UnitZ().cross(long_axis);
    // Closing along the long axis: the jaws cannot span it.
    out.push_back(MakeLabelled(ProjectGrasp(s, c, long_axis, opt.gripper.max_opening_m, plate)));
    // Across, but shifted off the object along the closing line so one jaw lands on it.
    const double shift = (o.families.empty() ? 0.02 : o.families.front().opening_m) * Uniform(*rng, 0.7, 1.0);
    out.push_back(MakeLabelled(ProjectGrasp(s, c + across * shift, across, opt.gripper.max_opening_m, plate)));
    if (!o.graspable())  // too wide for the gripper in every direction
      out.push_back(MakeLabelled(ProjectGrasp(s, c, across, opt.gripper.max_opening_m, plate)));
  }
  return out;
}

}  // namespace grasp::sim
