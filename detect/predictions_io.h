// The JSON of the predictions format (predictions.h describes it): reading a file into Predictions, checked and
// named by its JSON pointers, and writing one; the fields a grasp or an image carries besides the typed ones come
// back as they were read (their extra_json).
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>
#include <grasp/detect/predictions.h>

namespace grasp {

// Throws InputError naming `where` and the JSON pointer of the first bad value ("p.json: /images/3/grasps/0/theta:
// must be a number, got a string"): x, y within a million pixels, theta within a turn (radians), w and h positive,
// score (optional, 1 when absent) any number; other fields are kept as they are.
Predictions PredictionsFromJson(const nlohmann::json& j, const JsonPlace& where);
nlohmann::json ToJson(const Predictions& p);
Predictions LoadPredictions(const std::filesystem::path& path);
void SavePredictions(const std::filesystem::path& path, const Predictions& p);

}  // namespace grasp
