// The targets file's JSON (targets.h describes the format `grasp-targets/1`): writing the plan that `grasp plan`
// makes, and reading it back, the same Targets, for `grasp execute`.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include <grasp/core/json_io.h>
#include <grasp/pipeline/targets.h>

namespace grasp::pipeline {

nlohmann::json ToJson(const Targets& t);
void SaveTargets(const std::filesystem::path& path, const Targets& t);  // atomically

// Reads a targets file back into the Targets it was written from (the version under "format", or the older
// "schema"); `path` is set to the file (where.source()). The summary and each image's "best" are recomputed from the
// grasps and the "frame" (words) is not read. Throws InputError naming the file and the JSON pointer ("t.json:
// /images/0/grasps/1/waypoints/2/x_mm: must be a number, got null"). Keys the format does not document are refused;
// positions within 10 m (mm), angles within +-360 deg. A planned grasp needs its waypoints; every other key beyond
// the version, the images, their ids and the grasps' status is optional (absent: the default) and checked when present.
Targets LoadTargets(const std::string& path);
Targets TargetsFromJson(const nlohmann::json& j, const JsonPlace& where);

}  // namespace grasp::pipeline
