// Hand-built synthetic scenes for tests: a camera above the table and boxes with known geometry.
#pragma once

#include <Eigen/Geometry>

#include <grasp/sim/synth.h>

namespace grasp::test {

// A camera `height_m` above the table point (x, y), looking straight down and then tilted by `tilt_rad` about
// `tilt_axis` (table frame).
inline sim::SynthScene CameraAboveTable(double height_m = 0.5, double tilt_rad = 0,
                                        const Eigen::Vector3d& tilt_axis = Eigen::Vector3d::UnitX(), double x = 0,
                                        double y = 0) {
  sim::SynthScene s;
  s.id = "pcd5000";
  s.intrinsics = Intrinsics::RealSenseD435();
  Eigen::Matrix3d down;
  down.col(0) = Eigen::Vector3d(1, 0, 0);
  down.col(1) = Eigen::Vector3d(0, -1, 0);
  down.col(2) = Eigen::Vector3d(0, 0, -1);
  s.table_from_camera.linear() = Eigen::AngleAxisd(tilt_rad, tilt_axis.normalized()).toRotationMatrix() * down;
  s.table_from_camera.translation() = Eigen::Vector3d(x, y, height_m);
  return s;
}

// A box of size l x w x h resting on the table at (x, y), turned by `yaw` about the vertical.
inline sim::SynthObject BoxOnTable(double l, double w, double h, double yaw, double x = 0, double y = 0, int id = 1) {
  sim::SynthObject o;
  o.object_id = id;
  o.kind = "box";
  sim::Primitive p;
  p.type = sim::Primitive::Type::kBox;
  p.size_m = Eigen::Vector3d(l, w, h);
  p.table_from_primitive.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.table_from_primitive.translation() = Eigen::Vector3d(x, y, h / 2);
  o.primitives.push_back(p);
  return o;
}

// An upright cylinder of `radius` and `height` standing on the table at (x, y).
inline sim::SynthObject UprightCylinderOnTable(double radius, double height, double x = 0, double y = 0, int id = 0) {
  sim::SynthObject o;
  o.object_id = id;
  o.kind = "cylinder_upright";
  sim::Primitive p;
  p.type = sim::Primitive::Type::kCylinder;
  p.radius_m = radius;
  p.length_m = height;
  p.table_from_primitive.translation() = Eigen::Vector3d(x, y, height / 2);
  o.primitives.push_back(p);
  return o;
}

}  // namespace grasp::test
