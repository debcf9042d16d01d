#include <grasp/detect/metric.h>

#include <grasp/detect/polygon.h>

namespace grasp {

LabelledGrasp MakeLabelled(const Corners& corners, int line) {
  LabelledGrasp g;
  g.corners = corners;
  g.rect = FromCorners(corners);
  g.line = line;
  return g;
}

LabelledGrasp MakeLabelled(const GraspRect& rect) {
  LabelledGrasp g;
  g.rect = rect;
  g.rect.theta = WrapAngle(rect.theta);
  g.corners = ToCorners(g.rect);
  return g;
}

double BestMatchingIoU(const GraspRect& pred, const std::vector<LabelledGrasp>& truth, const MetricOptions& opt) {
  const Polygon p = ToPolygon(ToCorners(pred));
  double best = 0;
  for (const LabelledGrasp& t : truth) {
    if (AngleDiffModPi(WrapAngle(pred.theta), t.rect.theta) >= opt.max_angle_diff_rad) continue;
    best = std::max(best, ConvexIoU(p, ToPolygon(t.corners)));
  }
  return best;
}

bool IsCorrectGrasp(const GraspRect& pred, const std::vector<LabelledGrasp>& truth, const MetricOptions& opt) {
  return BestMatchingIoU(pred, truth, opt) > opt.iou_threshold;
}

}  // namespace grasp
