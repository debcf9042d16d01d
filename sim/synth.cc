#include <grasp/sim/synth.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <grasp/detect/dataset.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>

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
  if (table_from_camera &&
      !(table_from_camera->matrix().allFinite() && table_from_camera->translation().z() > 0.1 &&
        table_from_camera->linear().col(2).z() < -std::cos(45 * M_PI / 180)))
    throw InputError("synth: the fixed camera pose must be above the table (z > 0.1 m) looking down (within 45 deg)");
  if (min_objects < 1 || max_objects < min_objects || max_objects > 8)
    throw InputError("synth: object count range must satisfy 1 <= min <= max <= 8");
  gripper.Check("synth gripper");
  if (depth_format != "tiff" && depth_format != "png")
    throw InputError("synth: --depth-format must be tiff or png (got " + depth_format + ")");
}

// ---------------------------------------------------------------------------------------------------------------
// Scene sampling

namespace {

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * std::generate_canonical<double, 53>(rng);
}
int UniformInt(std::mt19937_64& rng, int lo, int hi) {  // inclusive
  return lo + static_cast<int>(std::floor(Uniform(rng, 0, 1) * (hi - lo + 1) - 1e-12));
}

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
  const Eigen::Matrix3d lying = AngleAxisd(M_PI / 2, Vector3d::UnitY()).toRotationMatrix();  // local z -> table x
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
      const bool upright = prim.type == Primitive::Type::kCylinder &&
                           std::fabs(prim.table_from_primitive.linear()(2, 2)) > 0.99;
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
          const double a = M_PI * k / 12;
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
    const double yaw = Uniform(rng, -M_PI, M_PI);
    const double tilt = Uniform(rng, 0, opt.camera_tilt_max_deg) * M_PI / 180;
    const double tilt_dir = Uniform(rng, -M_PI, M_PI);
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
        const double r0 = spread * std::sqrt(Uniform(rng, 0, 1)), a0 = Uniform(rng, -M_PI, M_PI);
        const double x = centre.x() + r0 * std::cos(a0), y = centre.y() + r0 * std::sin(a0);
        double radius = 0;
        std::mt19937_64 probe = rng;  // sample the object, check its footprint, keep it if it fits
        SynthObject obj = MakeObject(probe, x, y, Uniform(probe, -M_PI, M_PI), &radius);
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
    const double el = Uniform(rng, 35, 85) * M_PI / 180, az = Uniform(rng, -M_PI, M_PI);
    s.light_dir = Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    s.ambient = Uniform(rng, 0.25, 0.5);
    s.diffuse = Uniform(rng, 0.45, 0.75);
    s.table_albedo = HsvToRgb(Uniform(rng, 0.05, 0.15), Uniform(rng, 0.0, 0.35), Uniform(rng, 0.55, 0.9));
    return s;
  }
  throw InputError("synth: could not place a graspable object after 200 attempts (gripper opening " +
                   std::to_string(opt.gripper.max_opening_m * 1000) + " mm too small?)");
}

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
      out.bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uchar>(std::lround(255 * c[2])),
                                              static_cast<uchar>(std::lround(255 * c[1])),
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

