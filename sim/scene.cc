// Scene generation: primitives (containment, ray intersection), random scenes of the object kinds and the grasp
// families their shapes allow.
#include <grasp/sim/synth.h>

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/sim/sampling.h>

namespace grasp::sim {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------------------------
// Primitives

bool Primitive::Contains(const Vector3d& p_in_table, double inflate) const {
  const Vector3d p = table_from_primitive.inverse() * p_in_table;
  if (type == Type::kBox)
    return std::fabs(p.x()) <= size_m.x() / 2 + inflate && std::fabs(p.y()) <= size_m.y() / 2 + inflate &&
           std::fabs(p.z()) <= size_m.z() / 2 + inflate;
  return p.head<2>().norm() <= radius_m + inflate && std::fabs(p.z()) <= length_m / 2 + inflate;
}

double Primitive::Intersect(const Vector3d& o_t, const Vector3d& d_t, Vector3d* normal) const {
  const Isometry3d inv = table_from_primitive.inverse();
  const Vector3d o = inv * o_t;
  const Vector3d d = inv.linear() * d_t;
  const Eigen::Matrix3d R = table_from_primitive.linear();
  if (type == Type::kBox) {
    double t0 = -1e30, t1 = 1e30;
    int axis0 = -1;
    double sign0 = 0;
    for (int a = 0; a < 3; ++a) {
      const double h = size_m[a] / 2;
      if (std::fabs(d[a]) < 1e-15) {
        if (std::fabs(o[a]) > h) return -1;
        continue;
      }
      double ta = (-h - o[a]) / d[a], tb = (h - o[a]) / d[a];
      double s = -1;  // entering through the -h face
      if (ta > tb) {
        std::swap(ta, tb);
        s = 1;
      }
      if (ta > t0) {
        t0 = ta;
        axis0 = a;
        sign0 = s;
      }
      t1 = std::min(t1, tb);
      if (t0 > t1) return -1;
    }
    if (t0 <= 0 || axis0 < 0) return -1;
    Vector3d n = Vector3d::Zero();
    n[axis0] = sign0;
    *normal = R * n;
    return t0;
  }
  // Cylinder along local z: side x^2 + y^2 = r^2 for |z| <= L/2, caps at z = +-L/2.
  double best = -1;
  Vector3d bn = Vector3d::Zero();
  const double hl = length_m / 2, r = radius_m;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-15) {
    const double b = 2 * (o.x() * d.x() + o.y() * d.y());
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      const Vector3d p = o + t * d;
      if (t > 0 && std::fabs(p.z()) <= hl) {
        best = t;
        bn = Vector3d(p.x(), p.y(), 0).normalized();
      }
    }
  }
  if (std::fabs(d.z()) > 1e-15) {
    for (double zc : {-hl, hl}) {
      const double t = (zc - o.z()) / d.z();
      const Vector3d p = o + t * d;
      if (t > 0 && p.head<2>().squaredNorm() <= r * r && (best < 0 || t < best) && d.z() * zc < 0) {
        best = t;
        bn = Vector3d(0, 0, zc > 0 ? 1 : -1);
      }
    }
  }
  if (best > 0) *normal = R * bn;
  return best;
}

void SynthOptions::Check() const {
  intrinsics.Check("synth intrinsics");
  if (!(camera_height_min_m > 0.1 && camera_height_max_m >= camera_height_min_m))
    throw InputError("synth: camera height range must be above 0.1 m and ordered");
  if (!(camera_tilt_max_deg >= 0 && camera_tilt_max_deg < 45)) throw InputError("synth: tilt must be in [0, 45) deg");
  if (table_from_camera && !(table_from_camera->matrix().allFinite() && table_from_camera->translation().z() > 0.1 &&
                             table_from_camera->linear().col(2).z() < -std::cos(45 * kPi / 180)))
    throw InputError("synth: the fixed camera pose must be above the table (z > 0.1 m) looking down (within 45 deg)");
  if (min_objects < 1 || max_objects < min_objects || max_objects > 8)
    throw InputError("synth: object count range must satisfy 1 <= min <= max <= 8");
  gripper.Check("synth gripper");
  if (depth_format != "tiff" && depth_format != "png")
    throw InputError("synth: depth_format must be tiff or png (got " + depth_format + ")");
}

