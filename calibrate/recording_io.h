// The recording file (`grasp-recording/1`, its keys listed in recording.h): a Recording written to JSON and read
// back, every key and value checked on reading.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include <grasp/calibrate/recording.h>
#include <grasp/core/json_io.h>

namespace grasp::calibrate {

nlohmann::json ToJson(const Recording& r);
// Unknown keys refused; errors name the value's pointer ("rec.json: /views/3/joints_deg/2: must be a number, got
// an object"). Dobot positions within 10 m (mm), angles within +-360 degrees, corners inside the image.
Recording RecordingFromJson(const nlohmann::json& j, const JsonPlace& where, const std::filesystem::path& folder);
Recording LoadRecording(const std::filesystem::path& path);
void SaveRecording(const Recording& r, const std::filesystem::path& path);

nlohmann::json ToJson(const Plane& p);

}  // namespace grasp::calibrate
