#include <grasp/detect/grasp_rect.h>

#include <cmath>

#include <grasp/core/math.h>

namespace grasp {

Vec2 GraspRect::ClosingAxis() const { return {std::cos(theta), -std::sin(theta)}; }
Vec2 GraspRect::PlateAxis() const {
  const Vec2 u = ClosingAxis();
  return {-u.y(), u.x()};
}

double WrapAngle(double theta) {
  double t = std::fmod(theta, kPi);
  if (t < 0) t += kPi;
  if (t >= kPi) t -= kPi;  // fmod can return exactly pi after the shift for tiny negatives
  return t;
}

double AngleDiffModPi(double a, double b) {
  double d = std::fmod(std::fabs(a - b), kPi);
  return std::min(d, kPi - d);
}

Corners ToCorners(const GraspRect& r) {
  const Vec2 c = r.Center();
  const Vec2 u = r.ClosingAxis() * (r.w / 2);
  const Vec2 v = r.PlateAxis() * (r.h / 2);
  return {c - u - v, c + u - v, c + u + v, c - u + v};
}

GraspRect FromCorners(const Corners& c) {
  GraspRect r;
  const Vec2 centre = (c[0] + c[1] + c[2] + c[3]) / 4.0;
  r.x = centre.x();
  r.y = centre.y();
  const Vec2 d = c[1] - c[0];
  r.theta = WrapAngle(std::atan2(-d.y(), d.x()));
  r.w = d.norm();
  r.h = (c[2] - c[1]).norm();
  return r;
}

}  // namespace grasp
