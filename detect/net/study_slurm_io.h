// The configuration file a Slurm study's tasks run (study_slurm.h): a TrainConfig written as a config file.
// Internal to detect/net (not installed).
#pragma once

#include <filesystem>

#include <grasp/detect/net/trainer.h>

namespace grasp::net {

// Writes `cfg` as a grasp-train/1 config file, atomically. Throws OutputError naming the file.
void SaveStudyConfig(const std::filesystem::path& path, const TrainConfig& cfg);

}  // namespace grasp::net
