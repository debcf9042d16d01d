// The one plane type: n . p + offset_m = 0 with a unit normal n, in whatever frame the holder names (a table in
// the camera frame for the refiner, in the arm's base frame for the calibration).
#pragma once

#include <Eigen/Core>

namespace grasp {

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
  double offset_m = 0;                                // normal . p + offset_m = 0 on the plane (metres)
  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset_m; }
  // The same plane with its normal pointing the other way.
  Plane Flipped() const { return {-normal, -offset_m}; }
};

}  // namespace grasp
