// The JSON of trainer.h's TrainConfig: the config file ("grasp-train/1", the keys trainer.h's comment lists), as a
// run folder's config.json holds it too; torch-free.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>
#include <grasp/detect/net/config_io.h>
#include <grasp/detect/net/trainer.h>

namespace grasp::net {

nlohmann::json ToJson(const TrainConfig& c);
// Throws InputError naming `where` and the key.
TrainConfig TrainConfigFromJson(const nlohmann::json& j, const JsonPlace& where);
TrainConfig LoadTrainConfig(const std::filesystem::path& path);
// Writes a run's hold-out ids (TrainingSet::val_ids) as a JSON array of strings, atomically, with a final newline
// (`grasp train`'s val_ids.json). Throws OutputError naming the file.
void SaveHoldOutIds(const std::filesystem::path& path, const std::vector<std::string>& ids);

}  // namespace grasp::net
