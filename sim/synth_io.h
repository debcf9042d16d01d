// The JSON of a synthetic scene (synth.h): an entry of the "scenes" list of a synthetic dataset's scene.json, with
// its id and seed, intrinsics, camera pose (4x4 table_from_camera and camera_from_table), light, and its objects'
// primitives and grasp families (metres, table frame). Defined in scene_io.cc.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <grasp/core/json_io.h>
#include <grasp/sim/synth.h>

namespace grasp::sim {

nlohmann::json ToJson(const SynthScene& s);
SynthScene SynthSceneFromJson(const nlohmann::json& j, const JsonPlace& where);

}  // namespace grasp::sim
