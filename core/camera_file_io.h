// The JSON of a camera file (camera_file.h, which describes the format `grasp-camera/1`): writing one, and reading
// one from an object or a file with every value checked and its text notes kept.
#pragma once

#include <filesystem>

#include <nlohmann/json_fwd.hpp>

#include <grasp/core/camera_file.h>
#include <grasp/core/camera_io.h>
#include <grasp/core/json_io.h>

namespace grasp {

nlohmann::json ToJson(const CameraFile& c);
// Throws InputError naming `where` and the key's pointer ("cam.json: /depth_scale_m_per_unit: must be positive").
CameraFile CameraFileFromJson(const nlohmann::json& j, const JsonPlace& where);
CameraFile LoadCameraFile(const std::filesystem::path& path);

}  // namespace grasp
