// Internal to detect_net (includes libtorch; not installed): training checkpoints (a run folder's last.pt).
//
// A checkpoint, written atomically after every epoch, is one libtorch archive of
//   "model", and "ema" with train.ema: the networks, as a model file holds them;
//   "adam": for the i-th parameter of the model (model->parameters() order) "exp_avg_i" and "exp_avg_sq_i", Adam's
//           moment estimates (zeros for a parameter Adam has not stepped yet), and "steps", each parameter's step
//           count (int64);
//   "state": the trainer's state as a string (JSON: epoch, rng, log, best epoch and accuracy; trainer.cc).
// Adam's own serialisation is not used: it keys each parameter's state by the address of its tensor in memory, so no
// two checkpoints would have one structure, and LoadCheckpoint checks a file against the checkpoint this build writes
// for the same configuration (CheckArchive, model_file.h) before libtorch reads it. The learning rate is not stored:
// the schedule gives it from the step.
#pragma once

#include <filesystem>
#include <string>

#include <torch/optim/adam.h>

#include <grasp/detect/net/grasp_net.h>
#include <grasp/detect/net/trainer.h>

namespace grasp::net {

// Writes the checkpoint atomically (throws OutputError naming `path`); `ema` may be null (train.ema off).
void SaveCheckpoint(const std::filesystem::path& path, GraspNet& model, GraspNet* ema, torch::optim::Adam& opt,
                    const std::string& state);

// Reads a checkpoint written for `cfg` into the model, the weight average (when `ema`) and Adam, and returns its
// state string. A file that is not the checkpoint this build writes for `cfg` (damaged, truncated, of another
// configuration or an older grasp train) is an InputError naming it, never handed to libtorch.
std::string LoadCheckpoint(const std::filesystem::path& path, const TrainConfig& cfg, GraspNet& model, GraspNet* ema,
                           torch::optim::Adam& opt);

}  // namespace grasp::net
