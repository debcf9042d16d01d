// The JSON of `grasp bench real` (bench_real_io.h): every frame's measures and the totals over the frames.
#include <grasp/bench/bench_real_io.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include <grasp/core/math.h>
#include <grasp/pipeline/detect_frame.h>

namespace grasp::bench {

nlohmann::json ToJson(const RealBenchResult& r, const RealBenchOptions& opt) {
  nlohmann::json frames = nlohmann::json::array();
  std::vector<double> det_ms, ref_ms, set_ms, prep_ms, map_ms, mad_c, mad_a, table_rms, frame_ms, all_c, all_a, moved,
      turned;
  int unique_on_object = 0, unique_on_object_fc = 0;
  int grasps = 0, fc = 0, masked = 0, on_object = 0, leaves = 0, objects = 0, objects_fc = 0, objects_both = 0;
  int objects_fc_prop = 0, objects_both_prop = 0;
  int det_on_object = 0, det_leaves = 0, ref_on_object = 0, ref_leaves = 0, exe_on_object = 0, exe_leaves = 0;
  const auto opt_json = [](const auto& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  for (const RealFrameResult& f : r.frames) {
    if (!f.error.empty()) {
      frames.push_back({{"id", f.id}, {"error", f.error}});
      continue;
    }
    const auto rect = [](const GraspRect& r) {
      return nlohmann::json{{"x", r.x}, {"y", r.y}, {"theta", r.theta}, {"w", r.w}, {"h", r.h}};
    };
    const auto trials = [&](const RealGrasp& x) {
      nlohmann::json t = nlohmann::json::array();
      for (const RealGrasp::Trial& k : x.stability_trials)
        t.push_back({{"perturbed", rect(k.perturbed)},
                     {"result", rect(k.result)},
                     {"replaced", k.replaced},
                     {"centred_along_face", k.centred},
                     {"force_closure", k.force_closure}});
      return t;
    };
    nlohmann::json g = nlohmann::json::array();
    for (const RealGrasp& x : f.grasps)
      g.push_back({{"detected",
                    {{"x", x.detected.x},
                     {"y", x.detected.y},
                     {"theta", x.detected.theta},
                     {"w", x.detected.w},
                     {"h", x.detected.h},
                     {"score", x.detected.score}}},
                   {"refined", rect(x.refined.rect)},
                   {"force_closure", x.refined.quality.force_closure},
                   {"feasible", x.refined.report.feasible},
                   {"opening_mm", x.refined.grasp3d.opening_mm},
                   {"moved_px", x.moved_px},
                   {"turned_deg", x.turned_deg},
                   {"refined_replaced_input", x.refined.report.refined},
                   {"centred_along_face", x.refined.report.centred_along_face},
                   {"stability_center_mad_px", opt_json(x.stability_center_mad_px)},
                   {"stability_angle_mad_deg", opt_json(x.stability_angle_mad_deg)},
                   {"stability_trials_refined", x.stability_refined},
                   {"trials_center_mad_px", opt_json(x.trials_center_mad_px)},
                   {"trials_angle_mad_deg", opt_json(x.trials_angle_mad_deg)},
                   {"on_object", x.on_object},
                   {"duplicate", x.duplicate},
                   {"stability_trials", trials(x)}});
    nlohmann::json objs = nlohmann::json::array();
    for (const RealObject& o : f.objects) {
      objs.push_back({{"index", o.index},
                      {"class_id", o.class_id},
                      {"pixel", {o.pixel.x(), o.pixel.y()}},
                      {"grasps_near", o.grasps_near},
                      {"force_closure", o.force_closure},
                      {"antipodal_baseline", o.antipodal_baseline},
                      {"proposals_near", o.proposals_near},
                      {"force_closure_with_proposals", o.force_closure_with_proposals},
                      {"antipodal_baseline_with_proposals", o.antipodal_baseline_with_proposals}});
      ++objects;
      objects_fc += o.force_closure;
      objects_both += o.force_closure && o.antipodal_baseline;
      objects_fc_prop += o.force_closure_with_proposals;
      objects_both_prop += o.force_closure_with_proposals && o.antipodal_baseline_with_proposals;
    }
    frames.push_back({{"id", f.id},
                      {"size", {f.width, f.height}},
                      {"approximate", f.approximate},
                      {"table_rms_mm", f.table_rms_mm},
                      {"table_inliers", f.table_inliers},
                      {"scale", {{"factor", f.scale.factor}, {"how", f.scale.how}}},
                      {"grasps", g},
                      {"force_closure", f.force_closure},
                      {"top1_on_object", opt_json(f.top1_on_object)},
                      {"top1_line_leaves_object", opt_json(f.top1_line_leaves_object)},
                      {"refined_top1_on_object", opt_json(f.refined_top1_on_object)},
                      {"refined_top1_line_leaves_object", opt_json(f.refined_top1_line_leaves_object)},
                      {"executed_top1_on_object", opt_json(f.executed_top1_on_object)},
                      {"executed_top1_line_leaves_object", opt_json(f.executed_top1_line_leaves_object)},
                      {"detector_top1_on_object", opt_json(f.detector_top1_on_object)},
                      {"detector_top1_line_leaves_object", opt_json(f.detector_top1_line_leaves_object)},
                      {"tabletop", {{"objects", f.tabletop_objects}, {"summary", f.tabletop}}},
                      {"detections", f.detections},
                      {"detections_on_objects", f.detections_on_objects},
                      {"stability_center_mad_px", opt_json(f.stability_center_mad_px)},
                      {"stability_angle_mad_deg", opt_json(f.stability_angle_mad_deg)},
                      {"stability_all_center_mad_px", opt_json(f.stability_all_center_mad_px)},
                      {"stability_all_angle_mad_deg", opt_json(f.stability_all_angle_mad_deg)},
                      {"unique_on_object", f.unique_on_object},
                      {"unique_on_object_force_closure", f.unique_on_object_force_closure},
                      {"objects", objs},
                      {"ms_prepare", f.prepare_ms},
                      {"ms_prepare_stages",
                       {{"z_depth", f.prepare_stages.z_depth_ms},
                        {"fill", f.prepare_stages.fill_ms},
                        {"table", f.prepare_stages.table_ms},
                        {"height_map", f.prepare_stages.height_map_ms},
                        {"heights", f.prepare_stages.heights_ms}}},
                      {"ms_detect", f.detect_ms},
                      {"ms_refine", f.refine_ms},
                      {"ms_grasp_set", f.grasp_set_ms},
                      {"ms_frame", f.detect_ms + f.refine_ms}});
    det_ms.push_back(f.detect_ms);
    ref_ms.push_back(f.refine_ms);
    set_ms.push_back(f.grasp_set_ms);
    prep_ms.push_back(f.prepare_ms);
    map_ms.push_back(f.prepare_stages.height_map_ms);
    table_rms.push_back(f.table_rms_mm);
    frame_ms.push_back(f.detect_ms + f.refine_ms);
    unique_on_object += f.unique_on_object;
    unique_on_object_fc += f.unique_on_object_force_closure;
    for (const RealGrasp& x : f.grasps) {
      if (x.stability_center_mad_px) {
        mad_c.push_back(*x.stability_center_mad_px);
        mad_a.push_back(*x.stability_angle_mad_deg);
      }
      if (x.trials_center_mad_px) {
        all_c.push_back(*x.trials_center_mad_px);
        all_a.push_back(*x.trials_angle_mad_deg);
      }
      moved.push_back(x.moved_px);
      turned.push_back(std::abs(x.turned_deg));
    }
    grasps += static_cast<int>(f.grasps.size());
    fc += f.force_closure;
    if (f.top1_on_object) {
      ++masked;
      on_object += *f.top1_on_object;
      leaves += *f.top1_on_object && f.top1_line_leaves_object.value_or(false);
      ref_on_object += f.refined_top1_on_object.value_or(false);
      ref_leaves += f.refined_top1_on_object.value_or(false) && f.refined_top1_line_leaves_object.value_or(false);
      exe_on_object += f.executed_top1_on_object.value_or(false);
      exe_leaves += f.executed_top1_on_object.value_or(false) && f.executed_top1_line_leaves_object.value_or(false);
      det_on_object += f.detector_top1_on_object.value_or(false);
      det_leaves += f.detector_top1_on_object.value_or(false) && f.detector_top1_line_leaves_object.value_or(false);
    }
  }
  const auto nan_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"format", "grasp-bench-real/1"},
          {"top_k", opt.top_k},
          {"objects_only", opt.objects_only},
          {"span_margin_px", pipeline::FrameDetectOptions{}.span_margin_px},
          {"gripper_max_opening_mm", 1000 * opt.refine.gripper.max_opening_m},
          {"model_px_per_m", opt.model_px_per_m},
          {"model_scale", opt.model_scale},
          {"frames", frames},
          {"total",
           {{"frames", frames.size()},
            {"table_rms_mm_median", nan_null(Median(table_rms))},
            {"grasps_refined", grasps},
            {"force_closure", fc},
            {"masked_frames", masked},
            {"top1_on_object", on_object},
            {"top1_on_object_line_leaves_both_sides", leaves},
            {"refined_top1_on_object", ref_on_object},
            {"refined_top1_on_object_line_leaves_both_sides", ref_leaves},
            {"executed_top1_on_object", exe_on_object},
            {"executed_top1_on_object_line_leaves_both_sides", exe_leaves},
            {"detector_top1_on_object", det_on_object},
            {"detector_top1_on_object_line_leaves_both_sides", det_leaves},
            {"objects_with_pose", objects},
            {"objects_force_closure", objects_fc},
            {"objects_force_closure_and_antipodal_baseline", objects_both},
            {"objects_force_closure_with_proposals", objects_fc_prop},
            {"objects_force_closure_and_antipodal_baseline_with_proposals", objects_both_prop},
            {"stability_grasps", mad_c.size()},
            {"stability_center_mad_px_median", nan_null(Median(mad_c))},
            {"stability_angle_mad_deg_median", nan_null(Median(mad_a))},
            {"stability_all_grasps", all_c.size()},
            {"stability_all_center_mad_px_median", nan_null(Median(all_c))},
            {"stability_all_angle_mad_deg_median", nan_null(Median(all_a))},
            {"unique_on_object_grasps", unique_on_object},
            {"unique_on_object_force_closure", unique_on_object_fc},
            {"moved_px_median", nan_null(Median(moved))},
            {"turned_deg_median", nan_null(Median(turned))},
            {"ms_frame_median", nan_null(Median(frame_ms))},
            {"ms_detect_median", nan_null(Median(det_ms))},
            {"ms_refine_median", nan_null(Median(ref_ms))},
            {"ms_grasp_set_median", nan_null(Median(set_ms))},
            {"ms_prepare_median", nan_null(Median(prep_ms))},
            {"ms_height_map_median", nan_null(Median(map_ms))}}}};
}

}  // namespace grasp::bench
