// The JSON of a real frame's inspection (frame_inspection.h), what `grasp frames` writes per frame: its size, how
// its depth was read, the valid share, the camera file's intrinsics and distortion, the mask's objects, and the
// table (normal, offset_m, inlier_fraction, rms_mm, distance_m; null with "table_error" where none was found).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include <grasp/pipeline/frame_inspection.h>

namespace grasp::pipeline {

nlohmann::json ToJson(const FrameInspection& f);
// `grasp frames --json`'s document: {"format": "grasp-frames/1", "dir": dir, "frames": [each frame's ToJson]}.
nlohmann::json ToJson(const std::string& dir, const std::vector<FrameInspection>& frames);

}  // namespace grasp::pipeline
