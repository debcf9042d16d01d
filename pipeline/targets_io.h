// The targets file's JSON (targets.h describes the format `grasp-targets/1`): writing the plan that `grasp plan`
// makes, and reading back what `grasp execute` needs from one.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include <grasp/core/json_io.h>
#include <grasp/pipeline/targets.h>

namespace grasp::pipeline {

nlohmann::json ToJson(const Targets& t);
void SaveTargets(const std::filesystem::path& path, const Targets& t);  // atomically

// Reads what execution needs from a targets file (the version under "format", or the older "schema"). Throws
// InputError naming the file and the JSON pointer ("t.json: /images/0/grasps/1/waypoints/2/x_mm: must be a number,
// got null"). Keys the format does not document are refused; positions within 10 m (mm), angles within +-360 deg.
TargetsFile LoadTargets(const std::string& path);
TargetsFile TargetsFromJson(const nlohmann::json& j, const JsonPlace& where);

}  // namespace grasp::pipeline
