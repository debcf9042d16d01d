#include <grasp/bench/bench_real_summary.h>

#include <grasp/core/text.h>

namespace grasp::bench {

std::string FormatRealBenchFrames(const RealBenchResult& r) {
  std::string s;
  for (const RealFrameResult& f : r.frames) {
    if (!f.error.empty()) {
      s += Printf("%-34s error: %s\n", f.id.c_str(), f.error.c_str());
      continue;
    }
    s += Printf("%-34s table %.1f mm, scale %.2f, %d/%zu in force closure", f.id.c_str(), f.table_rms_mm,
                f.scale.factor, f.force_closure, f.grasps.size());
    if (f.top1_on_object)
      s += Printf(", top-1 %s", *f.top1_on_object
                                    ? (f.top1_line_leaves_object.value_or(false) ? "on an object, line leaves it"
                                                                                 : "on an object, line inside it")
                                    : "off the objects");
    if (f.stability_center_mad_px)
      s += Printf(", stability %.2f px / %.2f deg", *f.stability_center_mad_px, *f.stability_angle_mad_deg);
    s += Printf(", detect %.0f ms, refine %.0f ms\n", f.detect_ms, f.refine_ms);
    s += Printf("    %s; %d of %d detections on them\n", f.tabletop.c_str(), f.detections_on_objects, f.detections);
    for (const RealObject& ob : f.objects)
      s += Printf(
          "    object %d (class %d) at (%.0f, %.0f) px: %d detections near, force closure %s, "
          "Dex-Net antipodal %s; with %d footprint proposals near: %s, %s\n",
          ob.index, ob.class_id, ob.pixel.x(), ob.pixel.y(), ob.grasps_near, ob.force_closure ? "yes" : "no",
          ob.antipodal_baseline ? "yes" : "no", ob.proposals_near, ob.force_closure_with_proposals ? "yes" : "no",
          ob.antipodal_baseline_with_proposals ? "yes" : "no");
  }
  return s;
}

}  // namespace grasp::bench
