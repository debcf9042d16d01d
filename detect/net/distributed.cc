#include <grasp/detect/net/distributed.h>

#include <chrono>
#include <functional>
#include <stdexcept>

#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <grasp/core/io_util.h>

namespace grasp::net {

struct Collective::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
};

Collective::Collective(const ParallelOptions& p)
    : impl_(std::make_unique<Impl>()), rank_(p.rank), world_(p.world_size) {
  p.Check();
  const auto timeout = std::chrono::milliseconds(static_cast<long>(p.timeout_s * 1000));
  try {
    const size_t colon = p.rendezvous.rfind(':');
    const std::string port = colon == std::string::npos ? "" : p.rendezvous.substr(colon + 1);
    if (!port.empty() && port.find_first_not_of("0123456789") == std::string::npos &&
        p.rendezvous.find('/') == std::string::npos) {
      c10d::TCPStoreOptions o;
      o.port = static_cast<uint16_t>(std::stoi(port));
      o.isServer = p.rank == 0;
      o.numWorkers = p.world_size;
      o.timeout = timeout;
      impl_->store = c10::make_intrusive<c10d::TCPStore>(p.rendezvous.substr(0, colon), o);
    } else {
      impl_->store = c10::make_intrusive<c10d::FileStore>(p.rendezvous, p.world_size);
      impl_->store->setTimeout(timeout);
    }
    auto opts = c10d::ProcessGroupGloo::Options::create();
    opts->timeout = timeout;
    // This machine's address as its host name resolves (what the other machines of a cluster reach), else loopback.
    try {
      opts->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    } catch (const std::exception&) {
      opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    }
    impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, p.rank, p.world_size, opts);
  } catch (const std::exception& e) {
    throw std::runtime_error("rank " + std::to_string(p.rank) + " of " + std::to_string(p.world_size) +
                             ": cannot join the run at --rendezvous " + p.rendezvous + ": " + e.what());
  }
}

Collective::~Collective() = default;

std::string Collective::Lost(const std::exception& e) const {
  std::string others;
  for (int r = 0; r < world_; ++r)
    if (r != rank_) others += (others.empty() ? "" : ", ") + std::to_string(r);
  std::string what = e.what();
  if (const size_t nl = what.find('\n'); nl != std::string::npos) what.resize(nl);
  return "rank " + std::to_string(rank_) + " of " + std::to_string(world_) + ": lost contact with rank" +
         (world_ > 2 ? "s " : " ") + others + " (stopped, killed or unreachable; Gloo: " + what + ")";
}

void Collective::SumInPlace(torch::Tensor& t) {
  std::vector<torch::Tensor> v{t};
  try {
    impl_->group->allreduce(v)->wait();
  } catch (const std::exception& e) {
    throw std::runtime_error(Lost(e));
  }
}

void Collective::BroadcastFromLead(torch::Tensor& t) {
  std::vector<torch::Tensor> v{t};
  c10d::BroadcastOptions o;
  o.rootRank = 0;
  try {
    impl_->group->broadcast(v, o)->wait();
  } catch (const std::exception& e) {
    throw std::runtime_error(Lost(e));
  }
}

void Collective::Barrier() {
  torch::Tensor t = torch::zeros({1});
  SumInPlace(t);
}

namespace {

// The tensors as one flat vector of type `type` handed to `exchange` (one collective for all of them), then each
// tensor overwritten, in place, with its part of the result.
void ExchangeFlat(const std::vector<torch::Tensor>& tensors, torch::ScalarType type,
                  const std::function<void(torch::Tensor&)>& exchange) {
  if (tensors.empty()) return;
  std::vector<torch::Tensor> parts;
  for (const torch::Tensor& t : tensors) parts.push_back(t.detach().reshape(-1).to(type));
  torch::Tensor flat = torch::cat(parts);
  exchange(flat);
  torch::NoGradGuard no_grad;
  int64_t at = 0;
  for (torch::Tensor t : tensors) {
    const int64_t n = t.numel();
    t.copy_(flat.narrow(0, at, n).view(t.sizes()).to(t.scalar_type()));
    at += n;
  }
}

}  // namespace

void SumGradients(Collective& c, const std::vector<torch::Tensor>& params) {
  // A process that had no image this step (a last batch smaller than the processes) has no gradient yet: zeros.
  for (torch::Tensor p : params)
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
  std::vector<torch::Tensor> grads;
  for (const torch::Tensor& p : params) grads.push_back(p.grad());
  ExchangeFlat(grads, grads.front().scalar_type(), [&c](torch::Tensor& flat) { c.SumInPlace(flat); });
}

void ShareLeadsModel(Collective& c, torch::nn::Module& m) {
  std::vector<torch::Tensor> all = m.parameters();
  for (const torch::Tensor& b : m.buffers()) all.push_back(b);
  ExchangeFlat(all, torch::kFloat64, [&c](torch::Tensor& flat) { c.BroadcastFromLead(flat); });
}

