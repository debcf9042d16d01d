// The JSON of a camera's intrinsics (camera.h): the object every `--intrinsics` file holds and that the files
// recording a camera embed (scene.json, calibrations, recordings, camera files):
//   {"fx": ..., "fy": ..., "cx": ..., "cy": ..., "width": ..., "height": ...}   (pixels)
#pragma once

#include <filesystem>

#include <nlohmann/json_fwd.hpp>

#include <grasp/core/camera.h>
#include <grasp/core/json_io.h>

namespace grasp {

nlohmann::json ToJson(const Intrinsics& k);
// Reads the intrinsics object (other keys are left to the caller): fx, fy positive, width and height positive
// integers, the principal point inside the image (0 < cx < width, 0 < cy < height). Throws InputError naming the
// source and the field ("k.json: /fx: must be positive, got -615").
Intrinsics IntrinsicsFromJson(const JsonIn& j);
Intrinsics IntrinsicsFromJson(const nlohmann::json& j, const JsonPlace& where);
Intrinsics LoadIntrinsics(const std::filesystem::path& path);

}  // namespace grasp
