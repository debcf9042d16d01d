#include <grasp/detect/nms.h>

#include <algorithm>

#include <grasp/detect/polygon.h>

namespace grasp {

std::vector<GraspRect> RotatedNms(std::vector<GraspRect> c, const NmsOptions& opt) {
  std::stable_sort(c.begin(), c.end(), [](const GraspRect& a, const GraspRect& b) { return a.score > b.score; });
  std::vector<GraspRect> kept;
  std::vector<Polygon> kept_poly;
  for (const GraspRect& r : c) {
    if (static_cast<int>(kept.size()) >= opt.max_keep) break;
    const Polygon p = ToPolygon(ToCorners(r));
    bool suppressed = false;
    for (size_t k = 0; k < kept.size() && !suppressed; ++k)
      suppressed = AngleDiffModPi(r.theta, kept[k].theta) < opt.angle_threshold_rad &&
                   ConvexIoU(p, kept_poly[k]) > opt.iou_threshold;
    if (suppressed) continue;
    kept.push_back(r);
    kept_poly.push_back(p);
  }
  return kept;
}

}  // namespace grasp
