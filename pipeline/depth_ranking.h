// Ranking detections with the depth: the network proposes, the objects the depth shows decide the order. For a
// detection whose centre lies on an object of the tabletop segmentation, the object is measured along the closing
// line through the centre (its extent there, where the centre sits within it) and across every direction through
// the centre (its narrowest extent there); nothing here is learned or looks at labels. The combined score is the
// detector's confidence less three penalties in [0, 1], each weighted:
//   loose:      the object fills less than `loose_below` of the opening along the line (a grasp far wider than what
//               it holds, the jaws closing a long way on nothing, or on a thin part of a larger opening);
//   off-centre: the centre's offset from the middle of the object's extent along the line, over half that extent;
//   wide:       how much wider the object is along the closing line than its narrowest extent through the centre,
//               relative to that narrowest extent (closing across the long side of a part).
// The weights are chosen on the studies' validation parts (data/models/studies.md); zero weights give the
// detector's own order.
#pragma once

#include <vector>

#include <grasp/detect/grasp_rect.h>
#include <grasp/refine/tabletop.h>

namespace grasp::pipeline {

struct DepthRankOptions {
  double loose_below = 0.45;
  double w_loose = 0.5;
  double w_centre = 0.5;
  double w_wide = 0.5;
  int directions = 12;  // through the centre, over 180 degrees, for the narrowest extent
};

// What the depth says about one detection on one object.
struct DepthFeatures {
  int label = 0;            // the object under the centre (0: off every object; the rest is then unset)
  bool spans = false;       // set by the caller that applies a spanning rule (detect_frame.h), not here
  double extent_px = 0;     // the object's extent along the closing line through the centre
  double offset_px = 0;     // the centre's distance from the middle of that extent
  double narrowest_px = 0;  // the object's smallest extent through the centre over DepthRankOptions::directions
  double loose = 0, off_centre = 0, wide = 0;  // the penalties, each in [0, 1]
  double score = 0;                            // the detector's confidence less the weighted penalties
};

DepthFeatures MeasureOnObject(const GraspRect& g, const refine::TabletopSegmentation& seg,
                              const DepthRankOptions& opt = {});

// `ranked` sorted by DepthFeatures::score, best first (stable: equal scores keep the detector's order); `features`,
// when given, receives each returned rectangle's features in the same order.
std::vector<GraspRect> SortByDepth(const std::vector<GraspRect>& ranked, const refine::TabletopSegmentation& seg,
                                   const DepthRankOptions& opt, std::vector<DepthFeatures>* features = nullptr);

}  // namespace grasp::pipeline
