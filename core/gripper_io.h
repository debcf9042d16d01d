// The JSON of a gripper (gripper.h): the object of a `--gripper FILE.json` file, and the "gripper" entry of the
// files that record one (scene.json, targets), with the keys max_opening_m, finger_width_m, plate_size_m,
// finger_length_m, clearance_m and finger_depth_m (metres).
#pragma once

#include <filesystem>

#include <nlohmann/json_fwd.hpp>

#include <grasp/core/gripper.h>
#include <grasp/core/json_io.h>

namespace grasp {

nlohmann::json ToJson(const GripperModel& g);
// Keys missing from the object keep their defaults; unknown keys are an error (a typo would go unnoticed).
// Lengths in metres, positive and at most 0.5 (clearance_m may be 0); errors name the key's pointer.
GripperModel GripperFromJson(const nlohmann::json& j, const JsonPlace& where);
GripperModel LoadGripper(const std::filesystem::path& path);

}  // namespace grasp