// ---------------------------------------------------------------------------------------------------------------
// Scene sampling

namespace {

Isometry3d Pose(double x, double y, double z, double yaw, const Eigen::Matrix3d& extra = Eigen::Matrix3d::Identity()) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix() * extra;
  T.translation() = Vector3d(x, y, z);
  return T;
}

Primitive Box(const Isometry3d& object_from_prim, const Isometry3d& table_from_object, Vector3d size) {
  Primitive p;
  p.type = Primitive::Type::kBox;
  p.table_from_primitive = table_from_object * object_from_prim;
  p.size_m = size;
  return p;
}

Primitive Cylinder(const Isometry3d& object_from_prim, const Isometry3d& table_from_object, double r, double len) {
  Primitive p;
  p.type = Primitive::Type::kCylinder;
  p.table_from_primitive = table_from_object * object_from_prim;
  p.radius_m = r;
  p.length_m = len;
  return p;
}

Vector3d HsvToRgb(double h, double s, double v) {
  cv::Mat hsv(1, 1, CV_32FC3, cv::Scalar(h * 360.0, s, v)), rgb;
  cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
  const cv::Vec3f c = rgb.at<cv::Vec3f>(0, 0);
  return {c[0], c[1], c[2]};
}

// Builds one object of a random kind at table pose (x, y, yaw). Returns its footprint radius via *radius.
SynthObject MakeObject(std::mt19937_64& rng, double x, double y, double yaw, double* radius) {
  SynthObject o;
  const int kind = UniformInt(rng, 0, 5);
  const Eigen::Matrix3d lying = AngleAxisd(kPi / 2, Vector3d::UnitY()).toRotationMatrix();  // local z -> table x
  switch (kind) {
    case 0: {  // box: mostly gripper-sized widths, sometimes wider than the gripper
      o.kind = "box";
      const double w = Uniform(rng, 0.0, 1.0) < 0.75 ? Uniform(rng, 0.010, 0.020) : Uniform(rng, 0.030, 0.060);
      const double l = Uniform(rng, std::max(0.035, 1.3 * w), 0.110), h = Uniform(rng, 0.012, 0.060);
      const Isometry3d T = Pose(x, y, h / 2, yaw);
      o.primitives.push_back(Box(Isometry3d::Identity(), T, {l, w, h}));
      *radius = 0.5 * std::hypot(l, w);
      break;
    }
    case 1: {  // upright cylinder (a can, a marker cap)
      o.kind = "cylinder_upright";
      const double r = Uniform(rng, 0.0, 1.0) < 0.7 ? Uniform(rng, 0.006, 0.010) : Uniform(rng, 0.018, 0.035);
      const double h = Uniform(rng, 0.020, 0.090);
      o.primitives.push_back(Cylinder(Isometry3d::Identity(), Pose(x, y, h / 2, yaw), r, h));
      *radius = r;
      break;
    }
    case 2: {  // lying cylinder (a marker, a dowel)
      o.kind = "cylinder_lying";
      const double r = Uniform(rng, 0.005, 0.011), len = Uniform(rng, 0.060, 0.140);
      o.primitives.push_back(Cylinder(Isometry3d::Identity(), Pose(x, y, r, yaw, lying), r, len));
      *radius = len / 2;
      break;
    }
    case 3: {  // L-shape: two bars of one height joined at a corner
      o.kind = "l_shape";
      const double w1 = Uniform(rng, 0.012, 0.020), w2 = Uniform(rng, 0.012, 0.020);
      const double l1 = Uniform(rng, 0.060, 0.100), l2 = Uniform(rng, 0.040, 0.080), h = Uniform(rng, 0.012, 0.035);
      const Isometry3d T = Pose(x, y, h / 2, yaw);
      // Arm 1 along +x from the corner, arm 2 along +y starting after arm 1's width.
      o.primitives.push_back(Box(Pose(l1 / 2 - l1 / 3, 0, 0, 0), T, {l1, w1, h}));
      o.primitives.push_back(Box(Pose(-l1 / 3 + w2 / 2, w1 / 2 + l2 / 2, 0, 0), T, {w2, l2, h}));
      *radius = std::hypot(l1, l2) * 0.75;
      break;
    }
    case 4: {  // pencil
      o.kind = "pencil";
      const double r = Uniform(rng, 0.0035, 0.0045), len = Uniform(rng, 0.140, 0.180);
      o.primitives.push_back(Cylinder(Isometry3d::Identity(), Pose(x, y, r, yaw, lying), r, len));
      *radius = len / 2;
      break;
    }
    default: {  // wrench: a flat handle with a wider head at each end
      o.kind = "wrench";
      const double len = Uniform(rng, 0.120, 0.170), w = Uniform(rng, 0.012, 0.018), t = Uniform(rng, 0.005, 0.008);
      const double head = Uniform(rng, 0.030, 0.040);
      const Isometry3d T = Pose(x, y, t / 2, yaw);
      o.primitives.push_back(Box(Isometry3d::Identity(), T, {len, w, t}));
      o.primitives.push_back(Box(Pose(len / 2 + head / 2 - 0.004, 0, 0, 0), T, {head, head, t}));
      o.primitives.push_back(Box(Pose(-len / 2 - head / 2 + 0.004, 0, 0, 0), T, {head * 0.85, head * 0.85, t}));
      *radius = len / 2 + head;
      break;
    }
  }
  o.albedo = HsvToRgb(Uniform(rng, 0, 1), Uniform(rng, 0.4, 0.95), Uniform(rng, 0.35, 0.95));
  return o;
}

