#include <grasp/pipeline/targets.h>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace grasp::pipeline {

std::string ToString(TargetStatus s) { return s == TargetStatus::kPlanned ? "planned" : "rejected"; }

TargetsSummary Summarize(const std::vector<TargetImage>& images) {
  TargetsSummary s;
  s.images = images.size();
  for (const TargetImage& im : images) {
    bool planned = false;
    for (const TargetGrasp& g : im.grasps) {
      for (const auto& x : g.reasons) ++s.rejections[x.code];
      ++s.grasps;
      if (g.reasons.empty()) ++s.planned, planned = true;
    }
    s.images_with_a_plan += planned;
  }
  return s;
}

std::vector<PlannedGrasp> PlannedGrasps(const TargetImage& im) {
  std::vector<PlannedGrasp> out;
  for (const TargetGrasp& g : im.grasps) {
    if (g.status() != TargetStatus::kPlanned) continue;
    PlannedGrasp p;
    p.image_id = im.id;
    p.index = g.index;
    if (g.plan) p.waypoints = g.plan->waypoints, p.fingers_above_table_mm = g.plan->fingers_above_table_mm;
    out.push_back(p);
  }
  return out;
}

std::string FormatPlanSummary(const Targets& t, size_t max_images) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  const TargetsSummary& s = t.summary;
  os << "planned " << s.planned << " of " << s.grasps << " grasps; " << s.images_with_a_plan << " of " << s.images
     << " images have one";
  if (!s.rejections.empty()) {
    os << "; rejections:";
    for (const auto& [code, n] : s.rejections) os << " " << code << " " << n;
  }
  os << "\n";
  size_t shown = 0;
  for (const TargetImage& im : t.images) {
    if (shown++ >= max_images) {
      os << "  ... (" << t.images.size() - max_images << " more images)\n";
      break;
    }
    os << "  " << im.id << ": ";
    if (!im.best) {
      std::string why = "no grasp";
      if (!im.grasps.empty() && !im.grasps[0].reasons.empty()) why = "first grasp: " + im.grasps[0].reasons[0].message;
      os << "nothing to execute (" << why << ")\n";
      continue;
    }
    const TargetGrasp& g = im.grasps[*im.best];
    if (!g.plan || g.plan->waypoints.size() < 2) {  // planned without a 3-D grasp: nothing to show
      os << "grasp #" << g.index << " (no waypoints)\n";
      continue;
    }
    const kinematics::Waypoint& w = g.plan->waypoints[1];
    os << "grasp #" << g.index << " at (" << w.pose.x_mm << ", " << w.pose.y_mm << ", " << w.pose.z_mm << ") mm, r "
       << w.pose.r_deg << " deg; J1..J4 " << w.joints.j1_deg << " " << w.joints.j2_deg << " " << w.joints.j3_deg << " "
       << w.joints.j4_deg << " deg; object " << g.plan->object_width_mm << " mm of " << g.plan->max_opening_mm << "\n";
  }
  return os.str();
}

}  // namespace grasp::pipeline
