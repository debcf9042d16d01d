// The JSON dataset.cc reads: a synthetic scene folder's scene.json, for the depth kind it declares. Internal to
// detect's dataset loaders (dataset.cc), not meant for users; the toolkit's scene.json is written by grasp::sim.
#pragma once

#include <filesystem>

#include <grasp/core/camera.h>

namespace grasp {

// The "depth_kind" ("z" or "range") of the scene.json at `path`; throws InputError naming the file (and the value's
// pointer) when it is unreadable, not JSON, or has no such value.
DepthKind SceneDepthKind(const std::filesystem::path& path);

}  // namespace grasp