// Families of a flat-lying box or lying cylinder primitive `prim` of object `oi`.
void AddLinearFamilies(const std::vector<SynthObject>& objects, const Primitive& prim, const GripperModel& g,
                       std::vector<GraspFamily>* out) {
  const Eigen::Matrix3d R = prim.table_from_primitive.linear();
  const Vector3d c = prim.table_from_primitive.translation();
  const double top = TopHeight(prim);
  struct Option {
    Vector3d closing, along;
    double width, length;
  };
  std::vector<Option> opts;
  if (prim.type == Primitive::Type::kBox) {
    // Horizontal local axes (the box rests flat: local z is vertical).
    opts.push_back({R.col(1), R.col(0), prim.size_m.y(), prim.size_m.x()});
    opts.push_back({R.col(0), R.col(1), prim.size_m.x(), prim.size_m.y()});
  } else {
    const Vector3d axis = R.col(2);  // horizontal
    opts.push_back({Vector3d::UnitZ().cross(axis).normalized(), axis, 2 * prim.radius_m, prim.length_m});
  }
  for (const Option& op : opts) {
    const double opening = op.width + 2 * g.clearance_m;
    if (opening > g.max_opening_m) continue;  // wider than the gripper: no family
    const double label_opening = std::min(g.max_opening_m, op.width + 2 * std::max(g.clearance_m, 0.006));
    const double grasp_h = g.GraspHeight(top);
    const double half = op.length / 2 - g.plate_size_m / 2;
    if (half < 0) continue;
    const int n = 41;
    std::vector<bool> ok(n);
    for (int i = 0; i < n; ++i) {
      const double s = n == 1 ? 0 : -half + 2 * half * i / (n - 1);
      Vector3d center = c + s * op.along;
      center.z() = grasp_h;
      ok[i] = JawsFree(objects, center, op.closing, opening, grasp_h, top, g);
    }
    for (int i = 0; i < n;) {  // each run of free positions is a family
      if (!ok[i]) {
        ++i;
        continue;
      }
      int j = i;
      while (j + 1 < n && ok[j + 1]) ++j;
      if (j > i || half == 0) {
        GraspFamily f;
        f.type = GraspFamily::Type::kParallel;
        const double s0 = -half + 2 * half * i / (n - 1), s1 = -half + 2 * half * j / (n - 1);
        f.center_from_m = c + s0 * op.along;
        f.center_to_m = c + s1 * op.along;
        f.center_from_m.z() = f.center_to_m.z() = grasp_h;
        Vector3d ax = op.closing;
        ax.z() = 0;
        f.closing_axis = ax.normalized();
        f.width_m = op.width;
        f.opening_m = label_opening;
        f.grasp_height_m = grasp_h;
        f.top_height_m = top;
        out->push_back(f);
      }
      i = j + 1;
    }
  }
}

}  // namespace

