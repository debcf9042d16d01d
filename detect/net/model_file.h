// Internal to detect_net (includes libtorch; not installed): the model file with its network, and a Detector
// around a network in memory (the trainer validates the weights it is training).
//
// Model file (one libtorch archive, written atomically): the network's parameters and buffers plus a string entry
// "grasp_config" holding ToJson(ModelMeta) (config.h), so a model file alone says how to build and feed its network.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <torch/serialize/output-archive.h>

#include <grasp/core/zip_reader.h>

#include <grasp/detect/net/config.h>
#include <grasp/detect/net/detector.h>
#include <grasp/detect/net/grasp_net.h>

namespace grasp::net {

// What this build writes for an archive (a model file for one network, a training checkpoint for one training
// configuration): the entries (names, sizes, compression) and the bytes of every entry but the tensor data (a few
// tens of KB; the tensor data's bytes are not kept). With a free string, data.pkl may differ from the reference's in
// that one string's value (a checkpoint's training state): free_at is where its BINUNICODE starts in the reference's
// data.pkl, free_size its length there (0: no free string).
struct ArchiveReference {
  std::vector<ZipEntry> entries;
  std::map<std::string, std::string> contents;
  size_t free_at = 0, free_size = 0;
};
// `archive` serialised in memory as the reference; `free_string` (when not empty) is the value, unique in the
// archive's pickle, that a file may replace by any string.
ArchiveReference MakeArchiveReference(torch::serialize::OutputArchive& archive, const std::string& free_string = "");

// libtorch reads archives without checking the entries' CRC-32s, and its readers are not hardened against damage: a
// damaged pickle (tests/fuzz_regressions/model/damaged_pickle_segv_in_libtorch.pt) and a damaged deflated source
// (damaged_code_segv_in_libtorch*.pt) each crash it with a SIGSEGV, found by fuzzing. So the bytes are checked
// before libtorch sees them: ZipEntries (core/zip_reader.h) reads the directory, then CheckArchive compares the
// archive with the one this build writes for the same configuration: the same entries with the same sizes (before
// anything is inflated, so that a small file cannot claim gigabytes), every entry but the tensor data byte for byte
// (data.pkl but for the free string), the tensor data's CRC-32s. libtorch then parses only sources and pickles it
// wrote itself; what a file can still choose is the tensors' values (and the free string). Throws InputError
// naming `where`; `what` ("model archive", "checkpoint") and `config_name` ("grasp_config", the run's config.json)
// word the message.
void CheckArchive(const std::string& bytes, const std::vector<ZipEntry>& entries, const ArchiveReference& ref,
                  const std::string& where, const std::string& what, const std::string& config_name);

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
