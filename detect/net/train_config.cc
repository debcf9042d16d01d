// TrainConfig: its checks (trainer.h), without libtorch; its JSON is in trainer_io.cc.
#include <grasp/detect/net/trainer.h>

#include <cstdlib>

#include <stdexcept>
#include <string>

#include <grasp/core/io_util.h>

namespace grasp::net {

void TrainConfig::Check() const {
  try {
    net.Check();
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("net: ") + e.what());
  }
  augment.Check();
  if (!(encoding.depth_span_m > 0)) throw InputError("encoding.depth_span_m must be positive");
  if (train.epochs < 1) throw InputError("train.epochs must be at least 1");
  if (train.batch < 1) throw InputError("train.batch must be at least 1");
  if (train.views_per_sample < 1) throw InputError("train.views_per_sample must be at least 1");
  if (!(train.lr > 0)) throw InputError("train.lr must be positive");
  if (!(train.weight_decay >= 0)) throw InputError("train.weight_decay must be >= 0");
  if (train.warmup_epochs < 0) throw InputError("train.warmup_epochs must be >= 0");
  if (train.threads < 1) throw InputError("train.threads must be at least 1");
  if (!(train.ema >= 0 && train.ema < 1)) throw InputError("train.ema must be in [0, 1)");
  if (synth_count < 0) throw InputError("data.synth_count must be >= 0");
  for (size_t i = 0; i < datasets.size(); ++i) {
    if (datasets[i].path.empty()) throw InputError("data.datasets[" + std::to_string(i) + "].path is empty");
  }
  if (augment.input_px % 32 != 0) throw InputError("augment.input_px must be a multiple of 32 (the network's stride)");
}

std::filesystem::path TrainConfig::Resolve(const std::string& p) const {
  const std::filesystem::path q(p);
  return q.is_absolute() || base_dir.empty() ? q : base_dir / q;
}

void ParallelOptions::Check() const {
  if (world_size < 1 || world_size > 4096)
    throw InputError("--world-size: must be 1 to 4096, got " + std::to_string(world_size));
  if (rank < 0 || rank >= world_size)
    throw InputError("--rank: must be in [0, " + std::to_string(world_size) + "), got " + std::to_string(rank));
  if (world_size > 1 && rendezvous.empty())
    throw InputError("--rendezvous: needed with --world-size " + std::to_string(world_size) +
                     " (a file every process sees, or HOST:PORT)");
  if (!(timeout_s > 0)) throw InputError("parallel timeout must be positive");
}

ParallelOptions ParallelOptions::WithSlurmTasks() const {
  ParallelOptions p = *this;
  const char* tasks = std::getenv("SLURM_NTASKS");
  const char* id = std::getenv("SLURM_PROCID");
  if (world_size == 1 && tasks && id && std::atoi(tasks) > 1) {
    p.world_size = std::atoi(tasks);
    p.rank = std::atoi(id);
  }
  return p;
}

}  // namespace grasp::net
