#include <grasp/detect/net/distributed.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <torch/csrc/distributed/c10d/FileStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <grasp/core/io_util.h>

namespace grasp::net {

namespace {

// The small sums of synchronised BatchNorm (two per layer and step, a few kB each) between processes on one machine
// through shared memory instead of Gloo: measured, each Gloo round trip on two busy cores cost about 3 ms (its I/O
// threads wait for a core the training holds), 40 of them a step made two one-thread processes 1.43x one two-thread
// process. Here the training thread itself writes its part, publishes a counter and waits for the others' (a short
// spin, then yields, then sleeps: a process validating for minutes costs the others no core), and every rank adds
// the parts in rank order, so every rank gets the same bits. Larger tensors (the gradients, once a step) and
// processes on several machines go through Gloo.
constexpr size_t kSlotBytes = 64 << 10;
constexpr int kMaxLocalRanks = 64;

struct alignas(64) Counter {
  std::atomic<uint64_t> value{0};
};

struct SharedHeader {
  int32_t pids[kMaxLocalRanks];
  Counter posted[kMaxLocalRanks];  // the last call whose part this rank has written
  Counter read[kMaxLocalRanks];    // the last call whose parts this rank has summed (its slot free again)
};

class SharedSum {
 public:
  SharedSum(void* base, size_t bytes, int rank, int world, double timeout_s)
      : base_(base), bytes_(bytes), rank_(rank), world_(world), timeout_s_(timeout_s) {}
  ~SharedSum() { munmap(base_, bytes_); }
  SharedHeader* header() const { return static_cast<SharedHeader*>(base_); }
  char* slot(int r) const { return static_cast<char*>(base_) + sizeof(SharedHeader) + r * kSlotBytes; }
  bool Fits(const torch::Tensor& t) const {
    return t.is_contiguous() && t.device().is_cpu() && t.nbytes() <= kSlotBytes &&
           (t.scalar_type() == torch::kFloat64 || t.scalar_type() == torch::kFloat32);
  }
  // Returns once every rank has reached `call` on `counters`; throws naming the ranks that exited, or on timeout.
  void WaitAll(Counter* counters, uint64_t call) const {
    const auto start = std::chrono::steady_clock::now();
    auto next_check = start;
    for (long spins = 0;; ++spins) {
      bool all = true;
      for (int r = 0; r < world_ && all; ++r) all = counters[r].value.load(std::memory_order_acquire) >= call;
      if (all) return;
      if (spins < 2000) continue;
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_check) {  // every 20 ms: a rank that is gone, or the timeout
        next_check = now + std::chrono::milliseconds(20);
        std::string gone;
        for (int r = 0; r < world_; ++r)
          if (counters[r].value.load(std::memory_order_acquire) < call && kill(header()->pids[r], 0) != 0 &&
              errno == ESRCH)
            gone += (gone.empty() ? "" : ", ") + std::to_string(r);
        if (!gone.empty()) throw std::runtime_error("rank " + gone + " exited");
        if (std::chrono::duration<double>(now - start).count() > timeout_s_)
          throw std::runtime_error("no answer within " + std::to_string(static_cast<int>(timeout_s_)) + " s");
      }
      if (spins < 20000)
        sched_yield();
      else
        std::this_thread::sleep_for(std::chrono::microseconds(spins < 200000 ? 50 : 1000));
    }
  }
  void Sum(torch::Tensor& t) {
    const uint64_t call = ++calls_;
    WaitAll(header()->read, call - 1);  // every rank has summed the parts of the previous call: slots free
    std::memcpy(slot(rank_), t.data_ptr(), t.nbytes());
    header()->posted[rank_].value.store(call, std::memory_order_release);
    WaitAll(header()->posted, call);
    const auto part = [&](int r) { return torch::from_blob(slot(r), t.sizes(), t.options()); };
    torch::NoGradGuard no_grad;
    torch::Tensor sum = part(0).clone();
    for (int r = 1; r < world_; ++r) sum.add_(part(r));
    t.copy_(sum);
    header()->read[rank_].value.store(call, std::memory_order_release);
  }

