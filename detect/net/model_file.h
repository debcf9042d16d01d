// Internal to detect_net (includes libtorch; not installed): the model file with its network, and a Detector
// around a network in memory (the trainer validates the weights it is training).
//
// Model file (one libtorch archive, written atomically): the network's parameters and buffers plus a string entry
// "grasp_config" holding ToJson(ModelMeta) (config.h), so a model file alone says how to build and feed its network.
#pragma once

#include <filesystem>

#include <torch/serialize/output-archive.h>

#include <grasp/detect/net/config.h>
#include <grasp/detect/net/detector.h>
#include <grasp/detect/net/grasp_net.h>

namespace grasp::net {

// Writes a libtorch archive atomically (AtomicFileWriter: the old file or the complete new one, never a torn one;
// no temporary left behind but after a kill between naming and renaming). Throws OutputError naming `path`.
void SaveArchiveAtomic(torch::serialize::OutputArchive& archive, const std::filesystem::path& path);
// Writes model + meta atomically.
void SaveModel(const std::filesystem::path& path, GraspNet& model, const ModelMeta& meta);
// Throws InputError naming the file when it is missing, not a model archive, lacks the config, or its parameters do
// not fit the config (a truncated or mismatched file).
GraspNet LoadModel(const std::filesystem::path& path, ModelMeta* meta);

struct Detector::Impl {
  GraspNet model;
  ModelMeta meta;
};
// A detector on `model` (shared, not copied: the holder points at the same module), switched to eval mode.
Detector MakeDetector(GraspNet model, ModelMeta meta);
// The network a detector runs.
GraspNet& DetectorModel(Detector& det);

}  // namespace grasp::net