double TopHeight(const Primitive& p) {
  // Highest z of the primitive in the table frame (both kinds rest with axes aligned to z or horizontal).
  const Eigen::Matrix3d R = p.table_from_primitive.linear();
  const double cz = p.table_from_primitive.translation().z();
  if (p.type == Primitive::Type::kBox) {
    double ext = 0;
    for (int a = 0; a < 3; ++a) ext += std::fabs(R(2, a)) * p.size_m[a] / 2;
    return cz + ext;
  }
  const double axial = std::fabs(R(2, 2));
  return cz + axial * p.length_m / 2 + std::sqrt(std::max(0.0, 1 - axial * axial)) * p.radius_m;
}

bool JawsFree(const std::vector<SynthObject>& objects, const Vector3d& center, const Vector3d& axis, double opening,
              double grasp_height, double top, const GripperModel& g) {
  const Vector3d across = Vector3d::UnitZ().cross(axis).normalized();
  for (double side : {-1.0, 1.0}) {
    const Vector3d jaw = center + side * axis * (opening / 2 + g.finger_width_m / 2);
    for (double a : {-0.5, 0.0, 0.5})
      for (double b : {-0.5, -0.25, 0.0, 0.25, 0.5})
        for (double z : {grasp_height, 0.5 * (grasp_height + top), top + 0.002}) {
          Vector3d p = jaw + a * g.finger_width_m * axis + b * g.plate_size_m * across;
          p.z() = z;
          for (const auto& o : objects)
            for (const auto& prim : o.primitives)
              if (prim.Contains(p, 0.0005)) return false;
        }
  }
  return true;
}

void ComputeGraspFamilies(std::vector<SynthObject>* objects, const GripperModel& g) {
  for (auto& o : *objects) {
    o.families.clear();
    for (const auto& prim : o.primitives) {
      const bool upright =
          prim.type == Primitive::Type::kCylinder && std::fabs(prim.table_from_primitive.linear()(2, 2)) > 0.99;
      if (upright) {
        const double width = 2 * prim.radius_m;
        if (width + 2 * g.clearance_m > g.max_opening_m) continue;
        const double top = TopHeight(prim);
        const double grasp_h = g.GraspHeight(top);
        Vector3d c = prim.table_from_primitive.translation();
        c.z() = grasp_h;
        // Keep the family when at least one closing direction is free.
        int free = 0;
        for (int k = 0; k < 12; ++k) {
          const double a = kPi * k / 12;
          if (JawsFree(*objects, c, {std::cos(a), std::sin(a), 0}, width + 2 * g.clearance_m, grasp_h, top, g)) ++free;
        }
        if (free == 0) continue;
        GraspFamily f;
        f.type = GraspFamily::Type::kRevolute;
        f.center_from_m = f.center_to_m = c;
        f.width_m = width;
        f.opening_m = std::min(g.max_opening_m, width + 2 * std::max(g.clearance_m, 0.006));
        f.grasp_height_m = grasp_h;
        f.top_height_m = top;
        o.families.push_back(f);
      } else {
        AddLinearFamilies(*objects, prim, g, &o.families);
      }
    }
  }
}

