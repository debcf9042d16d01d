#include <grasp/detect/predictions.h>

#include <grasp/core/math.h>
#include <grasp/detect/dataset.h>

namespace grasp {

const ImagePredictions* Predictions::Find(const std::string& id) const {
  for (const auto& im : images)
    if (im.id == id) return &im;
  return nullptr;
}

ImagePredictions RankedPredictions(const std::string& id, const std::vector<GraspRect>& ranked, double threshold) {
  ImagePredictions ip;
  ip.id = id;
  for (const GraspRect& r : ranked) {
    PredictedGrasp g;
    g.rect = r;
    g.candidate = r.score >= threshold;
    ip.grasps.push_back(g);
  }
  return ip;
}

Predictions GroundTruthPredictions(const Dataset& ds, double rotate_rad) {
  Predictions p;
  for (const Sample& s : ds.samples) {
    ImagePredictions ip;
    ip.id = s.id;
    for (const auto& g : s.positives) {
      PredictedGrasp pg;
      pg.rect = g.rect;
      pg.rect.theta = WrapAngle(g.rect.theta + rotate_rad);
      ip.grasps.push_back(pg);
    }
    p.images.push_back(std::move(ip));
  }
  return p;
}

}  // namespace grasp
