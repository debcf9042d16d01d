#include <grasp/refine/antipodal_check.h>

#include <algorithm>
#include <cmath>

#include <grasp/core/math.h>

namespace grasp::refine {

AntipodalCheck CheckAntipodal(const AntipodalBaselinePrepared& p, const GraspRect& grasp, double friction_mu) {
  AntipodalCheck r;
  double margin_px = p.options.check_margin_px;
  if (!p.options.pixel_units) {
    const int cu = std::clamp(static_cast<int>(std::lround(grasp.x)), 0, p.z_filled.cols - 1);
    const int cv_ = std::clamp(static_cast<int>(std::lround(grasp.y)), 0, p.z_filled.rows - 1);
    const double z = p.z_filled.at<float>(cv_, cu);
    if (z > 0) margin_px = p.options.check_margin_mm / 1000 * 0.5 * (p.intrinsics.fx + p.intrinsics.fy) / z;
  }
  // The closing direction on screen: theta counter-clockwise with the image's y pointing down.
  const Eigen::Vector2d dir(std::cos(grasp.theta), -std::sin(grasp.theta));
  const Eigen::Vector2d c(grasp.x, grasp.y);
  const double reach = 0.5 * grasp.w + margin_px;
  const auto walk = [&](double sign, Eigen::Vector2d* contact) {
    // From the jaw at c + sign * reach * dir inwards to the centre, one pixel at a time.
    for (double t = reach; t >= 0; t -= 0.5) {
      const Eigen::Vector2d q = c + sign * t * dir;
      const int u = static_cast<int>(std::lround(q.x())), v = static_cast<int>(std::lround(q.y()));
      if (u < 0 || v < 0 || u >= p.edges.cols || v >= p.edges.rows) continue;
      if (p.edges.at<uchar>(v, u)) {
        *contact = Eigen::Vector2d(u, v);
        return true;
      }
    }
    return false;
  };
  const bool a = walk(-1, &r.contact1), b = walk(+1, &r.contact2);
  r.contacts_found = a && b && (r.contact2 - r.contact1).norm() > 0.5;
  if (!r.contacts_found) return r;
  const Eigen::Vector2d line = (r.contact2 - r.contact1).normalized();
  const auto normal = [&](const Eigen::Vector2d& q) {
    const int u = static_cast<int>(q.x()), v = static_cast<int>(q.y());
    return Eigen::Vector2d(p.gx.at<float>(v, u), p.gy.at<float>(v, u)).normalized();
  };
  // As in RunAntipodalBaseline: the jaw at contact1 pushes along +line, so its outward normal points along -line.
  r.angle1_deg = std::acos(std::clamp(normal(r.contact1).dot(-line), -1.0, 1.0)) / kDeg;
  r.angle2_deg = std::acos(std::clamp(normal(r.contact2).dot(line), -1.0, 1.0)) / kDeg;
  const double cone_deg = std::atan(friction_mu) / kDeg;
  r.antipodal = r.angle1_deg <= cone_deg && r.angle2_deg <= cone_deg;
  return r;
}

}  // namespace grasp::refine
