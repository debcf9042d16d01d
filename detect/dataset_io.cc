#include <grasp/detect/dataset_io.h>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>

namespace grasp {

DepthKind SceneDepthKind(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  return DepthKindFromString(JsonIn(j, path.string())["depth_kind"].OneOf({"z", "range"}));
}

}  // namespace grasp
