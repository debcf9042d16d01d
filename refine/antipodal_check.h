// The Dex-Net baseline's antipodal test applied to one given grasp, not searched for: the contacts are the first
// depth-edge pixels met walking inwards along the closing line from each jaw, and each contact's edge normal (the
// depth gradient's direction, as PrepareAntipodalBaseline computes it) must lie within the friction cone
// (atan mu) of the closing line. A second opinion on the refiner's force closure, from a different surface model
// (image gradients instead of the height map's outline).
#pragma once

#include <Eigen/Core>

#include <grasp/detect/grasp_rect.h>
#include <grasp/refine/antipodal_baseline.h>

namespace grasp::refine {

struct AntipodalCheck {
  bool contacts_found = false;  // an edge pixel was met from each side before the centre
  bool antipodal = false;       // both normals inside the friction cone
  Eigen::Vector2d contact1 = Eigen::Vector2d::Zero(), contact2 = Eigen::Vector2d::Zero();  // pixels
  double angle1_deg = 0, angle2_deg = 0;  // each normal's angle from the closing line
};

// `grasp.w` is the jaws' opening in pixels along `grasp.theta`; the walk starts that far out plus the prepared
// options' check_margin_mm (at the depth under the grasp's centre; check_margin_px with pixel_units).
AntipodalCheck CheckAntipodal(const AntipodalBaselinePrepared& p, const GraspRect& grasp, double friction_mu);

}  // namespace grasp::refine
