// The 5-D grasp rectangle and its conversion from and to Cornell's four corners.
//
// Conventions (pixels of the original image, y pointing down):
//   (x, y)  centre of the rectangle;
//   theta   angle of the closing direction (the line along which the jaws move) from the image's +x axis,
//           counter-clockwise as seen on screen: theta = atan2(-dy, dx) for a closing direction (dx, dy);
//           kept in [0, pi) since a grasp and its 180-degree turn are the same grasp;
//   w       opening: the rectangle's extent along the closing direction;
//   h       jaw size: the extent along a gripper plate (perpendicular to the closing direction).
//
// Cornell's cpos/cneg files list four corners per rectangle. Drawn on the real images (see the README), the first
// edge, vertex 1 -> 2, runs along the closing direction, so its length is w; the second edge, 2 -> 3, runs along a
// plate and its length is h. ToCorners() emits corners in the same order.
#pragma once

#include <array>

#include <Eigen/Core>

namespace grasp {

using Vec2 = Eigen::Vector2d;
using Corners = std::array<Vec2, 4>;

struct GraspRect {
  double x = 0, y = 0;  // centre, pixels
  double theta = 0;     // radians in [0, pi), closing direction, CCW on screen
  double w = 0;         // opening along theta, pixels
  double h = 0;         // jaw size across theta, pixels
  double score = 1.0;   // detector confidence or 1 for labels

  // Unit vector of the closing direction in image coordinates (y down).
  Vec2 ClosingAxis() const;
  // Unit vector along a plate in image coordinates (closing axis turned by +90 degrees on screen).
  Vec2 PlateAxis() const;
  Vec2 Center() const { return {x, y}; }
};

// Wraps an angle into [0, pi).
double WrapAngle(double theta);
// Smallest difference between two grasp angles modulo pi, in [0, pi/2].
double AngleDiffModPi(double a, double b);

// Corners in Cornell order: c0 -> c1 along the closing direction (length w), c1 -> c2 along a plate (length h).
Corners ToCorners(const GraspRect& r);
// Centre = mean of the four corners; theta from edge c0 -> c1; w = |c1 - c0|; h = |c2 - c1|.
GraspRect FromCorners(const Corners& c);

}  // namespace grasp