void AverageBuffers(Collective& c, torch::nn::Module& m) {
  std::vector<torch::Tensor> bufs;
  for (const torch::Tensor& b : m.buffers())
    if (b.is_floating_point()) bufs.push_back(b);
  ExchangeFlat(bufs, torch::kFloat64, [&c](torch::Tensor& flat) {
    flat /= static_cast<double>(c.world_size());
    c.SumInPlace(flat);
  });
}

namespace {

thread_local Collective* g_sync_bn = nullptr;

// y = (x - mean) / sqrt(var + eps) * weight + bias per channel, mean and (biased) var over the images of every
// process; backward: dx = weight / sqrt(var + eps) * (dy - mean(dy) - xhat * mean(dy * xhat)), those means over
// every process too; weight's and bias's gradients this process's part (SumGradients adds the others').
struct SyncBatchNormFunction : public torch::autograd::Function<SyncBatchNormFunction> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                               const torch::Tensor& weight, const torch::Tensor& bias, const torch::Tensor& stats,
                               double eps) {
    // stats (out): mean and var over every process's batch, and the count, for the running statistics. The sums
    // per channel in the input's type, exchanged and divided in float64.
    Collective* c = g_sync_bn;
    const int64_t C = x.size(1);
    torch::Tensor sums = torch::cat({x.sum({0, 2, 3}), (x * x).sum({0, 2, 3})}).to(torch::kFloat64);
    sums = torch::cat({sums, torch::full({1}, static_cast<double>(x.numel() / C), torch::kFloat64)});
    c->SumInPlace(sums);
    const double m = sums[2 * C].item<double>();
    const torch::Tensor mean = sums.narrow(0, 0, C) / m;
    const torch::Tensor var = (sums.narrow(0, C, C) / m - mean * mean).clamp_min(0);
    stats.copy_(torch::cat({mean, var, torch::full({1}, m, torch::kFloat64)}));
    const torch::Tensor mean_x = mean.to(x.scalar_type()), var_x = var.to(x.scalar_type());
    const torch::Tensor invstd = (var_x + eps).rsqrt();
    ctx->save_for_backward({x, weight, mean_x, invstd});
    ctx->saved_data["m"] = m;
    // The normalisation itself: libtorch's kernel with these statistics given (its inference path).
    return torch::batch_norm(x, weight, bias, mean_x, var_x, false, 0.0, eps, false);
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    Collective* c = g_sync_bn;
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &x = saved[0], &weight = saved[1], &mean = saved[2], &invstd = saved[3];
    const torch::Tensor dy = grads[0];
    const int64_t C = dy.size(1);
    const double m = ctx->saved_data["m"].toDouble();
    const torch::Tensor xhat = (x - mean.view({1, C, 1, 1})) * invstd.view({1, C, 1, 1});
    const torch::Tensor sdy = dy.sum({0, 2, 3}), sdyx = (dy * xhat).sum({0, 2, 3});
    torch::Tensor all = torch::cat({sdy, sdyx}).to(torch::kFloat64);
    c->SumInPlace(all);
    const torch::Tensor mean_dy = (all.narrow(0, 0, C) / m).to(dy.scalar_type()).view({1, C, 1, 1});
    const torch::Tensor mean_dyx = (all.narrow(0, C, C) / m).to(dy.scalar_type()).view({1, C, 1, 1});
    const torch::Tensor dx = (weight * invstd).view({1, C, 1, 1}) * (dy - mean_dy - xhat * mean_dyx);
    return {dx, sdyx, sdy, torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

SyncBatchNormScope::SyncBatchNormScope(Collective* c) : previous_(g_sync_bn) { g_sync_bn = c; }
SyncBatchNormScope::~SyncBatchNormScope() { g_sync_bn = previous_; }

torch::Tensor BatchNorm(torch::nn::BatchNorm2dImpl& bn, const torch::Tensor& x) {
  if (!g_sync_bn || !bn.is_training()) return bn.forward(x);
  torch::Tensor stats = torch::empty({2 * x.size(1) + 1}, torch::kFloat64);
  const torch::Tensor y = SyncBatchNormFunction::apply(x, bn.weight, bn.bias, stats, bn.options.eps());
  // The running statistics as BatchNorm keeps them: momentum 0.1 (its option), the variance unbiased.
  torch::NoGradGuard no_grad;
  const int64_t C = x.size(1);
  const double m = stats[2 * C].item<double>(), momentum = bn.options.momentum().value_or(0.1);
  const torch::Tensor mean = stats.narrow(0, 0, C).to(bn.running_mean.scalar_type());
  const torch::Tensor var = (stats.narrow(0, C, C) * (m / std::max(1.0, m - 1))).to(bn.running_var.scalar_type());
  bn.running_mean.mul_(1 - momentum).add_(mean * momentum);
  bn.running_var.mul_(1 - momentum).add_(var * momentum);
  bn.num_batches_tracked.add_(1);
  return y;
}

}  // namespace grasp::net
