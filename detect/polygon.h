// Exact area of intersection of convex polygons (Sutherland-Hodgman clipping) and the IoU of rotated rectangles.
#pragma once

#include <vector>

#include <grasp/detect/grasp_rect.h>

namespace grasp {

using Polygon = std::vector<Vec2>;

// Signed area (shoelace): positive for counter-clockwise vertices in a y-up frame.
double SignedArea(const Polygon& p);
// Clips convex `subject` by convex `clipper` (both any orientation); returns the intersection polygon.
Polygon ClipConvex(const Polygon& subject, const Polygon& clipper);
// Intersection over union of two convex polygons (any orientation). 0 when the union is degenerate.
double ConvexIoU(const Polygon& a, const Polygon& b);
double RectIoU(const GraspRect& a, const GraspRect& b);
Polygon ToPolygon(const Corners& c);

}  // namespace grasp
