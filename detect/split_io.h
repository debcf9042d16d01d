// The JSON of split.h's Split (the schema split.h's comment shows): writing a split file and reading one back,
// checked against the split's invariants.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>
#include <grasp/detect/split.h>

namespace grasp {

nlohmann::json ToJson(const Split& s);
// Every key required ("schema" for "format" in older files), unknown keys refused: kind "image" or "object", k at
// least 2, seed a non-negative integer, val_fraction in [0, 1) (0: no validation part), folds as in split.h's schema.
Split SplitFromJson(const nlohmann::json& j, const JsonPlace& where);
void SaveSplit(const std::filesystem::path& path, const Split& s);
Split LoadSplit(const std::filesystem::path& path);

}  // namespace grasp