SynthScene GenerateScene(const std::string& id, uint64_t seed, int first_object_id, const SynthOptions& opt) {
  opt.Check();
  std::mt19937_64 rng(seed);
  for (int attempt = 0; attempt < 200; ++attempt) {
    SynthScene s;
    s.id = id;
    s.seed = seed;
    s.intrinsics = opt.intrinsics;
    // Camera: above the table looking down, tilted by up to camera_tilt_max_deg, any yaw.
    const double height = Uniform(rng, opt.camera_height_min_m, opt.camera_height_max_m);
    const double yaw = Uniform(rng, -kPi, kPi);
    const double tilt = Uniform(rng, 0, opt.camera_tilt_max_deg) * kPi / 180;
    const double tilt_dir = Uniform(rng, -kPi, kPi);
    Eigen::Matrix3d down;  // camera axes in the table frame for a camera looking straight down
    down.col(0) = Vector3d(1, 0, 0);
    down.col(1) = Vector3d(0, -1, 0);
    down.col(2) = Vector3d(0, 0, -1);
    const Eigen::Matrix3d R = AngleAxisd(tilt, Vector3d(std::cos(tilt_dir), std::sin(tilt_dir), 0)).toRotationMatrix() *
                              AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix() * down;
    s.table_from_camera.linear() = R;
    s.table_from_camera.translation() = Vector3d(Uniform(rng, -0.05, 0.05), Uniform(rng, -0.05, 0.05), height);
    if (opt.table_from_camera) s.table_from_camera = *opt.table_from_camera;  // the draws above keep the stream
    // Where the optical axis meets the table: objects go around it.
    const Vector3d o = s.table_from_camera.translation(), d = s.table_from_camera.linear().col(2);
    const Vector3d centre = o + (-o.z() / d.z()) * d;
    const double half_w = 0.5 * o.z() * opt.intrinsics.width / opt.intrinsics.fx;
    const double half_h = 0.5 * o.z() * opt.intrinsics.height / opt.intrinsics.fy;
    const double spread = std::min(half_w, half_h) * 0.6;

    const int n = UniformInt(rng, opt.min_objects, opt.max_objects);
    std::vector<std::pair<Vector3d, double>> placed;
    for (int i = 0; i < n; ++i) {
      const int max_tries = opt.reach ? 400 : 40;  // the annulus rejects more draws
      for (int tries = 0; tries < max_tries; ++tries) {
        const double r0 = spread * std::sqrt(Uniform(rng, 0, 1)), a0 = Uniform(rng, -kPi, kPi);
        const double x = centre.x() + r0 * std::cos(a0), y = centre.y() + r0 * std::sin(a0);
        double radius = 0;
        std::mt19937_64 probe = rng;  // sample the object, check its footprint, keep it if it fits
        SynthObject obj = MakeObject(probe, x, y, Uniform(probe, -kPi, kPi), &radius);
        bool clash = false;
        for (const auto& [p, r] : placed)
          if ((p.head<2>() - Eigen::Vector2d(x, y)).norm() < r + radius + 0.01) clash = true;
        rng = probe;
        if (clash) continue;
        if (opt.reach) {  // only where the arm works (draws nothing more: `grasp synth` keeps its stream)
          const double r = (Eigen::Vector2d(x, y) - opt.reach->centre).norm();
          if (r - radius < opt.reach->r_min_m || r + radius > opt.reach->r_max_m) continue;
        }
        if (opt.only_graspable_objects) {
          std::vector<SynthObject> alone = {obj};
          ComputeGraspFamilies(&alone, opt.gripper);
          if (!alone[0].graspable()) continue;
        }
        // Every part of the object must be in view.
        bool in_view = true;
        const Isometry3d camera_from_table = s.table_from_camera.inverse();
        for (const auto& prim : obj.primitives)
          for (double sx : {-1.0, 1.0})
            for (double sy : {-1.0, 1.0}) {
              const double ext = prim.type == Primitive::Type::kBox ? 0.5 * prim.size_m.head<2>().norm()
                                                                    : std::max(prim.radius_m, prim.length_m / 2);
              Vector3d p = prim.table_from_primitive.translation() + Vector3d(sx * ext, sy * ext, 0);
              const Eigen::Vector2d uv = opt.intrinsics.Project(camera_from_table * p);
              if (uv.x() < 8 || uv.y() < 8 || uv.x() > opt.intrinsics.width - 8 || uv.y() > opt.intrinsics.height - 8)
                in_view = false;
            }
        if (!in_view) continue;
        obj.object_id = first_object_id + static_cast<int>(s.objects.size());
        placed.push_back({Vector3d(x, y, 0), radius});
        s.objects.push_back(std::move(obj));
        break;
      }
    }
    if (s.objects.empty()) continue;
    ComputeGraspFamilies(&s.objects, opt.gripper);
    if (std::none_of(s.objects.begin(), s.objects.end(), [](const SynthObject& ob) { return ob.graspable(); }))
      continue;
    // Lighting and table.
    const double el = Uniform(rng, 35, 85) * kPi / 180, az = Uniform(rng, -kPi, kPi);
    s.light_dir = Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    s.ambient = Uniform(rng, 0.25, 0.5);
    s.diffuse = Uniform(rng, 0.45, 0.75);
    s.table_albedo = HsvToRgb(Uniform(rng, 0.05, 0.15), Uniform(rng, 0.0, 0.35), Uniform(rng, 0.55, 0.9));
    return s;
  }
  throw InputError("synth: could not place a graspable object after 200 attempts (gripper opening " +
                   std::to_string(opt.gripper.max_opening_m * 1000) + " mm too small?)");
}

}  // namespace grasp::sim
