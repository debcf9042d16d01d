// The JSON of a frame's inspection (frame_inspection_io.h).
#include <grasp/pipeline/frame_inspection_io.h>

#include <nlohmann/json.hpp>

#include <grasp/core/camera_file.h>
#include <grasp/core/plane.h>

namespace grasp::pipeline {

nlohmann::json ToJson(const FrameInspection& f) {
  nlohmann::json j = {{"id", f.id},
                      {"width", f.width},
                      {"height", f.height},
                      {"depth", f.depth},
                      {"depth_scale_assumed", f.depth_scale_assumed},
                      {"valid_fraction", f.valid_fraction},
                      {"intrinsics", ToString(f.intrinsics)},
                      {"distortion", f.distortion},
                      {"color", f.has_color},
                      {"mask_objects", f.has_mask ? nlohmann::json(f.mask_objects) : nlohmann::json()}};
  if (f.table) {
    const Plane& p = f.table->plane;
    j["table"] = {{"normal", {p.normal.x(), p.normal.y(), p.normal.z()}},
                  {"offset_m", p.offset_m},
                  {"inlier_fraction", f.table->inlier_fraction},
                  {"rms_mm", f.table->rms_m * 1000},
                  {"distance_m", f.table_distance_m ? nlohmann::json(*f.table_distance_m) : nlohmann::json()}};
  } else {
    j["table"] = nullptr;
    j["table_error"] = f.table_error;
  }
  return j;
}

nlohmann::json ToJson(const std::string& dir, const std::vector<FrameInspection>& frames) {
  nlohmann::json all = nlohmann::json::array();
  for (const FrameInspection& f : frames) all.push_back(ToJson(f));
  return nlohmann::json{{"format", "grasp-frames/1"}, {"dir", dir}, {"frames", all}};
}

}  // namespace grasp::pipeline