 private:
  void* base_;
  size_t bytes_;
  int rank_, world_;
  double timeout_s_;
  uint64_t calls_ = 0;
};

std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "";
  return buf;
}

std::vector<uint8_t> Bytes(const std::string& s) { return {s.begin(), s.end()}; }
std::string Text(const std::vector<uint8_t>& b) { return {b.begin(), b.end()}; }

// The segment when every rank is on this machine (their host names, through the store, all equal): rank 0 creates
// it and names it in the store, the others open it; each writes its pid. Null when they are not (or the system has
// no shared memory for it: Gloo alone then).
std::unique_ptr<SharedSum> JoinSharedSum(c10d::Store& store, int rank, int world, double timeout_s) {
  store.set("grasp/host/" + std::to_string(rank), Bytes(HostName()));
  const std::string mine = HostName();
  bool local = !mine.empty() && world <= kMaxLocalRanks;
  for (int r = 0; r < world; ++r) local = local && Text(store.get("grasp/host/" + std::to_string(r))) == mine;
  if (!local) return nullptr;
  const size_t bytes = sizeof(SharedHeader) + static_cast<size_t>(world) * kSlotBytes;
  std::string name;
  if (rank == 0) {
    name = "/grasp-collective-" + std::to_string(getpid()) + "-" +
           std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
    const int fd = shm_open(name.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
    const bool ok = fd >= 0 && ftruncate(fd, static_cast<off_t>(bytes)) == 0;
    if (fd >= 0) close(fd);
    store.set("grasp/shm", Bytes(ok ? name : std::string()));
    if (!ok) {
      if (fd >= 0) shm_unlink(name.c_str());
      return nullptr;
    }
  } else {
    name = Text(store.get("grasp/shm"));
    if (name.empty()) return nullptr;
  }
  const int fd = shm_open(name.c_str(), O_RDWR, 0600);
  void* base = fd >= 0 ? mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0) : MAP_FAILED;
  if (fd >= 0) close(fd);
  store.set("grasp/shm_open/" + std::to_string(rank), Bytes(base == MAP_FAILED ? "no" : "yes"));
  bool all = true;
  for (int r = 0; r < world; ++r) all = all && Text(store.get("grasp/shm_open/" + std::to_string(r))) == "yes";
  // Every rank has mapped it (or said it could not): the name is no longer needed, and nothing is left behind in
  // /dev/shm whatever happens to the processes later.
  if (rank == 0) shm_unlink(name.c_str());
  if (!all) {  // the same answer on every rank: each has read every rank's "yes"/"no"
    if (base != MAP_FAILED) munmap(base, bytes);
    return nullptr;
  }
  auto s = std::make_unique<SharedSum>(base, bytes, rank, world, timeout_s);
  s->header()->pids[rank] = getpid();
  return s;
}

}  // namespace

struct Collective::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  std::unique_ptr<SharedSum> shared;  // the small sums, when every rank is on this machine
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
    impl_->shared = JoinSharedSum(*impl_->store, p.rank, p.world_size, p.timeout_s);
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
         (world_ > 2 ? "s " : " ") + others + " (stopped, killed or unreachable; " + what + ")";
}

void Collective::SumInPlace(torch::Tensor& t) {
  std::vector<torch::Tensor> v{t};
  if (impl_->shared && impl_->shared->Fits(t)) {
    try {
      return impl_->shared->Sum(t);
    } catch (const std::exception& e) {
      throw std::runtime_error(Lost(std::runtime_error(std::string("shared memory: ") + e.what())));
    }
  }
  try {
    impl_->group->allreduce(v)->wait();
  } catch (const std::exception& e) {
    throw std::runtime_error(Lost(std::runtime_error(std::string("Gloo: ") + e.what())));
  }
}

void Collective::BroadcastFromLead(torch::Tensor& t) {
  std::vector<torch::Tensor> v{t};
  c10d::BroadcastOptions o;
  o.rootRank = 0;
  try {
    impl_->group->broadcast(v, o)->wait();
  } catch (const std::exception& e) {
    throw std::runtime_error(Lost(std::runtime_error(std::string("Gloo: ") + e.what())));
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