GraspRect ProjectGrasp(const SynthScene& s, const Vector3d& center, const Vector3d& axis, double opening, double plate) {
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
        const double phase = Uniform(*rng, 0, M_PI / 4);
        for (int k = 0; k < 4; ++k) {
          const double a = phase + M_PI * k / 4;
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

// ---------------------------------------------------------------------------------------------------------------
// JSON

namespace {

nlohmann::json Vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json Mat4(const Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}
Vector3d VecFrom(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
Isometry3d Mat4From(const nlohmann::json& j) {
  Isometry3d T = Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = j.at(r).at(c).get<double>();
  return T;
}

}  // namespace

nlohmann::json ToJson(const SynthScene& s) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : s.objects) {
    nlohmann::json prims = nlohmann::json::array(), fams = nlohmann::json::array();
    for (const auto& p : o.primitives) {
      if (p.type == Primitive::Type::kBox)
        prims.push_back({{"type", "box"}, {"table_from_primitive", Mat4(p.table_from_primitive)},
                         {"size_m", Vec(p.size_m)}});
      else
        prims.push_back({{"type", "cylinder"}, {"table_from_primitive", Mat4(p.table_from_primitive)},
                         {"radius_m", p.radius_m}, {"length_m", p.length_m}});
    }
    for (const auto& f : o.families) {
      nlohmann::json fj = {{"type", f.type == GraspFamily::Type::kParallel ? "parallel" : "revolute"},
                           {"width_m", f.width_m},
                           {"opening_m", f.opening_m},
                           {"grasp_height_m", f.grasp_height_m},
                           {"top_height_m", f.top_height_m}};
      if (f.type == GraspFamily::Type::kParallel) {
        fj["center_from_m"] = Vec(f.center_from_m);
        fj["center_to_m"] = Vec(f.center_to_m);
        fj["closing_axis"] = Vec(f.closing_axis);
      } else {
        fj["center_m"] = Vec(f.center_from_m);
      }
      fams.push_back(fj);
    }
    objects.push_back({{"object_id", o.object_id}, {"kind", o.kind}, {"albedo_rgb", Vec(o.albedo)},
                       {"primitives", prims}, {"families", fams}});
  }
  return {{"id", s.id},
          {"seed", s.seed},
          {"intrinsics", ToJson(s.intrinsics)},
          {"table_from_camera", Mat4(s.table_from_camera)},
          {"camera_from_table", Mat4(s.table_from_camera.inverse())},
          {"light_dir_in_table", Vec(s.light_dir)},
          {"objects", objects}};
}

SynthScene SynthSceneFromJson(const nlohmann::json& j, const std::string& where) {
  SynthScene s;
  try {
    s.id = j.at("id").get<std::string>();
    s.seed = j.value("seed", uint64_t{0});
    s.intrinsics = IntrinsicsFromJson(j.at("intrinsics"), where + ": " + s.id);
    s.table_from_camera = Mat4From(j.at("table_from_camera"));
    if (j.contains("light_dir_in_table")) s.light_dir = VecFrom(j["light_dir_in_table"]);
    for (const auto& oj : j.at("objects")) {
      SynthObject o;
      o.object_id = oj.at("object_id").get<int>();
      o.kind = oj.at("kind").get<std::string>();
      if (oj.contains("albedo_rgb")) o.albedo = VecFrom(oj["albedo_rgb"]);
      for (const auto& pj : oj.at("primitives")) {
        Primitive p;
        p.table_from_primitive = Mat4From(pj.at("table_from_primitive"));
        if (pj.at("type") == "box") {
          p.type = Primitive::Type::kBox;
          p.size_m = VecFrom(pj.at("size_m"));
        } else {
          p.type = Primitive::Type::kCylinder;
          p.radius_m = pj.at("radius_m").get<double>();
          p.length_m = pj.at("length_m").get<double>();
        }
        o.primitives.push_back(p);
      }
      for (const auto& fj : oj.at("families")) {
        GraspFamily f;
        f.width_m = fj.at("width_m").get<double>();
        f.opening_m = fj.at("opening_m").get<double>();
        f.grasp_height_m = fj.at("grasp_height_m").get<double>();
        f.top_height_m = fj.at("top_height_m").get<double>();
        if (fj.at("type") == "parallel") {
          f.type = GraspFamily::Type::kParallel;
          f.center_from_m = VecFrom(fj.at("center_from_m"));
          f.center_to_m = VecFrom(fj.at("center_to_m"));
          f.closing_axis = VecFrom(fj.at("closing_axis"));
        } else {
          f.type = GraspFamily::Type::kRevolute;
          f.center_from_m = f.center_to_m = VecFrom(fj.at("center_m"));
        }
        o.families.push_back(f);
      }
      s.objects.push_back(std::move(o));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": malformed scene: " + e.what());
  }
  return s;
}

SynthSummary WriteSynthDataset(const std::filesystem::path& out_dir, int count, uint64_t seed, const SynthOptions& opt,
                               int first_id) {
  opt.Check();
  if (count < 1) throw InputError("synth: --count must be at least 1");
  if (first_id < 1035 || first_id + count - 1 > 9999)
    throw InputError("synth: ids must lie in 1035..9999 (Cornell uses 0000..1034); got " + std::to_string(first_id) +
                     ".." + std::to_string(first_id + count - 1));
  SynthSummary sum;
  nlohmann::json scenes = nlohmann::json::array();
  std::ostringstream ztxt;
  for (int i = 0; i < count; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "pcd%04d", first_id + i);
    const uint64_t scene_seed = seed * 0x100000001b3ULL + 0x51ed270b27ULL * static_cast<uint64_t>(i + 1);
    // Object ids: unique per scene so object-wise splits never share a synthetic object between folds.
    const int first_object = 100000 + (first_id + i) * 10;
    SynthScene s = GenerateScene(id, scene_seed, first_object, opt);
    RenderedScene r = RenderScene(s, opt);
    std::mt19937_64 rng(scene_seed + 7);
    const auto pos = PositiveRects(s, opt, &rng);
    const auto neg = NegativeRects(s, opt, &rng);
    WriteImageAtomic(out_dir / (std::string(id) + "r.png"), r.bgr);
    WriteDepth(out_dir / (std::string(id) + "d." + opt.depth_format), r.depth_m);
    WriteCornellRectFile(out_dir / (std::string(id) + "cpos.txt"), pos);
    WriteCornellRectFile(out_dir / (std::string(id) + "cneg.txt"), neg);
    // One z.txt line per rectangle, as in Cornell; the image's object is its first graspable one.
    int main_object = s.objects.front().object_id;
    std::string desc = s.objects.front().kind;
    for (const auto& o : s.objects)
      if (o.graspable()) {
        main_object = o.object_id;
        desc = o.kind;
        break;
      }
    for (size_t k = 0; k < pos.size() + neg.size(); ++k)
      ztxt << (first_id + i) << " " << main_object << " synthetic_" << desc << " none\n";
    scenes.push_back(ToJson(s));
    ++sum.scenes;
    sum.objects += static_cast<int>(s.objects.size());
    for (const auto& o : s.objects) sum.graspable_objects += o.graspable();
    sum.positives += static_cast<int>(pos.size());
    sum.negatives += static_cast<int>(neg.size());
  }
  const auto& g = opt.gripper;
  nlohmann::json root = {
      {"schema", "grasp-synth/1"},
      {"depth_kind", "z"},
      {"depth_file", opt.depth_format == "png" ? "pcdXXXXd.png, 16-bit millimetres" : "pcdXXXXd.tiff, float32 metres"},
      {"depth_holes", "0"},
      {"frames", "table: z up, table surface z = 0; camera: OpenCV (x right, y down, z forward); metres"},
      {"intrinsics", ToJson(opt.intrinsics)},
      {"gripper", ToJson(g)},
      {"seed", seed},
      {"first_id", first_id},
      {"scenes", scenes}};
  WriteFileAtomic(out_dir / "z.txt", ztxt.str());
  WriteFileAtomic(out_dir / "intrinsics.json", ToJson(opt.intrinsics).dump(1) + "\n");
  WriteFileAtomic(out_dir / "scene.json", root.dump(1) + "\n");
  return sum;
}

}  // namespace grasp::sim
