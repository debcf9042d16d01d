#include <grasp/detect/polygon.h>

#include <algorithm>
#include <cmath>

namespace grasp {

double SignedArea(const Polygon& p) {
  double s = 0;
  for (size_t i = 0, n = p.size(); i < n; ++i) {
    const Vec2& a = p[i];
    const Vec2& b = p[(i + 1) % n];
    s += a.x() * b.y() - b.x() * a.y();
  }
  return s / 2;
}

namespace {

Polygon CounterClockwise(Polygon p) {
  if (SignedArea(p) < 0) std::reverse(p.begin(), p.end());
  return p;
}

// Cross product sign of (b - a) x (p - a): >= 0 means p is on the inner side of the directed edge a -> b for a
// counter-clockwise clipper (points on the edge count as inside).
double Side(const Vec2& a, const Vec2& b, const Vec2& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

// Intersection of segment p -> q with the infinite line through a, b, given the side values of p and q.
Vec2 Intersect(const Vec2& p, const Vec2& q, double sp, double sq) {
  const double t = sp / (sp - sq);
  return p + t * (q - p);
}

}  // namespace

Polygon ClipConvex(const Polygon& subject_in, const Polygon& clipper_in) {
  Polygon out = CounterClockwise(subject_in);
  const Polygon clipper = CounterClockwise(clipper_in);
  const size_t n = clipper.size();
  for (size_t i = 0; i < n && !out.empty(); ++i) {
    const Vec2& a = clipper[i];
    const Vec2& b = clipper[(i + 1) % n];
    Polygon in;
    in.swap(out);
    Vec2 s = in.back();
    double ss = Side(a, b, s);
    for (const Vec2& e : in) {
      const double se = Side(a, b, e);
      if (se >= 0) {
        if (ss < 0) out.push_back(Intersect(s, e, ss, se));
        out.push_back(e);
      } else if (ss >= 0) {
        if (ss > 0) out.push_back(Intersect(s, e, ss, se));
        // ss == 0: s itself lies on the line and was already emitted.
      }
      s = e;
      ss = se;
    }
  }
  return out;
}

double ConvexIoU(const Polygon& a, const Polygon& b) {
  const Polygon inter = ClipConvex(a, b);
  const double ai = inter.size() >= 3 ? std::fabs(SignedArea(inter)) : 0.0;
  const double u = std::fabs(SignedArea(a)) + std::fabs(SignedArea(b)) - ai;
  return u > 0 ? ai / u : 0.0;
}

Polygon ToPolygon(const Corners& c) { return Polygon(c.begin(), c.end()); }

double RectIoU(const GraspRect& a, const GraspRect& b) {
  return ConvexIoU(ToPolygon(ToCorners(a)), ToPolygon(ToCorners(b)));
}

}  // namespace grasp
