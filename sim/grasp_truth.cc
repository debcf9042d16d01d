#include <grasp/sim/grasp_truth.h>

#include <algorithm>
#include <cmath>

#include <grasp/core/math.h>

namespace grasp::sim {

using Eigen::Vector3d;

std::optional<FamilyError> NearestFamily(const SynthScene& scene, const TableGrasp& g) {
  std::optional<FamilyError> best;
  double best_score = 1e18;
  Vector3d axis = g.axis;
  axis.z() = 0;
  axis.normalize();
  for (size_t o = 0; o < scene.objects.size(); ++o)
    for (size_t f = 0; f < scene.objects[o].families.size(); ++f) {
      const GraspFamily& fam = scene.objects[o].families[f];
      const Eigen::Vector2d a = fam.center_from_m.head<2>(), b = fam.center_to_m.head<2>(), p = g.center.head<2>();
      const Eigen::Vector2d ab = b - a;
      const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      FamilyError e;
      e.object = static_cast<int>(o);
      e.family = static_cast<int>(f);
      e.center_m = (p - (a + t * ab)).norm();
      if (fam.type == GraspFamily::Type::kParallel) {
        const double c = std::fabs(axis.dot(fam.closing_axis.normalized()));
        e.angle_rad = std::acos(std::min(1.0, c));
      }
      e.width_m = std::fabs(g.opening_m - fam.width_m);
      const double score = e.center_m + e.angle_rad * 180 / kPi * 0.001;
      if (score < best_score) {
        best_score = score;
        best = e;
      }
    }
  return best;
}

ExactClosure ExactForceClosure(const SynthScene& scene, const TableGrasp& g, const GripperModel& gripper, double mu) {
  ExactClosure out;
  Vector3d u = g.axis;
  u.z() = 0;
  u.normalize();
  const double reach = gripper.max_opening_m / 2;
  struct Hit {
    bool ok = false;
    int object = -1;
    double t = 0;
    Vector3d n;
  };
  const auto first_hit = [&](double side) {
    Hit h;
    const Vector3d origin = g.center + side * reach * u, dir = -side * u;
    for (size_t o = 0; o < scene.objects.size(); ++o)
      for (const auto& prim : scene.objects[o].primitives) {
        if (prim.Contains(origin)) {  // the open jaw would already be inside something
          h.ok = false;
          h.object = -2;
          return h;
        }
        Vector3d n;
        const double t = prim.Intersect(origin, dir, &n);
        if (t > 0 && t < reach && (!h.ok || t < h.t)) {
          h = {true, static_cast<int>(o), t, n};
        }
      }
    return h;
  };
  const Hit a = first_hit(1), b = first_hit(-1);
  if (a.object == -2 || b.object == -2) {
    out.why = "the open jaws overlap an object (wider than the gripper opens)";
    return out;
  }
  if (!a.ok || !b.ok) {
    out.why = "the jaws close on nothing";
    return out;
  }
  if (a.object != b.object) {
    out.why = "the contacts are on two objects";
    return out;
  }
  out.width_m = 2 * reach - a.t - b.t;
  // Outward normals against the directions the jaws push back along: +u at the +side contact, -u at the other.
  Vector3d na = a.n, nb = b.n;
  out.angle1_rad = std::acos(std::clamp(na.normalized().dot(u), -1.0, 1.0));
  out.angle2_rad = std::acos(std::clamp(nb.normalized().dot(-u), -1.0, 1.0));
  const double cone = std::atan(mu);
  if (out.angle1_rad > cone || out.angle2_rad > cone) {
    out.why = "a contact normal lies outside the friction cone";
    return out;
  }
  double top = 0;
  for (const auto& prim : scene.objects[a.object].primitives) {
    Vector3d n;
    const double t = prim.Intersect(Vector3d(g.center.x(), g.center.y(), 10.0), Vector3d(0, 0, -1), &n);
    if (t > 0) top = std::max(top, 10.0 - t);
  }
  if (!JawsFree(scene.objects, g.center, u, gripper.max_opening_m, g.center.z(), std::max(top, g.center.z()),
                gripper)) {
    out.why = "an open finger collides with something";
    return out;
  }
  out.force_closure = true;
  return out;
}

}  // namespace grasp::sim
