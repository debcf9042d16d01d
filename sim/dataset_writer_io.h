// Internal to the synthetic dataset writer (dataset_writer.cc), not installed and not meant for users: the JSON
// files of a synthetic dataset, scene.json (format grasp-synth/1: the conventions, intrinsics, gripper, seed and
// every scene, synth_io.h) and intrinsics.json.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <grasp/sim/synth.h>

namespace grasp::sim {

// Writes out_dir/intrinsics.json, then out_dir/scene.json (each atomically) for the dataset of `scenes` that
// WriteSynthDataset generated with `opt` from `seed`, its ids from `first_id`.
void WriteSynthIndex(const std::filesystem::path& out_dir, const std::vector<SynthScene>& scenes,
                     const SynthOptions& opt, uint64_t seed, int first_id);

}  // namespace grasp::sim
