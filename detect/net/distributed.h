// Data-parallel training's collectives (internal to detect/net, libtorch): the processes of one training run joined
// over Gloo (libtorch's c10d), through a rendezvous file on a shared file system or a TCP store at HOST:PORT (rank 0
// serves it). Every collective that fails — a process killed, a machine gone, the network down, or no answer within
// the timeout — throws std::runtime_error naming this rank and the ranks it lost contact with.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include <grasp/detect/net/trainer.h>

namespace grasp::net {

class Collective {
 public:
  // Joins the run's `p.world_size` processes as rank `p.rank` (ParallelOptions::Check first). Blocks until every
  // process has joined, or throws after p.timeout_s.
  explicit Collective(const ParallelOptions& p);
  ~Collective();
  int rank() const { return rank_; }
  int world_size() const { return world_; }
  // Sums `t` (a contiguous CPU tensor) over the processes, in place; every process gets the sum.
  void SumInPlace(torch::Tensor& t);
  // Every process waits for every other here.
  void Barrier();
  // Rank 0's `t` (a contiguous CPU tensor) into every process's, in place.
  void BroadcastFromLead(torch::Tensor& t);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int rank_ = 0, world_ = 1;
  std::string Lost(const std::exception& e) const;
};

// The gradients of `params` summed over the processes in one collective, written back into each parameter's grad
// (each process's loss already weighted by its share of the global batch).
void SumGradients(Collective& c, const std::vector<torch::Tensor>& params);

// Every parameter and buffer of `m` made rank 0's on every process (the start of a run: the processes then hold
// one model however each initialised or loaded its own).
void ShareLeadsModel(Collective& c, torch::nn::Module& m);

// The module's floating-point buffers (BatchNorm's running mean and variance) averaged over the processes.
void AverageBuffers(Collective& c, torch::nn::Module& m);

// Synchronised batch normalisation: while a SyncBatchNormScope is alive on this thread, BatchNorm normalises a
// training batch with the mean and variance over every process's images (their sums exchanged in the forward pass,
// and the sums of the gradients in the backward pass), as one process would over the whole batch, and updates the
// running statistics with them; the processes' models stay equal. Outside a scope, or in eval mode, it is
// bn.forward(x).
class SyncBatchNormScope {
 public:
  explicit SyncBatchNormScope(Collective* c);
  ~SyncBatchNormScope();
  SyncBatchNormScope(const SyncBatchNormScope&) = delete;
  SyncBatchNormScope& operator=(const SyncBatchNormScope&) = delete;

 private:
  Collective* previous_;
};
torch::Tensor BatchNorm(torch::nn::BatchNorm2dImpl& bn, const torch::Tensor& x);

}  // namespace grasp::net
